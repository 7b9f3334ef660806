// Bad input classes found by probing the CLI (issue 8): each must exit 1 (content) or 2 (options)
// with a message naming the file, field or option, quickly and without writing an output.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <limits>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "core/base/atomic_file.h"
#include "core/pipeline/project.h"
#include "tests/support/run_fringe.h"

namespace fringe {
namespace {
namespace fs = std::filesystem;
using testing_support::RunFringe;

class Reliability : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("fringe_reliability_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ASSERT_EQ(RunFringe({"simulate", "--preset", "plane500", "--supersampling", "1", "--out", P("sim")}).code, 0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string P(const std::string& name) { return (dir_ / name).string(); }
  static void Write(const std::string& name, const std::string& text) { std::ofstream(P(name)) << text; }
  static std::string Read(const std::string& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  // A copy of the simulated capture folder with its sequence.json edited.
  static std::string EditedCaptures(const std::string& name, const std::function<void(nlohmann::json&)>& edit) {
    fs::copy(P("sim"), P(name), fs::copy_options::recursive);
    auto j = nlohmann::json::parse(Read(P(name) + "/sequence.json"));
    edit(j);
    std::ofstream(P(name) + "/sequence.json") << j.dump();
    return P(name);
  }
  static void ExpectFails(const std::vector<std::string>& args, int code, const std::string& names,
                          const std::string& output = "") {
    const auto r = RunFringe(args);
    EXPECT_EQ(r.code, code) << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << "message should name '" << names << "': " << r.err;
    if (!output.empty()) {
      EXPECT_FALSE(fs::exists(output)) << output << " must not be written";
    }
  }
  static fs::path dir_;
};
fs::path Reliability::dir_;

TEST_F(Reliability, DeeplyNestedCalibrationFilesAreRefusedBeforeParsing) {
  std::string yaml = "%YAML:1.0\ncamera: ";
  for (int i = 0; i < 40000; ++i) yaml += "{a: ";
  yaml += "1" + std::string(40000, '}') + "\n";
  Write("nested.yaml", yaml);
  std::string xml = "<?xml version=\"1.0\"?>\n<opencv_storage>";
  for (int i = 0; i < 40000; ++i) xml += "<a>";
  for (int i = 0; i < 40000; ++i) xml += "</a>";
  Write("nested.xml", xml + "</opencv_storage>\n");
  std::string json = "{\"camera\": ";
  for (int i = 0; i < 40000; ++i) json += "[";
  Write("nested.json", json + std::string(40000, ']') + "}");
  // The grammar's other ways to nest (issue 28): YAML block sequences and block mappings, flow
  // collections beside quoted scalars that hold brackets, XML with comments between its levels.
  std::string block = "%YAML:1.0\ncamera:\n";
  for (int i = 0; i < 40000; ++i) block += "- ";
  Write("block_seq.yaml", block + "1\n");
  std::string indented = "%YAML:1.0\n";
  for (int i = 0; i < 2000; ++i) indented += std::string(i, ' ') + "k" + std::to_string(i) + ":\n";
  Write("block_map.yaml", indented + std::string(2000, ' ') + "1\n");
  std::string quoted = "%YAML:1.0\ncamera: ";
  for (int i = 0; i < 40000; ++i) quoted += "[\"}]\", ";
  Write("quoted.yaml", quoted + "1" + std::string(40000, ']') + "\n");
  std::string commented = "<?xml version=\"1.0\"?>\n<opencv_storage>";
  for (int i = 0; i < 40000; ++i) commented += "<a><!-- </a> -->";
  for (int i = 0; i < 40000; ++i) commented += "</a>";
  Write("commented.xml", commented + "</opencv_storage>\n");
  for (const char* f : {"nested.yaml", "nested.xml", "nested.json", "block_seq.yaml", "block_map.yaml", "quoted.yaml",
                        "commented.xml"}) {
    SCOPED_TRACE(f);
    ExpectFails({"reconstruct", "--captures", P("sim"), "--calib", P(f), "--out", P("x.ply")}, 1, "nests deeper than", P("x.ply"));
    ExpectFails({"scan", "--gamma-lut", P(f), "--out", P("x.ply")}, 1, f, P("x.ply"));
    ExpectFails({"omni", "panorama", "--calib", P(f), "--in", P("sim/frame_000.png"), "--out", P("x.png")}, 1, f, P("x.png"));
  }
  // Aliases (a "billion laughs" in a few lines) and a repeated key: refused, named.
  Write("alias.yaml", "%YAML:1.0\na: &x [1, 2]\nb: *x\n");
  ExpectFails({"reconstruct", "--captures", P("sim"), "--calib", P("alias.yaml"), "--out", P("x.ply")}, 1,
              "alias.yaml: line 3, column 4: YAML aliases", P("x.ply"));
  std::string twice = Read(P("sim/calibration.yaml"));
  twice += "camera:\n   image_width: 10\n";
  Write("twice.yaml", twice);
  ExpectFails({"reconstruct", "--captures", P("sim"), "--calib", P("twice.yaml"), "--out", P("x.ply")}, 1,
              "the key 'camera' appears twice", P("x.ply"));
  Write("broken.yaml", "%YAML:1.0\ncamera:\n  a: [1, 2\n  b: 3\n");
  ExpectFails({"reconstruct", "--captures", P("sim"), "--calib", P("broken.yaml"), "--out", P("x.ply")}, 1,
              "broken.yaml: line ", P("x.ply"));
}

TEST_F(Reliability, HeaderSizesAreBounded) {
  std::string calib = Read(P("sim/calibration.yaml"));
  const auto w = calib.find("image_width: 1280"), h = calib.find("image_height: 1024");
  ASSERT_NE(w, std::string::npos);
  ASSERT_NE(h, std::string::npos);
  calib.replace(h, 17, "image_height: 30000").replace(w, 17, "image_width: 30000");
  Write("huge_camera.yaml", calib);
  ASSERT_EQ(RunFringe({"reconstruct", "--captures", P("sim"), "--out", P("cloud.ply")}).code, 0);
  ExpectFails({"mesh", "--in", P("cloud.ply"), "--out", P("m.ply"), "--calib", P("huge_camera.yaml")}, 1,
              "image_width/image_height", P("m.ply"));
  // An opencv-matrix that claims more data than it has.
  std::string big = Read(P("sim/calibration.yaml"));
  const auto rows = big.find("rows: 3");
  ASSERT_NE(rows, std::string::npos);
  big.replace(rows, 7, "rows: 100000");
  Write("big_matrix.yaml", big);
  ExpectFails({"reconstruct", "--captures", P("sim"), "--calib", P("big_matrix.yaml"), "--out", P("x.ply")}, 1,
              "big_matrix.yaml", P("x.ply"));
}

TEST_F(Reliability, SpecialFilesAreNotRead) {
  fs::create_directories(P("fifo"));
  fs::copy(P("sim/calibration.yaml"), P("fifo/calibration.yaml"));
  ASSERT_EQ(::mkfifo(P("fifo/sequence.json").c_str(), 0644), 0);
  ExpectFails({"reconstruct", "--captures", P("fifo"), "--out", P("x.ply")}, 1, "not a regular file", P("x.ply"));
  fs::create_directories(P("zero"));
  fs::copy(P("sim/calibration.yaml"), P("zero/calibration.yaml"));
  fs::create_symlink("/dev/zero", P("zero/sequence.json"));
  ExpectFails({"reconstruct", "--captures", P("zero"), "--out", P("x.ply")}, 1, "not a regular file", P("x.ply"));
  // Calibrations that are no files, or empty ones, say what they are.
  Write("empty.yaml", "");
  ExpectFails({"reconstruct", "--captures", P("sim"), "--calib", P("empty.yaml"), "--out", P("x.ply")}, 1, "is empty");
  ExpectFails({"reconstruct", "--captures", P("sim"), "--calib", "/dev/null", "--out", P("x.ply")}, 1, "not a regular file");
  ExpectFails({"reconstruct", "--captures", P("sim"), "--calib", P("sim"), "--out", P("x.ply")}, 1, "is a folder");
  // Images where a file is expected: a FIFO depth map in a ground-truth folder, a FIFO as the
  // omni commands' input (each would block forever in a decoder's read).
  ASSERT_EQ(RunFringe({"reconstruct", "--captures", P("sim"), "--out", P("special_cloud.ply")}).code, 0);
  fs::copy(P("sim/truth"), P("fifo_truth"), fs::copy_options::recursive);
  fs::remove(P("fifo_truth/depth.tiff"));
  ASSERT_EQ(::mkfifo(P("fifo_truth/depth.tiff").c_str(), 0644), 0);
  ExpectFails({"evaluate", "--cloud", P("special_cloud.ply"), "--truth", P("fifo_truth"), "--json"}, 1,
              "depth.tiff: is not a regular file");
  const fs::path ocam = fs::path(FRINGE_SHARED_DATA_DIR) / "omni_catadioptric_vmr" / "calib_results_catadioptric.txt";
  if (fs::exists(ocam)) {
    ASSERT_EQ(::mkfifo(P("fifo_image.png").c_str(), 0644), 0);
    for (const char* sub : {"panorama", "undistort"})
      ExpectFails({"omni", sub, "--calib", ocam.string(), "--in", P("fifo_image.png"), "--out", P("o.png")}, 1,
                  "fifo_image.png: is not a regular file", P("o.png"));
  }
}

TEST_F(Reliability, DamagedCapturesAreNamedWithoutLibraryNoise) {
  const std::string good = Read(P("sim/frame_002.png"));
  auto damaged = [&](const std::string& name, const std::string& bytes) {
    fs::copy(P("sim"), P(name), fs::copy_options::recursive);
    std::ofstream(P(name) + "/frame_002.png", std::ios::binary) << bytes;
    return P(name);
  };
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x40;
  for (const auto& [dir, expect] : std::vector<std::pair<std::string, std::string>>{
           {damaged("truncated_png", good.substr(0, good.size() / 3)), "truncated PNG"},
           {damaged("flipped_png", flipped), "checksum error"},
           {damaged("text_png", "not a picture"), "not an image"}}) {
    const auto r = RunFringe({"reconstruct", "--captures", dir, "--out", P("x.ply")});
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("frame_002.png: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("libpng"), std::string::npos) << "no library noise before the error: " << r.err;
    EXPECT_FALSE(fs::exists(P("x.ply")));
  }
  // A truncated JPEG (libjpeg would fill the missing part with grey and go on), and a BMP cut
  // short: refused by name, with exit 1 and no output.
  const cv::Mat frame = cv::imread(P("sim/frame_002.png"), cv::IMREAD_UNCHANGED);
  for (const std::string ext : {".jpg", ".bmp"}) {
    std::vector<uchar> buf;
    ASSERT_TRUE(cv::imencode(ext, frame, buf));
    const std::string dir = EditedCaptures("cut" + ext.substr(1), [&](nlohmann::json& j) {
      for (auto& g : j["groups"])
        for (auto& f : g["files"])
          if (f == "frame_002.png") f = "frame_002" + ext;
    });
    std::ofstream(dir + "/frame_002" + ext, std::ios::binary).write(reinterpret_cast<const char*>(buf.data()),
                                                                    static_cast<std::streamsize>(buf.size() * 2 / 3));
    const auto r = RunFringe({"reconstruct", "--captures", dir, "--out", P("x.ply")});
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("frame_002" + ext + ": truncated"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(P("x.ply")));
  }
}

// A matrix of an integer type would read silently changed (fx 1000 as 8-bit 255, and a scan of a
// few hundred points): refused, naming the matrix's dt.
TEST_F(Reliability, IntegerCalibrationMatricesAreRefused) {
  std::string yaml = Read(P("sim/calibration.yaml"));
  const size_t at = yaml.find("dt: d");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 5, "dt: u");
  Write("u8_calibration.yaml", yaml);
  ExpectFails({"reconstruct", "--captures", P("sim"), "--calib", P("u8_calibration.yaml"), "--out", P("x.ply")}, 1,
              "camera_matrix.dt: 'u' is an integer type", P("x.ply"));
}

TEST_F(Reliability, SequenceNumbersAreReadStrictly) {
  ExpectFails({"reconstruct", "--captures", EditedCaptures("overflow", [](auto& j) { j["pattern"]["offset"] = 0.5; }),
               "--out", P("control.ply")}, 0, "");  // a control: the edit itself is harmless
  // 1e999 cannot be written by nlohmann; put it in by text.
  std::string text = Read(P("sim/sequence.json"));
  text.replace(text.find('{'), 1, "{\"junk\": 1e999, ");
  fs::copy(P("sim"), P("huge_number"), fs::copy_options::recursive);
  std::ofstream(P("huge_number/sequence.json")) << text;
  ExpectFails({"reconstruct", "--captures", P("huge_number"), "--out", P("x.ply")}, 1, "huge_number/sequence.json");
  ExpectFails({"reconstruct", "--captures", EditedCaptures("big_steps", [](auto& j) { j["groups"][0]["steps"] = 4294967299ULL; }),
               "--out", P("x.ply")}, 1, "groups[0].steps");
  ExpectFails({"reconstruct", "--captures", EditedCaptures("frac_steps", [](auto& j) { j["groups"][0]["steps"] = 3.7; }),
               "--out", P("x.ply")}, 1, "groups[0].steps");
  ExpectFails({"reconstruct", "--captures", EditedCaptures("wide", [](auto& j) { j["projector"]["width"] = 4294968320LL; }),
               "--out", P("x.ply")}, 1, "projector.width");
  ExpectFails({"reconstruct", "--captures", EditedCaptures("equal_shifts", [](auto& j) {
                 j["groups"][0]["shifts_rad"] = {0.5, 0.5, 0.5};
               }), "--out", P("x.ply")}, 1, "shifts_rad", P("x.ply"));
}

TEST_F(Reliability, BadOptionsExitTwoNamingTheOption) {
  for (const auto& [opt, value] : std::vector<std::pair<std::string, std::string>>{
           {"--projector-gamma", "0"}, {"--projector-gamma", "-1"}, {"--projector-gamma", "nan"},
           {"--noise", "-5"}, {"--noise", "nan"}, {"--latency-ms", "inf"}, {"--refresh-hz", "0"}}) {
    ExpectFails({"scan", opt, value, "--out", P("x.ply")}, 2, opt, P("x.ply"));
  }
  ExpectFails({"simulate", "--supersampling", "0", "--out", P("s0")}, 2, "--supersampling", P("s0"));
  // Nonsense that was accepted with exit 0 (issue 28): every number checked against its range,
  // empty strings are no numbers, and a flag that does not apply is refused.
  for (const auto& [opt, value] : std::vector<std::pair<std::string, std::string>>{
           {"--range", "0"}, {"--range", "-1"}, {"--range", "nan"}, {"--range", "inf"}, {"--profile-row", "-1"},
           {"--edge-margin", "-1"}, {"--range", ""}}) {
    ExpectFails({"evaluate", "--cloud", P("x.ply"), "--truth", P("sim"), opt, value}, 2, opt);
  }
  for (const char* value : {"nan", "inf", "-1", ""})
    ExpectFails({"mesh", "--in", P("x.ply"), "--out", P("m.ply"), "--max-edge-factor", value}, 2, "--max-edge-factor", P("m.ply"));
  for (const auto& [opt, value] : std::vector<std::pair<std::string, std::string>>{
           {"--mrf-seed", "-1"}, {"--search-window", "nan,0,10,10"}, {"--min-modulation", ""}, {"--min-gamma", "nan"}}) {
    ExpectFails({"reconstruct", "--captures", P("sim"), "--out", P("x.ply"), opt, value}, 2, opt, P("x.ply"));
  }
  ExpectFails({"reconstruct", "--captures", P("sim"), "--captures-left", P("sim"), "--out", P("x.ply")}, 2,
              "do not apply", P("x.ply"));
  ExpectFails({"reconstruct", "--captures", P("sim"), "--epipolar-band", "3", "--out", P("x.ply")}, 2, "--epipolar-band",
              P("x.ply"));
  ExpectFails({"calibrate", "gamma", "--device", "folder", "--captures", P("sim"), "--camera-size", "320x256", "--out",
               P("g.yaml")}, 2, "--camera-size", P("g.yaml"));
}

TEST_F(Reliability, ImplausibleCalibrationsGiveAnErrorNotAnEmptyFile) {
  std::string far = Read(P("sim/calibration.yaml"));
  const auto t = far.find("translation");
  const auto d = far.find("data: [", t) + 7;
  far.replace(d, far.find(',', d) - d, "5.0e+05");
  Write("far.yaml", far);
  ExpectFails({"reconstruct", "--captures", P("sim"), "--calib", P("far.yaml"), "--out", P("x.ply")}, 1, "no valid points",
              P("x.ply"));
  std::string tiny = Read(P("sim/calibration.yaml"));
  const auto k = tiny.find("data: [", tiny.find("camera_matrix")) + 7;
  tiny.replace(k, tiny.find(',', k) - k, "1.0e-03");
  Write("tiny.yaml", tiny);
  ExpectFails({"reconstruct", "--captures", P("sim"), "--calib", P("tiny.yaml"), "--out", P("x.ply")}, 1, "focal", P("x.ply"));
}

TEST_F(Reliability, WritesAreCheckedAndDeviceNodesWrittenInPlace) {
  ExpectFails({"calibrate", "gamma", "--levels", "5", "--camera-size", "320x256", "--out", "/dev/full"}, 1, "No space left");
  struct stat st {};
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "never renamed over";
  const auto r = RunFringe({"calibrate", "gamma", "--levels", "5", "--camera-size", "320x256", "--out", "/dev/null"});
  EXPECT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/null stays a device";
  fs::create_directories(P("a_folder.ply"));
  ExpectFails({"reconstruct", "--captures", P("sim"), "--out", P("a_folder.ply")}, 1, "is a folder");
  // A simulation that cannot be completed leaves no folder behind.
  ExpectFails({"simulate", "--preset", "no_such_preset", "--out", P("never")}, 2, "no_such_preset", P("never"));
}

// A file whose contents carry terminal escapes: the message quotes them escaped.
TEST_F(Reliability, MessagesEscapeControlCharactersFromFiles) {
  Write("escape.ply", "ply\nformat binary_little_endian 1.0\nelement \x1b[2J\x1b]0;pwned\x07 5\nproperty float x\nend_header\n");
  const auto r = RunFringe({"mesh", "--in", P("escape.ply"), "--out", P("escape_out.ply")});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << "no raw escape reaches the terminal";
  EXPECT_EQ(r.err.find('\x07'), std::string::npos);
  EXPECT_NE(r.err.find("\\x1b[2J\\x1b]0;pwned\\x07"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(P("escape_out.ply")));
}

// Clouds are checked before any PCL search sees them: infinite and huge coordinates (FLANN's
// arithmetic asserts on them) and too few points for the method (RANSAC and ICP crashed on 3).
TEST_F(Reliability, CloudsAreCheckedBeforeTheSearchesSeeThem) {
  auto ply = [&](const std::string& name, const std::vector<std::array<float, 3>>& pts) {
    std::string t = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(pts.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    for (const auto& p : pts) t += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
    Write(name, t);
    return P(name);
  };
  std::vector<std::array<float, 3>> grid;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 30; ++x) grid.push_back({float(x), float(y), float(500 + (x * y) % 7)});
  const std::string good = ply("grid.ply", grid);
  auto with = [&](const std::string& name, std::array<float, 3> bad) {
    auto pts = grid;
    pts[17] = bad;
    pts[401] = bad;
    return ply(name, pts);
  };
  const std::string inf = with("inf.ply", {1, std::numeric_limits<float>::infinity(), 2});
  const std::string huge = with("huge.ply", {1, 1e30f, 2});
  const std::string three = ply("three.ply", {{0, 0, 500}, {1, 0, 500}, {0, 1, 500}});
  for (const char* method : {"features", "icp"}) {
    SCOPED_TRACE(method);
    for (const std::string& bad : {inf, huge}) {
      ExpectFails({"register", "--scans", good, bad, "--method", method, "--out", P("merged.ply"), "--poses", P("poses.json")}, 1,
                  fs::path(bad).stem().string() + "': 2 of 900 points have infinite coordinates", P("merged.ply"));
      EXPECT_FALSE(fs::exists(P("poses.json")));
    }
    ExpectFails({"register", "--scans", good, three, "--method", method, "--out", P("merged.ply")}, 1,
                "'three' has 3 valid points; --method " + std::string(method) + " needs at least", P("merged.ply"));
  }
  // The mesh filter's outlier search, the same.
  ExpectFails({"mesh", "--in", huge, "--filter", "--out", P("filtered.ply")}, 1, "2 of 900 points have infinite", P("filtered.ply"));
}

// Outputs of several files are one set: on a full disk (here a file-size limit, the same ENOSPC-
// like failure for the writer) every file of the set stays as it was, never some new and some old.
TEST_F(Reliability, MultiFileOutputsAreWrittenAsOneSet) {
  const std::string fringe = FRINGE_CLI_PATH;
  auto bytes = [&](const std::string& f) { return fs::exists(f) ? Read(f) : std::string("(absent)"); };
  // A textured OBJ: OBJ + MTL + PNG.
  ASSERT_EQ(RunFringe({"scan", "--preset", "plane500", "--camera-size", "320x256", "--out", P("set.obj")}).code, 0);
  const std::string obj = bytes(P("set.obj")), mtl = bytes(P("set.mtl")), png = bytes(P("set.png"));
  ASSERT_GT(obj.size(), 400000u);
  ASSERT_LT(png.size(), 150000u);
  // 200 KiB: the texture and its material fit, the OBJ does not.
  const std::string limited = "sh -c 'trap \"\" XFSZ; ulimit -f 400; exec \"$0\" \"$@\"' " + fringe;
  int code = std::system((limited + " scan --preset sphere --camera-size 320x256 --out " + P("set.obj") + " >/dev/null 2>&1").c_str());
  EXPECT_NE(code, 0) << "the OBJ cannot be written";
  EXPECT_EQ(bytes(P("set.obj")), obj);
  EXPECT_EQ(bytes(P("set.mtl")), mtl);
  EXPECT_EQ(bytes(P("set.png")), png) << "the new texture must not replace the old one alone";
  // register: the merged cloud and the poses.
  ASSERT_EQ(RunFringe({"simulate", "--preset", "plane500", "--camera-size", "320x256", "--supersampling", "1", "--out",
                       P("set_sim")}).code, 0);
  ASSERT_EQ(RunFringe({"reconstruct", "--captures", P("set_sim"), "--out", P("view_a.ply")}).code, 0);
  fs::copy_file(P("view_a.ply"), P("view_b.ply"), fs::copy_options::overwrite_existing);
  const std::vector<std::string> reg = {"register", "--scans", P("view_a.ply"), P("view_b.ply"), "--method", "icp",
                                        "--out", P("set_merged.ply"), "--poses", P("set_poses.json")};
  const auto first = RunFringe(reg);
  ASSERT_EQ(first.code, 0) << first.err;
  const std::string merged = bytes(P("set_merged.ply")), poses = bytes(P("set_poses.json"));
  ASSERT_GT(merged.size(), 400000u);
  Write("set_poses.json", "{\"views\": []}\n");  // an older file, to see whether it is replaced
  std::string cmd = limited;
  for (size_t i = 1; i < reg.size(); ++i) cmd += " " + reg[i];
  code = std::system((cmd + " >/dev/null 2>&1").c_str());
  EXPECT_NE(code, 0);
  EXPECT_EQ(bytes(P("set_merged.ply")), merged);
  EXPECT_EQ(bytes(P("set_poses.json")), "{\"views\": []}\n") << "the poses must not be replaced alone";
  // A registration that fails writes nothing.
  Write("lonely.ply", "ply\nformat ascii 1.0\nelement vertex 200\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  {
    std::ofstream out(P("lonely.ply"), std::ios::app);
    for (int i = 0; i < 200; ++i) out << 9000 + i % 20 << " " << 7000 + i / 20 << " " << 50000 << "\n";
  }
  ExpectFails({"register", "--scans", P("view_a.ply"), P("lonely.ply"), "--method", "icp", "--out", P("fail_merged.ply"),
               "--poses", P("fail_poses.json")}, 1, "register", P("fail_merged.ply"));
  EXPECT_FALSE(fs::exists(P("fail_poses.json")));
}

// Sizes within an option's range are still budgeted against the memory there is: under
// `ulimit -v 2000000` a 16384x16384 view (2.9 GB of maps and image) is refused before allocating.
TEST_F(Reliability, OmniViewsAreBudgetedBeforeAllocating) {
  const fs::path data = fs::path(FRINGE_SHARED_DATA_DIR) / "omni_catadioptric_vmr";
  if (!fs::exists(data / "VMRImage0.jpg")) GTEST_SKIP() << "no real data at " << data;
  const std::string limited = std::string("sh -c 'ulimit -v 2000000; exec \"$0\" \"$@\"' ") + FRINGE_CLI_PATH;
  const std::string common = " --calib " + (data / "calib_results_catadioptric.txt").string() + " --in " +
                             (data / "VMRImage0.jpg").string() + " --out " + P("big.png");
  for (const std::string& args : {std::string(" omni undistort --size 16384x16384"), std::string(" omni panorama --width 16384 --height 16384")}) {
    const std::string cmd = limited + args + common + " 2>" + P("budget.err");
    EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 1) << args << ": " << Read(P("budget.err"));
    EXPECT_NE(Read(P("budget.err")).find("16384x16384 needs"), std::string::npos) << Read(P("budget.err"));
    EXPECT_FALSE(fs::exists(P("big.png")));
  }
}

// The classes once more, each as the CLI meets it under `ulimit -v 2000000` and
// `timeout 30`: exit 1 with a message naming the file, no output, no crash, no hang.
TEST_F(Reliability, BadInputsFailCleanlyUnderMemoryAndTimeLimits) {
  const std::string limited =
      std::string("sh -c 'ulimit -v 2000000; exec timeout 30 \"$0\" \"$@\"' ") + FRINGE_CLI_PATH;
  auto run = [&](const std::string& args) {
    const int status = std::system((limited + " " + args + " >/dev/null 2>" + P("limited.err")).c_str());
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, Read(P("limited.err")));
  };
  struct Case {
    std::string what, args, names, output;
  };
  std::vector<Case> cases;
  // Deep nesting of a block sequence.
  std::string deep = "%YAML:1.0\ncamera:\n";
  for (int i = 0; i < 100000; ++i) deep += "- ";
  Write("limited_deep.yaml", deep + "1\n");
  cases.push_back({"deep YAML", "reconstruct --captures " + P("sim") + " --calib " + P("limited_deep.yaml") + " --out " +
                                    P("l1.ply"), "limited_deep.yaml", P("l1.ply")});
  // A decompression bomb as a frame, a truncated JPEG as a frame.
  fs::copy(P("sim"), P("limited_bomb"), fs::copy_options::recursive);
  {
    auto be = [](uint32_t v) { return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; };
    auto crc = [](const std::string& t) {
      uint32_t c = 0xffffffffu;
      for (unsigned char b : t) {
        c ^= b;
        for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      }
      return c ^ 0xffffffffu;
    };
    auto chunk = [&](const std::string& type, const std::string& data) { return be(data.size()) + type + data + be(crc(type + data)); };
    std::ofstream(P("limited_bomb/frame_000.png"), std::ios::binary)
        << std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", be(16384) + be(16383) + std::string{16, 6, 0, 0, 0}) +
               chunk("IDAT", std::string(64, 0)) + chunk("IEND", "");
  }
  cases.push_back({"decompression bomb", "reconstruct --captures " + P("limited_bomb") + " --out " + P("l2.ply"),
                   "frame_000.png: its header claims 16384x16383", P("l2.ply")});
  // One frame named by 204,803 entries of sequence.json.
  {
    auto j = nlohmann::json::parse(Read(P("sim/sequence.json")));
    auto& g = j["groups"][0];
    g["steps"] = 204803;
    g["files"] = std::vector<std::string>(204803, "frame_000.png");
    fs::create_directories(P("limited_many"));
    fs::copy_file(P("sim/frame_000.png"), P("limited_many/frame_000.png"));
    fs::copy_file(P("sim/calibration.yaml"), P("limited_many/calibration.yaml"));
    j["groups"] = nlohmann::json::array({g});
    std::ofstream(P("limited_many/sequence.json")) << j.dump();
  }
  cases.push_back({"one frame named 204,803 times", "reconstruct --captures " + P("limited_many") + " --out " + P("l3.ply"),
                   "sequence.json", P("l3.ply")});
  // 110 M vertices claimed by an ASCII PLY of two.
  Write("limited_huge.ply", "ply\nformat ascii 1.0\nelement vertex 110000000\nproperty float x\nproperty float y\n"
                            "property float z\nend_header\n0 0 0\n1 1 1\n");
  cases.push_back({"huge ASCII count", "mesh --in " + P("limited_huge.ply") + " --out " + P("l4.ply"), "limited_huge.ply",
                   P("l4.ply")});
  // A FIFO where a calibration is expected.
  ASSERT_EQ(::mkfifo(P("limited_fifo.yaml").c_str(), 0644), 0);
  cases.push_back({"FIFO", "reconstruct --captures " + P("sim") + " --calib " + P("limited_fifo.yaml") + " --out " + P("l5.ply"),
                   "limited_fifo.yaml: is not a regular file", P("l5.ply")});
  // A cloud of three points to register.
  Write("limited_three.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                             "end_header\n0 0 500\n1 0 500\n0 1 500\n");
  cases.push_back({"three points", "register --scans " + P("limited_three.ply") + " " + P("limited_three.ply") +
                                       " --method features --out " + P("l6.ply"), "limited_three", P("l6.ply")});
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const auto [code, err] = run(c.args);
    EXPECT_EQ(code, 1) << err;
    EXPECT_NE(err.find(c.names), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(c.output));
  }
}

TEST_F(Reliability, CorruptProjectsAreRefusedNeverReplaced) {
  fs::create_directories(P("corrupt"));
  Write("corrupt/project.json", "{\"format\": \"fringe-project\", \"version\": 2, \"scans\": [ {\"name\": 3");
  const std::string before = Read(P("corrupt/project.json"));
  ExpectFails({"scan", "--project", P("corrupt"), "--out", P("c.ply"), "--no-mesh"}, 1, "project.json");
  EXPECT_EQ(Read(P("corrupt/project.json")), before);
}

TEST_F(Reliability, ConcurrentScansIntoOneProjectKeepBoth) {
  const std::string project = P("shared_project");
  // Two processes: the CLI twice at once (in-process runs would share gtest's captured streams).
  const std::string fringe = FRINGE_CLI_PATH;
  const std::string scan = fringe + " scan --no-mesh --camera-size 320x256 --project " + project + " --out ";
  const std::string cmd = scan + P("a.ply") + " >/dev/null 2>&1 & " + scan + P("b.ply") + " >/dev/null 2>&1; wait";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  auto p = pipeline::LoadProject(project);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->scans.size(), 2u) << "neither scan is lost";
  for (const auto& e : fs::recursive_directory_iterator(project))
    EXPECT_FALSE(base::IsTemporaryName(e.path().filename().string())) << e.path();
}

TEST_F(Reliability, DegenerateCalibrationViewSetsAreRefused) {
  // A 640 x 512 camera: the refusals do not depend on the image size.
  ASSERT_EQ(RunFringe({"simulate", "--preset", "board", "--board", "chessboard:9x6:25mm", "--views", "4", "--no-fringes",
                       "--camera-size", "640x512", "--out", P("cal")}).code, 0);
  const cv::Mat board = cv::imread(P("cal/board_00.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(board.size(), cv::Size(640, 512)) << "simulate --board takes --camera-size";
  fs::create_directories(P("same"));
  for (int i = 0; i < 8; ++i) fs::copy(P("cal/board_01.png"), P("same/b" + std::to_string(100 + i) + ".png"));
  ExpectFails({"calibrate", "camera", "--board", "chessboard:9x6:25mm", "--images", P("same") + "/*.png", "--out", P("d.yaml")},
              1, "distinct board poses", P("d.yaml"));
  ExpectFails({"calibrate", "stereo", "--board", "chessboard:9x6:25mm", "--left", P("cal") + "/board_0*.png", "--right",
               P("cal") + "/board_0*.png", "--out", P("s.yaml")}, 1, "same images", P("s.yaml"));
}

}  // namespace
}  // namespace fringe
