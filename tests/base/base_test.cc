#include <gtest/gtest.h>

#include <opencv2/core/persistence.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>
#include <unistd.h>

#include "core/base/structure_check.h"
#include "core/base/atomic_file.h"
#include "core/base/check.h"
#include "core/base/job.h"
#include "core/base/logging.h"
#include "core/base/parallel.h"
#include "core/base/status.h"

namespace fringe::base {
namespace {
namespace fs = std::filesystem;

TEST(Status, CarriesCodeMessageAndContext) {
  EXPECT_TRUE(Status::Ok().ok());
  const Status s = Status::BadInput("frame_003.png: image is 640x480").WithContext("captures");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kBadInput);
  EXPECT_EQ(s.ToString(), "bad input: captures: frame_003.png: image is 640x480");
}

// Messages quote files: a terminal escape in a file's contents is shown, never acted on.
TEST(Status, PrintableEscapesControlCharactersAndKeepsUtf8) {
  EXPECT_EQ(Printable("element '\x1b[2J' in scan.ply"), "element '\\x1b[2J' in scan.ply");
  EXPECT_EQ(Printable("a\tb\nc\x7f"), "a\\x09b\\x0ac\\x7f");
  EXPECT_EQ(Printable("Messung_\xc3\xa4\xe2\x82\xac.ply"), "Messung_\xc3\xa4\xe2\x82\xac.ply");  // ä, €
  EXPECT_EQ(Printable("\xc2\x9b" "2J"), "\\xc2\\x9b2J");  // C1 CSI
  EXPECT_EQ(Printable("\xff\xe2\x82"), "\\xff\\xe2\\x82");  // not UTF-8
}

// Structure checked by parsers that never recurse, for every grammar a loader reads (issue 28).
TEST(Structure, GrammarsAreBoundedWithoutRecursionAndNameWhere) {
  // What OpenCV writes passes, in each of its formats.
  for (const char* ext : {".yaml", ".xml", ".json"}) {
    cv::FileStorage fs(ext, cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "camera" << "{" << "image_width" << 640 << "camera_matrix" << cv::Mat::eye(3, 3, CV_64F) << "}";
    fs << "views" << "[" << "{" << "rms" << 0.2 << "}" << "]";
    const std::string text = fs.releaseAndGetString();
    EXPECT_TRUE(CheckStructure(std::string("written") + ext, text).ok()) << CheckStructure("w", text).ToString() << "\n" << text;
  }
  auto refused = [](const std::string& text, const std::string& expect, StructureLimits limits = {}) {
    const Status s = CheckStructure("f", text, limits);
    EXPECT_FALSE(s.ok()) << text.substr(0, 80);
    EXPECT_NE(s.message().find(expect), std::string::npos) << s.message();
  };
  std::string deep;
  for (int i = 0; i < 100000; ++i) deep += "- ";
  refused(deep + "1\n", "nests deeper than 64 levels");
  refused(std::string(100000, '[') + std::string(100000, ']'), "nests deeper than 64 levels");
  std::string xml = "<r>";
  for (int i = 0; i < 100000; ++i) xml += "<a><!-- <b> -->";
  refused(xml, "nests deeper than 64 levels");
  refused("<!DOCTYPE r [<!ENTITY a \"aaaa\">]><r>&a;</r>", "document type");
  refused("a: &x 1\nb: *x\n", "line 2, column 4: YAML aliases");
  refused("a: 1\nb: 2\na: 3\n", "line 3, column 1: the key 'a' appears twice");
  refused("{\"a\": 1, \"a\": 2}", "the key \"a\" appears twice");
  refused("{\n  \"a\": 1,\n  \"b\" 2\n}", "line 3, column");
  refused("a: [1, 2\nb: 3\n", "line ");
  refused("<r><a></r>", "line 1, column");
  StructureLimits few;
  few.max_nodes = 10;
  refused("[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]", "more than 10 values", few);
  refused("- 1\n- 2\n- 3\n- 4\n- 5\n- 6\n- 7\n- 8\n- 9\n- 10\n- 11\n", "more than 10 values", few);
  EXPECT_TRUE(CheckStructure("f", "\xEF\xBB\xBF{\"a\": [1, {\"b\": null}]}").ok());
  EXPECT_TRUE(CheckStructure("f", "%YAML:1.0\n---\na: !!opencv-matrix\n   rows: 1\n   cols: 1\n   dt: d\n   data: [ 1. ]\n").ok());
}

TEST(StatusOr, HoldsValueOrStatus) {
  StatusOr<int> v = 7;
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(*v, 7);
  StatusOr<int> e = Status::IoError("disk");
  EXPECT_FALSE(e.ok());
  EXPECT_EQ(e.status().message(), "disk");
}

TEST(Check, ThrowsWithFileAndLine) {
  try {
    FRINGE_CHECK_MSG(1 + 1 == 3, "arithmetic " << 42);
    FAIL() << "no throw";
  } catch (const InternalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("base_test.cc:"), std::string::npos) << what;
    EXPECT_NE(what.find("1 + 1 == 3"), std::string::npos) << what;
    EXPECT_NE(what.find("arithmetic 42"), std::string::npos) << what;
  }
}

TEST(Job, ReportsWeightedProgressAndCancels) {
  std::vector<double> seen;
  JobContext job([&](const Progress& p) {
    seen.push_back(p.fraction);
    return p.fraction < 0.7;  // cancel once past 70 %
  });
  job.SetPlan({{"a", 1}, {"b", 3}});
  ASSERT_TRUE(job.BeginStage("a", 2));
  ASSERT_TRUE(job.Step());
  ASSERT_TRUE(job.Step());
  EXPECT_NEAR(job.fraction(), 0.25, 1e-12);
  ASSERT_TRUE(job.BeginStage("b", 4));
  EXPECT_TRUE(job.Step());   // 0.4375
  EXPECT_TRUE(job.Step());   // 0.625
  EXPECT_FALSE(job.Step());  // 0.8125 -> callback says stop
  EXPECT_TRUE(job.Cancelled());
  EXPECT_FALSE(job.Step());
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1]);
}

TEST(Job, RequestStopFromAnotherThreadIsSeen) {
  JobContext job;
  job.BeginStage("x", 10);
  std::thread t([&] { job.RequestStop(); });
  t.join();
  EXPECT_FALSE(job.Step());
}

TEST(Logging, SinkReceivesMessagesAtOrAboveLevel) {
  std::vector<std::pair<LogLevel, std::string>> got;
  SetLogSink([&](LogLevel l, const std::string& m) { got.emplace_back(l, m); });
  SetLogLevel(LogLevel::kInfo);
  FRINGE_LOG(kDebug) << "hidden";
  FRINGE_LOG(kWarning) << "shown " << 3;
  SetLogSink(nullptr);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].first, LogLevel::kWarning);
  EXPECT_EQ(got[0].second, "shown 3");
}

TEST(ParallelForRows, CoversEveryRowOnce) {
  std::vector<std::atomic<int>> hits(1001);
  ParallelForRows(1001, [&](int a, int b) {
    for (int r = a; r < b; ++r) hits[r]++;
  }, 7);
  for (auto& h : hits) EXPECT_EQ(h.load(), 1);
}

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fringe_atomic_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicFileTest, FailedWriterKeepsOldFileAndLeavesNoTemp) {
  const std::string path = (dir_ / "out.txt").string();
  ASSERT_TRUE(WriteTextFileAtomically(path, "old").ok());
  const Status s = WriteFileAtomically(path, [](const std::string& temp) {
    std::ofstream(temp) << "half";
    return Status::IoError("simulated failure");
  });
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("out.txt"), std::string::npos);
  EXPECT_EQ(*ReadTextFile(path), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(AtomicFileTest, ThrowingWriterIsReported) {
  const std::string path = (dir_ / "t.txt").string();
  const Status s = WriteFileAtomically(path, [](const std::string&) -> Status {
    throw std::runtime_error("boom");
  });
  EXPECT_FALSE(s.ok());
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(AtomicFileTest, MissingFolderAndMissingFileAreClear) {
  EXPECT_NE(WriteTextFileAtomically((dir_ / "nope" / "x.txt").string(), "x").message().find("does not exist"),
            std::string::npos);
  EXPECT_NE(ReadTextFile((dir_ / "absent.json").string()).status().message().find("absent.json"),
            std::string::npos);
  EXPECT_EQ(LowerExtension("/a/b/Scan.PLY"), "ply");
}

}  // namespace
}  // namespace fringe::base
