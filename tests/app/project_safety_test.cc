// A project folder is the user's: `fringe scan --project DIR` writes its own files and removes only
// what it made (issue 28). Each class of the issue has its test: clean-up in a folder that is not
// a project, symbolic links inside a project, manifests that do not describe their folders, and
// concurrent writers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "core/base/atomic_file.h"
#include "core/patterns/sequence.h"
#include "core/pipeline/project.h"
#include "tests/support/run_fringe.h"

namespace fringe {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using testing_support::RunFringe;

class ProjectSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("fringe_project_safety_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  static void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }
  static std::string Read(const std::string& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  // A quick virtual scan into `project` (a small camera: what is checked is the files).
  static testing_support::Result Scan(const std::string& project, const std::string& out) {
    return RunFringe({"scan", "--no-mesh", "--camera-size", "320x256", "--out", out, "--project", project});
  }
  // Every file the manifest names is there: the cloud and each camera's frames and sequence.
  static void ExpectEveryEntryWhole(const std::string& project) {
    auto p = pipeline::LoadProject(project);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    for (const auto& s : p->scans) {
      EXPECT_TRUE(fs::is_regular_file(fs::path(project) / s.file)) << s.name << ": " << s.file;
      EXPECT_TRUE(fs::is_regular_file(fs::path(project) / s.calibration)) << s.name;
      auto seq = patterns::PatternSequence::Load((fs::path(project) / s.sequence).string());
      ASSERT_TRUE(seq.ok()) << s.name << ": " << seq.status().ToString();
      for (const auto& g : seq->groups)
        for (const auto& f : g.files)
          EXPECT_TRUE(fs::is_regular_file(fs::path(project) / s.captures / f)) << s.name << ": " << f;
    }
  }
  fs::path dir_;
};

TEST_F(ProjectSafety, TemporaryNamesAreShortAndOursAlone) {
  const std::string name = base::TemporaryName(".json");
  EXPECT_TRUE(base::IsTemporaryName(name)) << name;
  EXPECT_LE(name.size(), 64u);
  EXPECT_NE(base::TemporaryName(".json"), name) << "unique within the process";
  EXPECT_LE(base::TemporaryName(std::string(".") + std::string(200, 'x')).size(), 64u);
  for (const char* user : {"movie.mkv.part", ".bashrc.tmp", ".config.tmp.bak", ".scan.tmp123.ply", ".fringe-tmp-",
                           ".fringe-tmp-12-", ".fringe-tmp-x-1", "fringe-tmp-1-2"})
    EXPECT_FALSE(base::IsTemporaryName(user)) << user;
  // A legal 252-byte output name: the temporary name does not grow with it.
  const std::string long_name = P(std::string(248, 'a') + ".txt");
  ASSERT_TRUE(base::WriteTextFileAtomically(long_name, "ok").ok());
  EXPECT_EQ(Read(long_name), "ok");
}

// `--project DIR` on a folder that is not a project, then on the project it became: the user's
// files, whatever their names, stay; a killed writer's own debris goes once a manifest is there.
TEST_F(ProjectSafety, CleanUpRemovesOnlyWhatThisProgramMade) {
  const std::string project = P("photos");
  fs::create_directories(project + "/scans/holiday");
  const std::vector<std::string> users = {"movie.mkv.part", ".bashrc.tmp", ".config.tmp.bak", ".notes.tmp1.txt",
                                          "scans/holiday/img.jpg.part", "scans/.hidden.tmp"};
  for (const auto& f : users) Write(project + "/" + f, "the user's");
  ASSERT_EQ(Scan(project, P("a.ply")).code, 0);
  ASSERT_EQ(Scan(project, P("b.ply")).code, 0);
  for (const auto& f : users) EXPECT_EQ(Read(project + "/" + f), "the user's") << f << " must be kept";
  EXPECT_TRUE(fs::is_directory(project + "/scans/holiday")) << "a folder the manifest does not name, not ours";
  // What a killed writer of this program leaves: its temporary file and a scan folder with the
  // scan record that no manifest names. Reopening removes those, and only those.
  const std::string temp = project + "/" + base::TemporaryName(".json");
  Write(temp, "half a manifest");
  fs::create_directories(project + "/scans/killed/captures");
  Write(project + "/scans/killed/.fringe-scan", "written by Fringe Studio for scan 'killed'\n");
  auto p = pipeline::LoadProject(project);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->scans.size(), 2u);
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_FALSE(fs::exists(project + "/scans/killed"));
  for (const auto& f : users) EXPECT_TRUE(fs::exists(project + "/" + f)) << f;
  EXPECT_TRUE(fs::is_directory(project + "/scans/holiday"));
  ExpectEveryEntryWhole(project);
}

// Symbolic links inside a project are refused for writing and followed for nothing.
TEST_F(ProjectSafety, SymbolicLinksInAProjectAreRefused) {
  {
    // A dangling project.json link beside older scans: refused; the scans and the link stay.
    const std::string project = P("dangling");
    fs::create_directories(project + "/scans/old/captures");
    Write(project + "/scans/old/.fringe-scan", "record");
    Write(project + "/scans/old/scan.ply", "old scan");
    fs::create_symlink(P("nowhere.json"), project + "/project.json");
    const auto r = Scan(project, P("d.ply"));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("symbolic link"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_symlink(fs::symlink_status(project + "/project.json")));
    EXPECT_FALSE(fs::exists(P("nowhere.json")));
    EXPECT_EQ(Read(project + "/scans/old/scan.ply"), "old scan");
    EXPECT_FALSE(fs::exists(P("d.ply")));
  }
  {
    // A lock that links out of the project: no file is created outside it.
    const std::string project = P("locklink");
    ASSERT_EQ(Scan(project, P("l1.ply")).code, 0);
    fs::remove(project + "/.fringe-lock");
    fs::create_symlink(P("outside_lock"), project + "/.fringe-lock");
    const auto r = Scan(project, P("l2.ply"));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find(".fringe-lock"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(P("outside_lock")));
    auto p = pipeline::LoadProject(project);  // reading still works; nothing is tidied through the link
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    EXPECT_EQ(p->scans.size(), 1u);
    EXPECT_FALSE(fs::exists(P("outside_lock")));
  }
}

// A manifest whose scans do not describe their own folders is refused with the field named, and
// nothing is deleted on its word.
TEST_F(ProjectSafety, ManifestsThatDoNotDescribeTheirFoldersAreRefused) {
  const std::string project = P("edited");
  ASSERT_EQ(Scan(project, P("e1.ply")).code, 0);
  ASSERT_EQ(Scan(project, P("e2.ply")).code, 0);
  const json original = json::parse(Read(project + "/project.json"));
  ASSERT_EQ(original["scans"].size(), 2u);
  const std::string first = original["scans"][0]["folder"], second = original["scans"][1]["folder"];
  struct Edit {
    const char* names;
    std::function<void(json&)> edit;
  };
  const std::vector<Edit> edits = {
      {"scans[1].folder: '.'", [](json& j) { j["scans"][1]["folder"] = "."; }},
      {"scans[1].folder: '..'", [](json& j) { j["scans"][1]["folder"] = ".."; }},
      {"scans[1].folder: 'a/b'", [](json& j) { j["scans"][1]["folder"] = "a/b"; }},
      {"is scans[0]'s folder too", [&](json& j) {
         j["scans"][1] = j["scans"][0];
         j["scans"][1]["name"] = "copy";
       }},
      {"is not inside the scan's folder", [&](json& j) { j["scans"][1]["file"] = "scans/" + first + "/scan.ply"; }},
      {"is not inside the scan's folder", [&](json& j) {
         j["scans"][1]["captures"] = "scans/" + first + "/captures";
         j["scans"][1]["cameras"][0] = j["scans"][1]["captures"];
       }},
      {"is not inside the scan's folder", [&](json& j) { j["scans"][1]["calibration"] = "scans/" + first + "/calibration.yaml"; }},
  };
  for (const auto& e : edits) {
    json j = original;
    e.edit(j);
    Write(project + "/project.json", j.dump(2));
    auto p = pipeline::LoadProject(project);
    ASSERT_FALSE(p.ok()) << e.names;
    EXPECT_NE(p.status().message().find(e.names), std::string::npos) << p.status().message();
    const auto r = Scan(project, P("e3.ply"));
    EXPECT_EQ(r.code, 1) << e.names << ": " << r.err;
    EXPECT_TRUE(fs::is_directory(project + "/scans/" + first)) << e.names;
    EXPECT_TRUE(fs::is_directory(project + "/scans/" + second)) << e.names;
  }
  Write(project + "/project.json", original.dump(2));
  ExpectEveryEntryWhole(project);
}

// Four writers at once, each reading the project before its scan (as `fringe scan --project`
// does): every scan that exited 0 is in the manifest with all its files.
TEST_F(ProjectSafety, FourConcurrentWritersLoseNoScan) {
  const std::string project = P("shared");
  ASSERT_EQ(Scan(project, P("first.ply")).code, 0);
  const std::string fringe = FRINGE_CLI_PATH;
  std::string cmd;
  for (int w = 0; w < 4; ++w) {
    cmd += "( ok=0; for i in 1 2 3; do " + fringe + " scan --no-mesh --camera-size 320x256 --out " + P("w" + std::to_string(w)) +
           "_$i.ply --project " + project + " >/dev/null 2>&1 && ok=$((ok+1)); done; echo $ok > " +
           P("ok" + std::to_string(w)) + " ) & ";
  }
  cmd += "wait";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  int succeeded = 1;
  for (int w = 0; w < 4; ++w) succeeded += std::stoi(Read(P("ok" + std::to_string(w))));
  auto p = pipeline::LoadProject(project);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(static_cast<int>(p->scans.size()), succeeded) << "every scan that exited 0 is named";
  EXPECT_EQ(succeeded, 13) << "the writers wait for each other";
  std::set<std::string> folders;
  for (const auto& s : p->scans) folders.insert(s.folder);
  EXPECT_EQ(folders.size(), p->scans.size());
  ExpectEveryEntryWhole(project);
}

}  // namespace
}  // namespace fringe
