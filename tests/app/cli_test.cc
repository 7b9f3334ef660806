// The `fringe` CLI in-process: the documented contract and every bad-input case of the issue.
#include <gtest/gtest.h>

#include "tests/support/fixture_cache.h"
#include "core/pipeline/options_schema.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "core/geometry/omni_io.h"
#include "app/fringe/cli.h"
#include "tests/support/run_fringe.h"
#include "core/mesh/mesh_io.h"
#include "core/pipeline/virtual_calibration.h"
#include "core/geometry/sensor.h"
#include "core/sim/presets.h"
#include <random>
#include "core/registration/poses_io.h"
#include "core/registration/registration.h"

namespace fringe::cli {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using testing_support::Result;
using testing_support::RunFringe;

class CliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("fringe_cli_" + std::to_string(::getpid()));
    fs::create_directories(root_);
    // Rendered once for all the suite's processes (ctest runs each test case on its own).
    std::string err;
    ASSERT_TRUE(testing_support::CachedFixture(
        "cli_sim_640",
        [&](const std::string& d) {
          // plane500 at 640 x 512 (its lens scaled): the CLI's behaviour does not depend on the size.
          const Result r = RunFringe({"simulate", "--preset", "plane500", "--camera-size", "640x512", "--out", d});
          err = r.err;
          return r.code == 0;
        },
        root_ / "sim"))
        << err;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  // A fresh copy of the simulated captures to break.
  std::string Copy(const std::string& name) {
    const fs::path d = root_ / name;
    fs::remove_all(d);
    fs::copy(root_ / "sim", d, fs::copy_options::recursive);
    return d.string();
  }
  std::string P(const std::string& n) const { return (root_ / n).string(); }
  // Expects failure with a message containing `what`, and that `out` was not written.
  void ExpectFails(const std::vector<std::string>& args, const std::string& what, const std::string& out) {
    const Result r = RunFringe(args);
    EXPECT_NE(r.code, 0) << "expected failure: " << what;
    EXPECT_NE(r.err.find(what), std::string::npos) << "stderr: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << out << " must not exist after a failure";
  }
  static fs::path root_;
};
fs::path CliTest::root_;

TEST_F(CliTest, ListsPresets) {
  const Result r = RunFringe({"simulate", "--list"});
  EXPECT_EQ(r.code, 0);
  for (const char* p : {"plane500", "sphere", "step"}) EXPECT_NE(r.out.find(p), std::string::npos);
}

TEST_F(CliTest, OneFringeSetDecodesRelativeAndReconstructRefusesUnlessAccepted) {
  const Result list = RunFringe({"simulate", "--list"});
  for (const char* p : {"step-1freq", "step-markers", "step-centerline", "step-phase-jump", "relief-markers"})
    EXPECT_NE(list.out.find(p), std::string::npos) << p;
  ASSERT_EQ(RunFringe({"simulate", "--preset", "step-1freq", "--camera-size", "640x512", "--out", P("one")}).code, 0);
  const Result dec = RunFringe({"decode", "--captures", P("one"), "--unwrap", "quality", "--out", P("one_maps"), "--json"});
  ASSERT_EQ(dec.code, 0) << dec.err;
  const json j = dec.Json();
  EXPECT_TRUE(j["relative"].get<bool>());
  EXPECT_EQ(j["vertical"]["unwrap"], "quality");
  EXPECT_EQ(j["vertical"]["absolute"], "none");
  EXPECT_GE(j["vertical"]["regions"].get<int>(), 2);  // the step's shadow splits the view
  EXPECT_TRUE(fs::exists(P("one_maps/relative_phase_u.tiff")));
  EXPECT_FALSE(fs::exists(P("one_maps/absolute_phase_u.tiff")));
  const Result text = RunFringe({"decode", "--captures", P("one"), "--out", P("one_maps2")});
  EXPECT_NE(text.out.find("RELATIVE"), std::string::npos) << text.out;
  ExpectFails({"reconstruct", "--captures", P("one"), "--unwrap", "quality", "--out", P("one.ply")},
              "--absolute none", P("one.ply"));
  const Result accepted = RunFringe({"reconstruct", "--captures", P("one"), "--absolute", "none", "--out", P("one.ply"), "--json"});
  ASSERT_EQ(accepted.code, 0) << accepted.err;
  EXPECT_TRUE(accepted.Json()["vertical"]["relative"].get<bool>());
  // Methods the sequence cannot serve, and unknown names.
  ExpectFails({"decode", "--captures", P("one"), "--unwrap", "temporal", "--out", P("no_maps")}, "no 1-period cue",
              P("no_maps"));
  ExpectFails({"decode", "--captures", P("one"), "--absolute", "centerline", "--out", P("no_maps")},
              "no reference-line image", P("no_maps"));
  EXPECT_EQ(RunFringe({"decode", "--captures", P("one"), "--unwrap", "spiral", "--out", P("no_maps")}).code, 2);
  EXPECT_EQ(RunFringe({"decode", "--captures", P("one"), "--search-window", "1,2,3", "--out", P("no_maps")}).code, 2);
  // A 3-image scan from a pattern kind, meshed to OBJ with its fringe-free texture (a half-size
  // camera: 327,680 pixels, two faces for nearly each).
  const Result scan = RunFringe({"scan", "--pattern", "jump", "--camera-size", "640x512", "--out", P("jump_scan.obj"), "--json"});
  ASSERT_EQ(scan.code, 0) << scan.err;
  EXPECT_EQ(scan.Json()["frames"].get<int>(), 3);
  EXPECT_GT(scan.Json()["faces"].get<int>(), 250000);
  EXPECT_TRUE(fs::exists(P("jump_scan.mtl")));
  const cv::Mat tex = cv::imread(P("jump_scan.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(tex.cols, 640);
  EXPECT_EQ(tex.type(), CV_8UC1);
  // A colour camera: the texture is in colour (the orange sphere: red above blue).
  const Result colour =
      RunFringe({"scan", "--preset", "sphere-colour", "--camera-size", "640x512", "--out", P("colour_scan.obj"), "--json"});
  ASSERT_EQ(colour.code, 0) << colour.err;
  const cv::Mat ctex = cv::imread(P("colour_scan.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(ctex.type(), CV_8UC3);
  const cv::Vec3b centre = ctex.at<cv::Vec3b>(250, 350);
  EXPECT_GT(centre[2], centre[0] + 20) << centre;
  // The 6-image set with spatial unwrapping: the cue only fixes each region's order.
  const Result cue = RunFringe({"decode", "--captures", P("sim"), "--unwrap", "quality", "--out", P("cue_maps"), "--json"});
  ASSERT_EQ(cue.code, 0) << cue.err;
  EXPECT_EQ(cue.Json()["vertical"]["absolute"], "cue");
  EXPECT_FALSE(cue.Json()["relative"].get<bool>());
}

// Colour single shot: the calibration's contract keys, and --colour-calib applied by reconstruct.
TEST_F(CliTest, CalibrateColourThenReconstructTheColourShot) {
  // Half-size cameras: the crosstalk and its compensation do not depend on the sensor's size.
  const Result cal = RunFringe({"calibrate", "colour", "--device", "virtual", "--camera-size", "640x512", "--out",
                                P("colour.yaml"), "--json"});
  ASSERT_EQ(cal.code, 0) << cal.err;
  const json c = cal.Json();
  const double before = c["periodic_phase_error_before_rad"].get<double>();
  const double after = c["periodic_phase_error_after_rad"].get<double>();
  EXPECT_GE(before, 3 * after);
  ASSERT_EQ(RunFringe({"simulate", "--preset", "plane500-rgb", "--camera-size", "640x512", "--out", P("rgb")}).code, 0);
  double rms[2];
  for (int with = 0; with < 2; ++with) {
    std::vector<std::string> args = {"reconstruct", "--captures", P("rgb"), "--out", P("rgb.ply")};
    if (with) args.insert(args.end(), {"--colour-calib", P("colour.yaml")});
    ASSERT_EQ(RunFringe(args).code, 0);
    const Result ev = RunFringe({"evaluate", "--cloud", P("rgb.ply"), "--truth", P("rgb"), "--json"});
    ASSERT_EQ(ev.code, 0) << ev.err;
    rms[with] = ev.Json()["rms_mm"].get<double>();
  }
  EXPECT_LE(rms[1], 0.15);  // demixing amplifies the noise a little: 0.128 mm measured
  EXPECT_GE(rms[0], 3 * rms[1]);
  // Not a colour calibration; a mono preset.
  ExpectFails({"reconstruct", "--captures", P("rgb"), "--colour-calib", P("sim/calibration.yaml"), "--out", P("x.ply")},
              "colour_mixing", P("x.ply"));
  ExpectFails({"calibrate", "colour", "--device", "virtual", "--preset", "plane500", "--camera-size", "320x256", "--out",
               P("c2.yaml")},
              "mono camera", P("c2.yaml"));
  // A flag that does not apply is refused (exit 2), not ignored.
  EXPECT_EQ(RunFringe({"calibrate", "colour", "--device", "folder", "--captures", P("rgb"), "--camera-size", "320x256",
                       "--out", P("c3.yaml")}).code, 2);
}

// Live 3D: the contract keys (the rates are machine-dependent: `fringe stream` reports them).
TEST_F(CliTest, StreamReportsRateLatencyAndDrops) {
  const Result r = RunFringe({"stream", "--device", "virtual", "--preset", "sphere-moving", "--size", "320x240",
                              "--seconds", "1", "--cycles", "2", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.Json();
  for (const char* k : {"fps_3d", "latency_ms_median", "latency_ms_p95", "frames", "dropped"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_GT(j["frames"].get<int>(), 0);
  EXPECT_EQ(j["size"], "320x240");
  // A folder replayed, and bad input.
  ASSERT_EQ(RunFringe({"simulate", "--preset", "step-phase-jump", "--out", P("jump")}).code, 0);
  const Result f = RunFringe({"stream", "--device", "folder", "--source", P("jump"), "--seconds", "0.5", "--fps", "5", "--json"});
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_GT(f.Json()["frames"].get<int>(), 0);
  EXPECT_EQ(RunFringe({"stream", "--size", "640by480", "--seconds", "0.1"}).code, 2);
  EXPECT_NE(RunFringe({"stream", "--device", "folder", "--seconds", "0.1"}).code, 0);
  ExpectFails({"stream", "--device", "virtual", "--preset", "step-1freq", "--size", "320x256", "--seconds", "0.2",
               "--cycles", "1"}, "--absolute none", P("never"));
}

// A Gray-code-only capture (plane500-gray without its phase set: 5 bits of 32-pixel stripes with
// inverses) reconstructs on its own, to the stripe centres: the error is the rounding to a
// 32-pixel stripe, RMS 32/√12 = 9.2 projector px, about 9 mm here.
TEST_F(CliTest, GrayCodeAloneReconstructs) {
  ASSERT_EQ(RunFringe({"simulate", "--preset", "plane500-gray", "--out", P("gray_only")}).code, 0);
  json seq;
  {
    std::ifstream in(P("gray_only/sequence.json"));
    in >> seq;
  }
  json groups = json::array();
  for (const auto& g : seq["groups"])
    if (g["type"] != "phase_shift") groups.push_back(g);
  seq["groups"] = groups;
  {
    std::ofstream out(P("gray_only/sequence.json"));
    out << seq.dump(1);
  }
  const Result rec = RunFringe({"reconstruct", "--captures", P("gray_only"), "--out", P("gray_only.ply"), "--json"});
  ASSERT_EQ(rec.code, 0) << rec.err;
  EXPECT_EQ(rec.Json()["vertical"]["unwrap"], "gray");
  const Result ev = RunFringe({"evaluate", "--cloud", P("gray_only.ply"), "--truth", P("gray_only"), "--json"});
  ASSERT_EQ(ev.code, 0) << ev.err;
  EXPECT_GE(ev.Json()["valid_fraction"].get<double>(), 0.95);
  EXPECT_LT(ev.Json()["rms_mm"].get<double>(), 12.0);
  EXPECT_LT(std::abs(ev.Json()["mean_mm"].get<double>()), 1.0);
  const Result dec = RunFringe({"decode", "--captures", P("gray_only"), "--out", P("gray_only_maps")});
  ASSERT_EQ(dec.code, 0) << dec.err;
  EXPECT_NE(dec.out.find("Gray code alone (32-pixel stripes)"), std::string::npos) << dec.out;
  EXPECT_TRUE(fs::exists(P("gray_only_maps/projector_u.tiff")));
  EXPECT_FALSE(fs::exists(P("gray_only_maps/wrapped_phase_u.tiff")));
}

// A Gray-only capture of an object without inverses (white + black + 10 column bits), as
// docs/file-formats.md describes it: clean edges, and the stripe edges remove the staircase.
TEST_F(CliTest, GrayOnlyCaptureOfAnObjectReconstructs) {
  ASSERT_EQ(RunFringe({"simulate", "--preset", "relief-gray", "--out", P("relief_gray")}).code, 0);
  json seq;
  {
    std::ifstream in(P("relief_gray/sequence.json"));
    in >> seq;
  }
  ASSERT_EQ(seq["groups"].size(), 3u);
  EXPECT_EQ(seq["groups"][0]["type"], "white");
  EXPECT_EQ(seq["groups"][1]["type"], "black");
  EXPECT_EQ(seq["groups"][2]["type"], "gray_code");
  EXPECT_EQ(seq["groups"][2]["bits"], 10);
  EXPECT_EQ(seq["groups"][2]["inverse"], false);
  double rms[2] = {0, 0};
  for (int centres = 0; centres < 2; ++centres) {
    std::vector<std::string> args = {"reconstruct", "--captures", P("relief_gray"), "--out", P("relief_gray.ply"), "--json"};
    if (centres) args.push_back("--stripe-centres");
    const Result rec = RunFringe(args);
    ASSERT_EQ(rec.code, 0) << rec.err;
    const Result ev = RunFringe({"evaluate", "--cloud", P("relief_gray.ply"), "--truth", P("relief_gray"), "--json"});
    ASSERT_EQ(ev.code, 0) << ev.err;
    const json j = ev.Json();
    rms[centres] = j["rms_mm"].get<double>();
    EXPECT_GE(j["valid_fraction"].get<double>(), 0.99) << centres;
    // Clean edges: no stray stripes (> 1 mm off). The centres' staircase itself passes 1 mm on
    // the relief's steepest slopes, at 0.26 % of the points.
    EXPECT_LT(j["outlier_fraction"].get<double>(), centres ? 0.01 : 0.001) << centres;
  }
  // Stripe centres: a staircase of ±½ projector pixel (0.42 mm here); the edges remove most of it,
  // down to the 6-image phase-shift scan's level on this scene (0.18 mm).
  EXPECT_LT(rms[0], 0.22) << rms[0];
  EXPECT_GT(rms[1], 1.5 * rms[0]) << rms[1] << " vs " << rms[0];
}

// Gray code on the Tardif–Roy scene: the MRF decode's JSON, the degradation and the study.
TEST_F(CliTest, GrayCodeMrfDecodeAndDegradationStudy) {
  const Result sim = RunFringe({"simulate", "--preset", "planes-gray", "--out", P("planes_gray"), "--contrast-reduction",
                                "40", "--noise", "5", "--supersampling", "1", "--json"});
  ASSERT_EQ(sim.code, 0) << sim.err;
  EXPECT_EQ(sim.Json()["frames"], 40);
  EXPECT_TRUE(fs::exists(P("planes_gray/truth/code_u.tiff")));
  EXPECT_TRUE(fs::exists(P("planes_gray/truth/code_v.tiff")));
  std::map<std::string, json> out;
  for (const char* mrf : {"none", "m1", "m2"}) {
    const Result dec = RunFringe({"decode", "--captures", P("planes_gray"), "--out", P(std::string("pg_") + mrf),
                                  "--method", "graycode", "--mrf", mrf, "--json"});
    ASSERT_EQ(dec.code, 0) << dec.err;
    out[mrf] = dec.Json();
    for (const char* k : {"confident_fraction", "icm_iterations", "energy"}) EXPECT_TRUE(out[mrf].contains(k)) << k;
    const double c = out[mrf]["confident_fraction"].get<double>();
    EXPECT_GT(c, 0.5);
    EXPECT_LT(c, 1.0);  // at K = 40 % and σ = 5 some bits are uncertain
    EXPECT_TRUE(fs::exists(P(std::string("pg_") + mrf + "/confident_bits_u.png")));
  }
  EXPECT_EQ(out["none"]["icm_iterations"], 0);
  EXPECT_GE(out["m1"]["icm_iterations"].get<int>(), 1);
  EXPECT_GT(out["m2"]["energy"].get<double>(), 0);
  EXPECT_EQ(out["m1"]["confident_fraction"], out["none"]["confident_fraction"]);
  // The MRF's codes are closer to the truth than the raw ones.
  const cv::Mat truth = cv::imread(P("planes_gray/truth/code_u.tiff"), cv::IMREAD_UNCHANGED);
  auto error = [&](const char* mrf) {
    const cv::Mat u = cv::imread(P(std::string("pg_") + mrf + "/projector_u.tiff"), cv::IMREAD_UNCHANGED);
    double sum = 0;
    long n = 0;
    for (int y = 0; y < u.rows; ++y)
      for (int x = 0; x < u.cols; ++x)
        if (std::isfinite(u.at<float>(y, x)) && std::isfinite(truth.at<float>(y, x)))
          sum += std::abs(u.at<float>(y, x) - truth.at<float>(y, x)), ++n;
    return sum / std::max(n, 1L);
  };
  EXPECT_LT(error("m1"), error("none"));
  EXPECT_EQ(RunFringe({"decode", "--captures", P("planes_gray"), "--out", P("pg_bad"), "--method", "graycode",
                       "--mrf", "bogus"}).code, 2);
  // A phase-shift capture has no Gray code to decode alone.
  const Result no_gray = RunFringe({"decode", "--captures", P("sim"), "--out", P("pg_bad"), "--method", "graycode"});
  EXPECT_NE(no_gray.code, 0);
  EXPECT_NE(no_gray.err.find("no gray_code group"), std::string::npos) << no_gray.err;

  const Result ex = RunFringe({"experiment", "graycode-degradation", "--out", P("study"), "--width", "96", "--height",
                               "80", "--cameras", "2", "--json"});
  ASSERT_EQ(ex.code, 0) << ex.err;
  std::ifstream csv(P("study/results.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "K,method,code_error_px,disparity_error_px,recovered_pixels");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 7 * 4);  // K = 0..60 step 10, P, Q, M1, M2
  std::ifstream xi(P("study/xi.csv"));
  std::getline(xi, line);
  EXPECT_EQ(line, "xi,method,code_error_px");
  for (const char* png : {"code_error.png", "disparity_error.png", "recovered_pixels.png", "xi.png"})
    EXPECT_FALSE(cv::imread(P(std::string("study/") + png)).empty()) << png;
  EXPECT_EQ(RunFringe({"experiment", "nonsense", "--out", P("study2")}).code, 2);
}

// Two cameras and an uncalibrated projector: the stereo preset's layout and `reconstruct --stereo`.
TEST_F(CliTest, StereoPresetReconstructsByPhaseMatching) {
  // 640 x 512 cameras (the preset's lenses scaled), as the one-camera captures in sim/.
  const Result sim = RunFringe({"simulate", "--preset", "stereo-plane", "--out", P("stereo"), "--supersampling", "1",
                                "--camera-size", "640x512", "--json"});
  ASSERT_EQ(sim.code, 0) << sim.err;
  for (const char* f : {"left/sequence.json", "right/sequence.json", "stereo.yaml", "left/calibration.yaml",
                        "left/truth/depth.tiff"})
    EXPECT_TRUE(fs::exists(P(std::string("stereo/") + f))) << f;
  const Result rec = RunFringe({"reconstruct", "--stereo", "--captures-left", P("stereo/left"), "--captures-right",
                                P("stereo/right"), "--calib", P("stereo/stereo.yaml"), "--out", P("stereo.ply"), "--json"});
  ASSERT_EQ(rec.code, 0) << rec.err;
  std::printf("stereo-plane at 640x512: %ld points\n", rec.Json()["points"].get<long>());
  EXPECT_GT(rec.Json()["points"].get<long>(), 400000 / 4);  // 30 % of the pixels, as at full size
  const Result single = RunFringe({"reconstruct", "--captures", P("stereo/left"), "--out", P("stereo_single.ply")});
  ASSERT_EQ(single.code, 0) << single.err;
  double rms[2];
  for (int k = 0; k < 2; ++k) {
    const Result ev = RunFringe({"evaluate", "--cloud", P(k ? "stereo_single.ply" : "stereo.ply"), "--plane", "--json"});
    ASSERT_EQ(ev.code, 0) << ev.err;
    rms[k] = ev.Json()["rms_mm"].get<double>();
  }
  EXPECT_GT(rms[1], 5 * rms[0]) << rms[0] << " vs " << rms[1];  // the projector's gamma cancels
  // The same folders as a two-camera device: `fringe scan --stereo` replays both cameras, matches
  // them with DIR/stereo.yaml, and the project keeps both cameras' frames.
  const Result scan = RunFringe({"scan", "--device", "folder:" + P("stereo"), "--stereo", "--out", P("stereo_scan.ply"),
                                 "--project", P("stereo_project"), "--json"});
  ASSERT_EQ(scan.code, 0) << scan.err;
  EXPECT_EQ(scan.Json()["method"], "stereo-phase");
  EXPECT_EQ(scan.Json()["calibration"], P("stereo/stereo.yaml"));
  EXPECT_EQ(scan.Json()["points"].get<long>(), rec.Json()["points"].get<long>());  // the same frames, the same match
  std::ifstream manifest(P("stereo_project/project.json"));
  const nlohmann::json project = nlohmann::json::parse(manifest);
  EXPECT_EQ(project["scans"][0]["sensor"], "camera-rig");
  ASSERT_EQ(project["scans"][0]["cameras"].size(), 2u);
  EXPECT_TRUE(fs::exists(P("stereo_project/" + project["scans"][0]["cameras"][1].get<std::string>() + "/frame_017.png")));
  // The stored scan processed again with its stored setup: the same points.
  const Result replay = RunFringe({"reconstruct", "--project", P("stereo_project"), "--scan", "scan_1", "--out",
                                   P("stereo_replay.ply"), "--json"});
  ASSERT_EQ(replay.code, 0) << replay.err;
  EXPECT_EQ(replay.Json()["points"].get<long>(), scan.Json()["points"].get<long>());
  EXPECT_EQ(replay.Json()["scan"], "scan_1");
  EXPECT_EQ(replay.Json()["sensor"], "camera-rig");
  // The preset's two cameras are a camera-rig sensor file; a command that needs a camera +
  // projector names both kinds, and an unknown scan name lists the project's scans.
  std::ifstream rig_file(P("stereo/stereo.yaml"));
  const std::string rig_text((std::istreambuf_iterator<char>(rig_file)), {});
  EXPECT_NE(rig_text.find("sensor: camera-rig"), std::string::npos) << rig_text.substr(0, 200);
  const Result wrong_kind = RunFringe({"reconstruct", "--captures", P("stereo/left"), "--calib", P("stereo/stereo.yaml"),
                                       "--out", P("stereo_bad.ply")});
  EXPECT_NE(wrong_kind.code, 0);
  EXPECT_NE(wrong_kind.err.find("is a camera-rig calibration"), std::string::npos) << wrong_kind.err;
  EXPECT_NE(wrong_kind.err.find("needs a camera-projector calibration"), std::string::npos) << wrong_kind.err;
  const Result no_scan = RunFringe({"reconstruct", "--project", P("stereo_project"), "--scan", "scan_9", "--out",
                                    P("stereo_bad.ply")});
  EXPECT_NE(no_scan.code, 0);
  EXPECT_NE(no_scan.err.find("no scan named 'scan_9' (the project has: scan_1)"), std::string::npos) << no_scan.err;
  const Result one_camera = RunFringe({"scan", "--preset", "plane500", "--stereo", "--out", P("stereo_bad.ply")});
  EXPECT_NE(one_camera.code, 0);
  EXPECT_NE(one_camera.err.find("second one"), std::string::npos) << one_camera.err;
  // Bad input: a folder missing, two folders of different sequences, captures with one fringe
  // direction only.
  EXPECT_EQ(RunFringe({"reconstruct", "--stereo", "--captures-left", P("stereo/left"), "--calib", P("stereo/stereo.yaml"),
                       "--out", P("stereo_bad.ply")}).code, 2);
  const Result unlike = RunFringe({"reconstruct", "--stereo", "--captures-left", P("sim"), "--captures-right",
                                   P("stereo/right"), "--calib", P("stereo/stereo.yaml"), "--out", P("stereo_bad.ply")});
  EXPECT_NE(unlike.code, 0);
  EXPECT_NE(unlike.err.find("different sequences"), std::string::npos) << unlike.err;
  const Result one_dir = RunFringe({"reconstruct", "--stereo", "--captures-left", P("sim"), "--captures-right", P("sim"),
                                    "--calib", P("stereo/stereo.yaml"), "--out", P("stereo_bad.ply")});
  EXPECT_NE(one_dir.code, 0);
  EXPECT_NE(one_dir.err.find("both directions"), std::string::npos) << one_dir.err;
  EXPECT_FALSE(fs::exists(P("stereo_bad.ply")));
}

TEST_F(CliTest, ViewsReliefRegistersByPhaseAndByFeatures) {
  const Result sim = RunFringe({"simulate", "--preset", "views-relief", "--views", "3", "--out", P("views"), "--supersampling",
                                "1", "--camera-size", "640x512", "--json"});
  ASSERT_EQ(sim.code, 0) << sim.err;
  EXPECT_EQ(sim.Json()["views"].size(), 3u);
  std::vector<std::string> scans;
  for (int i = 0; i < 3; ++i) {
    const std::string v = P("views/view" + std::to_string(i));
    ASSERT_TRUE(fs::exists(v + "/calibration.yaml"));
    scans.push_back(P("scan" + std::to_string(i) + ".ply"));
    const Result rec = RunFringe({"reconstruct", "--captures", v, "--out", scans.back()});
    ASSERT_EQ(rec.code, 0) << rec.err;
  }
  auto truth = registration::ReadPoses(P("views/poses.json"));
  ASSERT_TRUE(truth.ok()) << truth.status().ToString();
  ASSERT_EQ(truth->size(), 3u);
  const std::pair<const char*, std::pair<double, double>> methods[] = {{"phase", {0.1, 0.05}}, {"features", {0.5, 0.2}}};
  for (const auto& [method, bound] : methods) {
    SCOPED_TRACE(method);
    // Features on two of the views (registration_test covers four); phase on all three.
    const size_t count = std::string(method) == "features" ? 2 : 3;
    std::vector<std::string> args = {"register", "--scans"};
    args.insert(args.end(), scans.begin(), scans.begin() + count);
    for (const std::string& a : {std::string("--method"), std::string(method), std::string("--out"),
                                 P(std::string("merged_") + method + ".ply"), std::string("--poses"),
                                 P(std::string("poses_") + method + ".json"), std::string("--json")})
      args.push_back(a);
    const Result reg = RunFringe(args);
    ASSERT_EQ(reg.code, 0) << reg.err;
    const json j = reg.Json();
    EXPECT_EQ(j["registered"].get<int>(), static_cast<int>(count));
    EXPECT_GT(j["merged_points"].get<long>(), 20000);  // ~34,000 from half-size views
    for (const auto& v : j["views"]) {
      for (const char* k : {"name", "rotation", "translation", "rms_mm", "overlap"}) EXPECT_TRUE(v.contains(k)) << k;
    }
    auto est = registration::ReadPoses(P(std::string("poses_") + method + ".json"));
    ASSERT_TRUE(est.ok()) << est.status().ToString();
    for (size_t i = 0; i < count; ++i) {
      const geometry::Rigid3& t = (*truth)[i].world_from_view;
      const geometry::Rigid3& e = (*est)[i].world_from_view;
      EXPECT_LT((t.translation - e.translation).norm(), bound.first) << i;
      EXPECT_LT(registration::RotationAngleDeg(t.rotation.transpose() * e.rotation), bound.second) << i;
    }
  }
  // The Poisson surface of the merged points.
  const Result surf = RunFringe({"register", "--scans", scans[0], scans[1], "--surface", P("surface.ply"), "--poisson-depth",
                                 "7", "--json"});
  ASSERT_EQ(surf.code, 0) << surf.err;
  EXPECT_GT(surf.Json()["surface_faces"].get<long>(), 5000);
  auto surface = mesh::ReadMesh(P("surface.ply"));
  ASSERT_TRUE(surface.ok());
  EXPECT_EQ(surface->faces.size(), surf.Json()["surface_faces"].get<size_t>());
  // Units: a scan declared in metres is converted; one in metres that says nothing is refused.
  auto m = mesh::ReadMesh(scans[1]);
  ASSERT_TRUE(m.ok());
  for (auto& p : m->vertices.points) p *= 0.001f;
  ASSERT_TRUE(mesh::WritePointCloud(P("metres.ply"), m->vertices).ok());
  {
    std::ifstream in(P("metres.ply"), std::ios::binary);
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string from = "comment written by Fringe Studio (units: mm)", to = "comment written by Fringe Studio (units: m) ";
    const size_t at = data.find(from);
    ASSERT_NE(at, std::string::npos);
    std::ofstream((P("declared_m.ply")), std::ios::binary) << data.replace(at, from.size(), to);
    std::ofstream((P("undeclared_m.ply")), std::ios::binary) << data.replace(at, to.size(), "comment scanned elsewhere            ");
  }
  const Result declared = RunFringe({"register", "--scans", scans[0], P("declared_m.ply"), "--poses", P("p_m.json"), "--json"});
  EXPECT_EQ(declared.code, 0) << declared.err;
  EXPECT_NE(declared.err.find("converted to mm"), std::string::npos) << declared.err;
  const Result undeclared = RunFringe({"register", "--scans", scans[0], P("undeclared_m.ply"), "--poses", P("p_u.json")});
  EXPECT_EQ(undeclared.code, 1);
  EXPECT_NE(undeclared.err.find("different units"), std::string::npos) << undeclared.err;
  EXPECT_NE(undeclared.err.find("undeclared_m"), std::string::npos) << undeclared.err;
  EXPECT_FALSE(fs::exists(P("p_u.json")));
  // One scan only, and an unknown method.
  EXPECT_EQ(RunFringe({"register", "--scans", scans[0], "--out", P("one.ply")}).code, 2);
  EXPECT_EQ(RunFringe({"register", "--scans", scans[0], scans[1], "--method", "magic", "--out", P("m.ply")}).code, 2);
  EXPECT_FALSE(fs::exists(P("m.ply")));
}

TEST_F(CliTest, ReconstructThenEvaluateAgainstTruthAndPlane) {
  const Result rec = RunFringe({"reconstruct", "--captures", P("sim"), "--calib", P("sim/calibration.yaml"),
                          "--out", P("cloud.ply"), "--json"});
  ASSERT_EQ(rec.code, 0) << rec.err;
  EXPECT_GT(rec.Json()["points"].get<int>(), 0.984 * 640 * 512);  // 98.4 % of the camera's pixels
  const Result ev = RunFringe({"evaluate", "--cloud", P("cloud.ply"), "--truth", P("sim"), "--json", "--error-maps",
                              P("truth_err")});
  ASSERT_EQ(ev.code, 0) << ev.err;
  const json j = ev.Json();
  for (const char* k : {"rms_mm", "mean_mm", "max_mm", "valid_fraction", "outlier_fraction"})
    EXPECT_TRUE(j.contains(k)) << k;
  // The error per camera pixel: its RMS is the reported one, and the preview is there.
  EXPECT_EQ(j["error_map"], P("truth_err/cloud_error.png"));
  const cv::Mat err = cv::imread(P("truth_err/cloud_error.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(err.type(), CV_32F);
  double ss = 0;
  long n = 0;
  for (int y = 0; y < err.rows; ++y)
    for (int x = 0; x < err.cols; ++x)
      if (const float e = err.at<float>(y, x); std::isfinite(e)) ss += e * e, ++n;
  EXPECT_EQ(n, j["points"].get<long>());
  EXPECT_NEAR(std::sqrt(ss / n), j["rms_mm"].get<double>(), 1e-4);
  EXPECT_FALSE(cv::imread(P("truth_err/cloud_error.png")).empty());
  EXPECT_LE(j["rms_mm"].get<double>(), 0.10);
  EXPECT_LE(j["outlier_fraction"].get<double>(), 0.001);
  EXPECT_GE(j["valid_fraction"].get<double>(), 0.99);
  const Result pl = RunFringe({"evaluate", "--cloud", P("cloud.ply"), "--plane", "--json"});
  ASSERT_EQ(pl.code, 0) << pl.err;
  EXPECT_LE(pl.Json()["rms_mm"].get<double>(), 0.10);
  EXPECT_TRUE(pl.Json().contains("peak_to_peak_mm"));
  // Several board orientations in one report, with error maps and row profiles.
  const Result linear = RunFringe({"reconstruct", "--captures", P("sim"), "--method", "linear", "--out", P("linear.ply")});
  ASSERT_EQ(linear.code, 0) << linear.err;
  const Result both = RunFringe({"evaluate", "--plane", "--cloud", P("cloud.ply"), P("linear.ply"), "--error-maps",
                                 P("maps"), "--json"});
  ASSERT_EQ(both.code, 0) << both.err;
  const json b = both.Json();
  ASSERT_EQ(b["boards"].size(), 2u);
  // k1 = -0.08 ignored by the linear method bends the board: worse RMS.
  EXPECT_GT(b["boards"][1]["rms_mm"].get<double>(), 4 * b["boards"][0]["rms_mm"].get<double>());
  EXPECT_GE(b["peak_to_peak_mm"].get<double>(), b["boards"][1]["peak_to_peak_mm"].get<double>());
  double sum_sq = 0, total = 0;  // the combined RMS is over all the boards' points (pipeline::CombineFlatBoards)
  for (const auto& board : b["boards"]) {
    sum_sq += std::pow(board["rms_mm"].get<double>(), 2) * board["points"].get<double>();
    total += board["points"].get<double>();
  }
  EXPECT_NEAR(b["rms_mm"].get<double>(), std::sqrt(sum_sq / total), 1e-9);
  for (const char* f : {"maps/cloud_error.png", "maps/cloud_error.tiff", "maps/linear_profile.csv"})
    EXPECT_TRUE(fs::exists(P(f))) << f;
  const cv::Mat map = cv::imread(P("maps/linear_error.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(map.type(), CV_32F);
  EXPECT_GT(map.cols, 700);
  // Mesh the saved cloud again on the camera grid, as OBJ.
  const Result m = RunFringe({"mesh", "--in", P("cloud.ply"), "--calib", P("sim/calibration.yaml"), "--out",
                        P("mesh.obj"), "--json"});
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_GT(m.Json()["faces"].get<int>(), 0.95 * 2 * 639 * 511);  // 95 % of the grid's triangles
  auto back = mesh::ReadMesh(P("mesh.obj"));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->faces.size(), m.Json()["faces"].get<size_t>());
}

TEST_F(CliTest, ScanVirtualWritesAMeshAndAProject) {
  // Half-size cameras: what is checked is the round trip, not the accuracy.
  const Result r = RunFringe({"scan", "--device", "virtual", "--preset", "plane500", "--camera-size", "640x512", "--out",
                              P("scan.ply"), "--project", P("proj"), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.Json();
  EXPECT_GT(j["faces"].get<int>(), 500000);  // two for nearly each of the 327,680 pixels
  auto m = mesh::ReadMesh(P("scan.ply"));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->faces.size(), j["faces"].get<size_t>());
  const Result r2 = RunFringe({"scan", "--device", "virtual", "--preset", "sphere", "--camera-size", "640x512", "--out",
                               P("sphere.ply"), "--project", P("proj"), "--json"});
  ASSERT_EQ(r2.code, 0) << r2.err;
  // Two scans, each with its own captures (sequence.json inside) and calibration; each
  // reconstructs from what was saved to its own point count.
  std::ifstream in(P("proj/project.json"));
  const json pj = json::parse(in);
  ASSERT_EQ(pj["scans"].size(), 2u);
  EXPECT_NE(pj["scans"][0]["captures"], pj["scans"][1]["captures"]);
  const size_t points[2] = {j["points"].get<size_t>(), r2.Json()["points"].get<size_t>()};
  for (int i = 0; i < 2; ++i) {
    const json& s = pj["scans"][i];
    const std::string caps = P("proj/" + s["captures"].get<std::string>());
    EXPECT_TRUE(fs::exists(caps + "/sequence.json"));
    const std::string calib = P("proj/" + s["calibration"].get<std::string>());
    EXPECT_TRUE(fs::exists(calib));
    const Result rec = RunFringe({"reconstruct", "--captures", caps, "--calib", calib, "--out",
                                  P("rec" + std::to_string(i) + ".ply"), "--json"});
    ASSERT_EQ(rec.code, 0) << rec.err;
    const double got = rec.Json()["points"].get<double>();
    EXPECT_NEAR(got, static_cast<double>(points[i]), 0.005 * points[i]) << s.dump();
  }
  // The same captures through the folder device give the same point count.
  const std::string caps0 = P("proj/" + pj["scans"][0]["captures"].get<std::string>());
  const Result f = RunFringe({"scan", "--device", "folder", "--source", caps0, "--calib",
                        P("proj/" + pj["scans"][0]["calibration"].get<std::string>()), "--out", P("replay.ply"), "--json"});
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_EQ(f.Json()["points"], j["points"]);
  // Without a calibration a folder (which has no calibration.yaml) is refused, naming the fix.
  const Result none = RunFringe({"scan", "--device", "folder", "--source", caps0, "--out", P("x.ply")});
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.err.find("no calibration"), std::string::npos) << none.err;
  EXPECT_FALSE(fs::exists(P("x.ply")));
}

TEST_F(CliTest, ScanPatternDesignsAreTheStudiosAndAreChecked) {
  const Result r = RunFringe({"scan", "--preset", "plane500", "--camera-size", "640x512", "--pattern",
                              "gray:steps=4:periods=32:dirs=v", "--no-mesh", "--out", P("gray.ply"), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.Json();
  EXPECT_EQ(j["pattern"], "gray:steps=4:periods=32:dirs=v");
  // 4 fringe frames + a Gray code of 16 px stripes (half the 32 px pitch) over 1024 px: 6 bits with inverses.
  EXPECT_EQ(j["frames"].get<int>(), 4 + 2 * 6);
  EXPECT_GT(j["valid_fraction"].get<double>(), 0.98);
  for (const char* bad : {"grey", "gray:steps=2", "gray:periods=x", "cue:dirs=q", "cue:speed=3"}) {
    const Result b = RunFringe({"scan", "--preset", "plane500", "--pattern", bad, "--out", P("bad.ply")});
    EXPECT_EQ(b.code, 1) << bad;
    EXPECT_NE(b.err.find("pattern design"), std::string::npos) << b.err;
  }
  // A recording replays its own sequence: a design for a folder is refused.
  ASSERT_EQ(RunFringe({"simulate", "--preset", "plane500", "--camera-size", "320x256", "--out", P("rec")}).code, 0);
  const Result f = RunFringe({"scan", "--device", "folder", "--source", P("rec"), "--pattern", "cue", "--out", P("f.ply")});
  EXPECT_EQ(f.code, 2);
  EXPECT_NE(f.err.find("replays its own"), std::string::npos) << f.err;
}

TEST_F(CliTest, DecodeWritesFloatMapsAndPreviews) {
  const Result r = RunFringe({"decode", "--captures", P("sim"), "--out", P("maps"), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"wrapped_phase_u.tiff", "wrapped_phase_u.png", "projector_u.tiff", "modulation.tiff",
                        "quality.png", "texture.png", "mask.png"})
    EXPECT_TRUE(fs::exists(P("maps/") + f)) << f;
  const cv::Mat u = cv::imread(P("maps/projector_u.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(u.type(), CV_32F);
  const cv::Mat tu = cv::imread(P("sim/truth/projector_u.tiff"), cv::IMREAD_UNCHANGED);
  EXPECT_NEAR(u.at<float>(256, 320), tu.at<float>(256, 320), 0.5);
}

// The omni model from the real catadioptric images (../shared/data; skipped when absent), its
// files, the panorama, and the bad inputs the issue names.
TEST_F(CliTest, CalibrateOmniFromRealCatadioptricImagesAndItsBadInput) {
  const fs::path data = fs::path(FRINGE_SHARED_DATA_DIR) / "omni_catadioptric_vmr";
  if (!fs::exists(data / "VMRImage0.jpg")) GTEST_SKIP() << "no real data at " << data;
  const std::string yaml = P("omni.yaml"), ocam = P("calib_results.txt");
  const Result r = RunFringe({"calibrate", "omni", "--images", (data / "VMRImage*.jpg").string(), "--board",
                              "chessboard:6x7:30mm", "--out", yaml, "--ocam-out", ocam, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  // --json: the last line of stdout.
  std::string last = r.out.substr(0, r.out.find_last_not_of("\n") + 1);
  last = last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
  const json j = json::parse(last);
  EXPECT_LE(j["rms_px"].get<double>(), 0.5);
  EXPECT_LT(std::hypot(j["center"][0].get<double>() - 515.323794, j["center"][1].get<double>() - 382.294245), 2.0);
  EXPECT_EQ(j["taylor"].size(), 5u);
  EXPECT_EQ(j["taylor"][1].get<double>(), 0.0);
  EXPECT_EQ(j["affine"].size(), 3u);
  EXPECT_EQ(j["views_used"].get<int>(), 10);
  ASSERT_EQ(j["views"].size(), 10u);
  for (const auto& v : j["views"]) EXPECT_LT(v["rms_px"].get<double>(), 1.0);
  // Both written models drive the images.
  for (const std::string& calib : {yaml, ocam, (data / "calib_results_catadioptric.txt").string()}) {
    const Result p = RunFringe({"omni", "panorama", "--calib", calib, "--in", (data / "VMRImage0.jpg").string(), "--out",
                                P("pano.png")});
    EXPECT_EQ(p.code, 0) << calib << ": " << p.err;
    EXPECT_EQ(cv::imread(P("pano.png")).size(), cv::Size(1200, 400));
  }
  const Result u = RunFringe({"omni", "undistort", "--calib", yaml, "--in", (data / "VMRImage0.jpg").string(), "--out",
                              P("persp.png"), "--pitch", "60", "--fov", "90", "--size", "640x480"});
  EXPECT_EQ(u.code, 0) << u.err;
  EXPECT_EQ(cv::imread(P("persp.png")).size(), cv::Size(640, 480));
  // Images of different sizes.
  const fs::path mixed = root_ / "omni_mixed";
  fs::create_directories(mixed);
  for (int i = 0; i < 3; ++i) fs::copy_file(data / ("VMRImage" + std::to_string(i) + ".jpg"), mixed / ("v" + std::to_string(i) + ".jpg"),
                                            fs::copy_options::overwrite_existing);
  cv::Mat small;
  cv::resize(cv::imread((data / "VMRImage3.jpg").string()), small, cv::Size(512, 384));
  cv::imwrite((mixed / "a_small.jpg").string(), small);  // first in the glob's order: refused at the second image
  ExpectFails({"calibrate", "omni", "--images", (mixed / "*.jpg").string(), "--board", "chessboard:6x7:30mm", "--out", P("o_mixed.yaml")},
              "a_small.jpg is 512x384", P("o_mixed.yaml"));
  // A board that never appears (the wrong board size).
  ExpectFails({"calibrate", "omni", "--images", (data / "VMRImage0.jpg").string(), (data / "VMRImage1.jpg").string(), "--board",
               "chessboard:9x4:30mm", "--out", P("o_none.yaml")},
              "none of the 2 images", P("o_none.yaml"));
  // A degree the data cannot carry, and one that is not a degree.
  ExpectFails({"calibrate", "omni", "--images", (data / "VMRImage0.jpg").string(), (data / "VMRImage1.jpg").string(), "--board",
               "chessboard:6x7:30mm", "--degree", "12", "--no-center-search", "--out", P("o_high.yaml")},
              "too high for the data", P("o_high.yaml"));
  ExpectFails({"calibrate", "omni", "--images", (data / "VMRImage0.jpg").string(), "--board", "chessboard:6x7:30mm", "--degree",
               "fourteen", "--out", P("o_bad.yaml")},
              "--degree", P("o_bad.yaml"));
  // An OCamCalib file with missing lines.
  std::string text;
  {
    std::ifstream in(data / "calib_results_catadioptric.txt");
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(P("short_calib.txt")) << text.substr(0, text.find("#affine"));
  ExpectFails({"omni", "panorama", "--calib", P("short_calib.txt"), "--in", (data / "VMRImage0.jpg").string(), "--out", P("p2.png")},
              "missing the affine parameters", P("p2.png"));
  // An image of another size than the model's.
  ExpectFails({"omni", "panorama", "--calib", yaml, "--in", (mixed / "a_small.jpg").string(), "--out", P("p3.png")},
              "is 512x384 but the calibration is for 1024x768", P("p3.png"));
  // A model checked on board images: ours and OCamCalib's explain the same three images about
  // equally well (each board's pose fitted, the model fixed).
  double check_rms[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    const std::string calib = k == 0 ? yaml : (data / "calib_results_catadioptric.txt").string();
    const Result c = RunFringe({"omni", "check", "--calib", calib, "--images", (mixed / "v*.jpg").string(), "--board",
                                "chessboard:6x7:30mm", "--json"});
    ASSERT_EQ(c.code, 0) << c.err;
    const json jc = json::parse(c.out);
    EXPECT_EQ(jc["views_used"].get<int>(), 3);
    check_rms[k] = jc["rms_px"].get<double>();
  }
  std::printf("fringe omni check on 3 VMR images: ours %.4f px, OCamCalib's %.4f px\n", check_rms[0], check_rms[1]);
  EXPECT_LT(check_rms[0], 0.5);
  EXPECT_LT(check_rms[1], 1.2 * check_rms[0]);
  ExpectFails({"omni", "check", "--calib", yaml, "--images", (mixed / "a_small.jpg").string(), "--board", "chessboard:6x7:30mm"},
              "the model is for 1024x768 images but", P("none"));
  ExpectFails({"omni", "check", "--calib", P("short_calib.txt"), "--images", (mixed / "v0.jpg").string(), "--board",
               "chessboard:6x7:30mm"},
              "missing the affine parameters", P("none"));
}

// `fringe omni sfm`: two views of a trihedron through the quartic omni model (a model file, a
// matches file with a face label per match), back to the three faces' angles.
TEST_F(CliTest, OmniSfmFindsTheTrihedronsRightAngles) {
  geometry::TaylorOmniCamera cam;
  cam.width = 1280, cam.height = 1024, cam.xc = 640.7, cam.yc = 512.3;
  cam.poly = {-230, 0, 1.15e-3, -4e-7, 5e-10};
  ASSERT_TRUE(geometry::WriteOcamCalibResults(P("quartic.txt"), cam).ok());
  auto look = [](const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
    const Eigen::Vector3d z = (target - eye).normalized(), x = Eigen::Vector3d::UnitZ().cross(z).normalized(), y = z.cross(x);
    Eigen::Matrix3d R;
    R.row(0) = x, R.row(1) = y, R.row(2) = z;
    return geometry::Rigid3(R, -R * eye);
  };
  const Eigen::Vector3d centre(20, 20, 20);
  const geometry::Rigid3 c1 = look(centre + 100 * Eigen::Vector3d(0.45, 1.5, 1.0).normalized(), centre);
  const geometry::Rigid3 c2 = look(centre + 100 * Eigen::Vector3d(1.5, 0.45, 1.0).normalized(), centre);
  {
    std::ofstream m(P("matches.txt"));
    m << "# x1 y1 x2 y2 face\n";
    for (int f = 0; f < 3; ++f)
      for (int i = 1; i < 12; ++i)
        for (int j = 1; j < 12; ++j) {
          Eigen::Vector3d p = Eigen::Vector3d::Zero();
          p((f + 1) % 3) = 5.0 * i;
          p((f + 2) % 3) = 5.0 * j;
          Eigen::Vector2d a, b;
          ASSERT_TRUE(cam.ProjectPoint(c1 * p, &a) && cam.ProjectPoint(c2 * p, &b));
          m << a.x() << ' ' << a.y() << ' ' << b.x() << ' ' << b.y() << ' ' << "xyz"[f] << '\n';
        }
  }
  const Result r = RunFringe({"omni", "sfm", "--calib", P("quartic.txt"), "--matches", P("matches.txt"), "--known-length",
                              "0,10,50", "--out", P("sfm.ply"), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.Json();
  EXPECT_EQ(j["matches"].get<int>(), 363);
  EXPECT_TRUE(j["metric"].get<bool>());
  ASSERT_EQ(j["plane_angles_deg"].size(), 3u);
  for (const auto& a : j["plane_angles_deg"]) EXPECT_NEAR(a["deg"].get<double>(), 90.0, 0.01) << a.dump();
  // The baseline in mm: the two camera centres' distance.
  const Eigen::Vector3d e1 = -(c1.rotation.transpose() * c1.translation), e2 = -(c2.rotation.transpose() * c2.translation);
  const Eigen::Vector3d t(j["translation"][0].get<double>(), j["translation"][1].get<double>(), j["translation"][2].get<double>());
  EXPECT_NEAR(t.norm(), (e1 - e2).norm(), 0.01);
  EXPECT_TRUE(fs::exists(P("sfm.ply")));
  // Bad input: a line that is not a match, too few matches.
  std::ofstream(P("bad_matches.txt")) << "1 2 3 4\n5 6 seven 8\n";
  ExpectFails({"omni", "sfm", "--calib", P("quartic.txt"), "--matches", P("bad_matches.txt"), "--out", P("bad.ply")},
              "bad_matches.txt:2: expected 'x1 y1 x2 y2 [label]'", P("bad.ply"));
  std::ofstream(P("few_matches.txt")) << "600 500 610 505\n620 500 630 505\n";
  ExpectFails({"omni", "sfm", "--calib", P("quartic.txt"), "--matches", P("few_matches.txt"), "--out", P("few.ply")},
              "needs 8", P("few.ply"));
}

TEST_F(CliTest, MissingOrUnreadableImages) {
  const std::string d = Copy("missing");
  fs::remove(fs::path(d) / "frame_002.png");
  ExpectFails({"reconstruct", "--captures", d, "--out", P("o1.ply")}, "frame_002.png: missing frame", P("o1.ply"));
  const std::string u = Copy("unreadable");
  std::ofstream(fs::path(u) / "frame_002.png") << "not a png";
  ExpectFails({"reconstruct", "--captures", u, "--out", P("o2.ply")}, "frame_002.png: not an image", P("o2.ply"));
}

TEST_F(CliTest, ImagesOfDifferentSizes) {
  const std::string d = Copy("sizes");
  cv::Mat img = cv::imread(d + "/frame_003.png", cv::IMREAD_UNCHANGED);
  cv::resize(img, img, cv::Size(320, 256));
  cv::imwrite(d + "/frame_003.png", img);
  ExpectFails({"reconstruct", "--captures", d, "--out", P("o3.ply")}, "frame_003.png: image is 320x256, but",
              P("o3.ply"));
}

TEST_F(CliTest, FewerImagesThanTheSequenceNeeds) {
  const std::string d = Copy("fewer");
  std::ifstream in(d + "/sequence.json");
  json j = json::parse(in);
  j["groups"][1]["files"].erase(2);
  std::ofstream(d + "/sequence.json") << j.dump();
  ExpectFails({"reconstruct", "--captures", d, "--out", P("o4.ply")},
              "groups[1].files: has 2 entries, the set has 3 frames", P("o4.ply"));
}

TEST_F(CliTest, CalibrationForAnotherResolution) {
  const std::string d = Copy("resolution");
  std::ifstream in(d + "/calibration.yaml");
  std::string yaml((std::istreambuf_iterator<char>(in)), {});
  yaml.replace(yaml.find("image_width: 640"), 16, "image_width: 320");
  yaml.replace(yaml.find("image_height: 512"), 17, "image_height: 256");
  std::ofstream(d + "/calibration.yaml") << yaml;
  ExpectFails({"reconstruct", "--captures", d, "--out", P("o5.ply")}, "calibration is for a 320x256 camera",
              P("o5.ply"));
}

TEST_F(CliTest, MalformedYamlAndPly) {
  const std::string d = Copy("yaml");
  std::ofstream(d + "/calibration.yaml") << "%YAML:1.0\n---\ncamera: { image_width: [\n";
  ExpectFails({"reconstruct", "--captures", d, "--out", P("o6.ply")}, "calibration.yaml", P("o6.ply"));
  std::ofstream(P("bad.ply")) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n";
  const Result r = RunFringe({"evaluate", "--cloud", P("bad.ply"), "--plane"});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("bad.ply"), std::string::npos) << r.err;
  ExpectFails({"mesh", "--in", P("bad.ply"), "--out", P("o7.obj")}, "bad.ply", P("o7.obj"));
}

TEST_F(CliTest, DarkAndSaturatedCapturesHaveNoFringeContrast) {
  for (const char* kind : {"dark", "saturated"}) {
    const std::string d = Copy(kind);
    for (int i = 0; i < 6; ++i) {
      const std::string f = d + "/frame_00" + std::to_string(i) + ".png";
      cv::Mat img = cv::imread(f, cv::IMREAD_UNCHANGED);
      img = std::string(kind) == "dark" ? img * 0.02 : img * 8.0;
      cv::imwrite(f, img);
    }
    const Result r = RunFringe({"reconstruct", "--captures", d, "--out", P(std::string(kind) + ".ply")});
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("no fringe contrast: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("% of pixels usable"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(P(std::string(kind) + ".ply")));
  }
}

// Two cameras calibrated from paired board images are written as a camera-rig sensor, which a
// command that needs a camera + projector refuses naming both kinds.
TEST_F(CliTest, CalibrateStereoWritesACameraRig) {
  const auto board = *calib::BoardSpec::Parse("chessboard:9x6:25mm");
  geometry::RigCalibration lit = sim::StandardRig();
  lit.camera = lit.camera.ScaledTo(640, 512);  // the standard lens at half the size: what is checked holds
  geometry::PinholeCamera cam2 = lit.camera;
  cam2.distortion = {-0.05, 0.02, 0, 0, 0};
  const geometry::Rigid3 c2_from_c1 = geometry::Rigid3::LookAt(Eigen::Vector3d(120, 0, 0), Eigen::Vector3d(0, 0, 650));
  geometry::RigCalibration both{lit.camera, cam2, c2_from_c1};  // poses both cameras see whole
  pipeline::BoardPoseOptions po;
  po.min_distance_mm = 600;
  po.max_distance_mm = 800;
  std::mt19937 rng(21);
  const auto poses = pipeline::RandomBoardPoses(board, both, 8, po, &rng);
  ASSERT_EQ(poses.size(), 8u);
  fs::create_directories(P("pair"));
  for (size_t i = 0; i < poses.size(); ++i) {
    auto scene1 = pipeline::BoardScene(board, poses[i], board.square_mm);
    auto scene2 = pipeline::BoardScene(board, c2_from_c1 * poses[i], board.square_mm);
    ASSERT_TRUE(scene1.ok() && scene2.ok());
    geometry::RigCalibration rig2 = lit;
    rig2.camera = cam2;
    rig2.projector_from_camera = lit.projector_from_camera * c2_from_c1.Inverse();
    sim::RenderOptions ro;
    ro.seed = 7 + i;
    ASSERT_TRUE(cv::imwrite(P(cv::format("pair/left_%zu.png", i)), sim::VirtualRig(lit, *scene1, ro).RenderUniform(1.0, 0)));
    ASSERT_TRUE(cv::imwrite(P(cv::format("pair/right_%zu.png", i)), sim::VirtualRig(rig2, *scene2, ro).RenderUniform(1.0, 0)));
  }
  const Result r = RunFringe({"calibrate", "stereo", "--board", "chessboard:9x6:25mm", "--dist", "k1k2", "--left",
                              P("pair") + "/left_*.png", "--right", P("pair") + "/right_*.png", "--out", P("pair.yaml"),
                              "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_LT(r.Json()["stereo_rms_px"].get<double>(), 0.3);
  auto sensor = geometry::ReadSensorCalibration(P("pair.yaml"));
  ASSERT_TRUE(sensor.ok()) << sensor.status().ToString();
  EXPECT_EQ(sensor->kind, geometry::SensorKind::kCameraRig);
  ASSERT_EQ(sensor->cameras.size(), 2u);
  EXPECT_FALSE(sensor->has_projector);
  const double baseline_error = (sensor->Stereo()->right_from_left.translation - c2_from_c1.translation).norm();
  std::printf("stereo from 8 rendered pairs (640x512): baseline off by %.3f mm\n", baseline_error);
  EXPECT_LT(baseline_error, 1.0);
  std::ifstream in(P("pair.yaml"));
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("sensor: camera-rig"), std::string::npos);
  const Result refused = RunFringe({"reconstruct", "--captures", P("sim"), "--calib", P("pair.yaml"), "--out", P("pair.ply")});
  EXPECT_NE(refused.code, 0);
  EXPECT_NE(refused.err.find("is a camera-rig calibration"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(P("pair.ply")));
}

// The option schema: `fringe options --json` prints it, every option is a flag of `fringe scan`
// (and of reconstruct/decode for their groups), and a bad value is refused naming the flag.
TEST_F(CliTest, EveryOptionOfTheSchemaReachesTheCli) {
  const Result r = RunFringe({"options", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json list = r.Json()["options"];
  ASSERT_EQ(list.size(), pipeline::ScanOptionSchema().size());
  for (const auto& o : list)
    for (const char* key : {"name", "flag", "type", "default", "range", "unit", "help", "group"})
      EXPECT_TRUE(o.contains(key)) << o.dump() << " lacks " << key;
  const Result scan_help = RunFringe({"scan", "--help"});
  const Result rec_help = RunFringe({"reconstruct", "--help"});
  const Result dec_help = RunFringe({"decode", "--help"});
  for (const auto& o : pipeline::ScanOptionSchema()) {
    // CLI11 lists "--flag TEXT"; a flag that is a prefix of another is found by its whole word.
    const std::string flag = o.flag + " ";
    EXPECT_NE(scan_help.out.find(flag), std::string::npos) << "fringe scan lacks " << o.flag << " (" << o.name << ")";
    const bool decode_group = o.group == "decode" || o.group == "unwrap" || o.group == "references" || o.group == "graycode";
    if (decode_group) EXPECT_NE(dec_help.out.find(flag), std::string::npos) << "fringe decode lacks " << o.flag;
    if (o.group != "sync" && o.group != "mesh")
      EXPECT_NE(rec_help.out.find(flag), std::string::npos) << "fringe reconstruct lacks " << o.flag;
  }
  // A value outside the range, and one of the wrong type, name the flag and what it takes.
  const Result bad = RunFringe({"reconstruct", "--captures", P("sim"), "--min-gamma", "2", "--out", P("bad_gamma.ply")});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--min-gamma (decode.min_gamma: '2' is not a number in [0, 1])"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(P("bad_gamma.ply")));
  // A schema flag changes the result: a higher modulation threshold keeps fewer points.
  const Result base = RunFringe({"reconstruct", "--captures", P("sim"), "--out", P("mod_a.ply"), "--json"});
  const Result strict = RunFringe({"reconstruct", "--captures", P("sim"), "--min-modulation", "60", "--out", P("mod_b.ply"),
                                   "--json"});
  ASSERT_EQ(base.code, 0) << base.err;
  ASSERT_EQ(strict.code, 0) << strict.err;
  EXPECT_LT(strict.Json()["points"].get<long>(), base.Json()["points"].get<long>());
}

// A scan with non-default decode options (markers, its own thresholds) saved in a project is
// processed again by `fringe reconstruct --project` with those options and its calibration.
TEST_F(CliTest, ReconstructProjectReplaysAScanWithItsOwnOptions) {
  const Result scan = RunFringe({"scan", "--preset", "step-markers", "--absolute", "markers", "--min-modulation", "6",
                                 "--camera-size", "640x512", "--out", P("markers.ply"), "--project", P("markers_project"),
                                 "--json"});
  ASSERT_EQ(scan.code, 0) << scan.err;
  const Result replay = RunFringe({"reconstruct", "--project", P("markers_project"), "--scan", "scan_1", "--out",
                                   P("markers_replay.ply"), "--json"});
  ASSERT_EQ(replay.code, 0) << replay.err;
  EXPECT_EQ(replay.Json()["points"].get<long>(), scan.Json()["points"].get<long>());
  EXPECT_EQ(replay.Json()["vertical"]["absolute"], "markers");
  // The option flags do not apply to a stored scan (it replays its own).
  const Result mixed = RunFringe({"reconstruct", "--project", P("markers_project"), "--scan", "scan_1", "--min-gamma",
                                  "0.2", "--out", P("markers_bad.ply")});
  EXPECT_EQ(mixed.code, 2);
  EXPECT_FALSE(fs::exists(P("markers_bad.ply")));
}

TEST_F(CliTest, UsageErrorsExitNonZero) {
  EXPECT_EQ(RunFringe({}).code, 2);
  EXPECT_EQ(RunFringe({"reconstruct"}).code, 2);                       // --captures required
  EXPECT_EQ(RunFringe({"scan", "--method", "magic", "--out", P("x.ply")}).code, 2);
  EXPECT_EQ(RunFringe({"simulate", "--preset", "teapot", "--out", P("t")}).code, 2);
  EXPECT_EQ(RunFringe({"evaluate", "--cloud", P("x.ply")}).code, 2);   // neither --truth nor --plane
  EXPECT_EQ(RunFringe({"scan", "--help"}).code, 0);
}

TEST_F(CliTest, BenchReportsMediansAndTheOpenCvPeer) {
  // At half size: the report's shape and its peers do not depend on it (the medians are the
  // bench's own business, at the default 1280x1024).
  const Result r = RunFringe({"bench", "--json", "--repeat", "1", "--no-multiview", "--camera-size", "640x512"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.Json();
  EXPECT_TRUE(j.contains("machine"));
  bool peer = false;
  std::set<std::string> names, live_sizes;
  for (const auto& e : j["results"]) {
    for (const char* k : {"name", "size", "median_ms", "peer", "peer_median_ms"}) EXPECT_TRUE(e.contains(k)) << k;
    // Timed on the preset's frames at the asked size, with the peer on the same input; live 3D
    // frames at both of the issue's sizes.
    const std::string name = e["name"].get<std::string>();
    if (name == "live3d_frame") {
      live_sizes.insert(e["size"].get<std::string>());
      EXPECT_GT(e["points"].get<int>(), 10000) << e.dump();
    } else if (name == "omni_world2cam_1M" || name == "omni_calibrate_12_views") {
      // The omni model's entries: their own synthetic inputs.
      EXPECT_EQ(e["size"], name == "omni_world2cam_1M" ? "1M points" : "12x48 corners") << e.dump();
    } else {
      EXPECT_EQ(e["size"], "640x512") << e.dump();
    }
    EXPECT_TRUE(std::isfinite(e["median_ms"].get<double>()) && e["median_ms"].get<double>() > 0) << e.dump();
    EXPECT_EQ(e["peer"].is_null(), e["peer_median_ms"].is_null()) << e.dump();
    if (!e["peer"].is_null()) {
      EXPECT_GT(e["peer_median_ms"].get<double>(), 0) << e.dump();
    }
    if (e["name"] == "wrapped_phase_3step") peer = !e["peer"].is_null();
    if (e["name"] == "quality_unwrap") {
      // Spatial unwrapping on the 20 mm step: ours keeps every pixel in its turn there.
      ASSERT_TRUE(e.contains("wrong_pixels_on_step") && e.contains("compared_pixels_on_step")) << e.dump();
      EXPECT_GT(e["compared_pixels_on_step"].get<int>(), 250000);  // of 327,680
      EXPECT_LE(e["wrong_pixels_on_step"].get<int>(), e["compared_pixels_on_step"].get<int>() / 1000);
      if (!e["peer"].is_null()) {
        EXPECT_TRUE(e.contains("peer_wrong_pixels_on_step")) << e.dump();
      }
    }
    names.insert(name + (name == "live3d_frame" ? "@" + e["size"].get<std::string>() : ""));
  }
  EXPECT_TRUE(peer);
  EXPECT_EQ(names.size(), j["results"].size());  // each benchmark once (live 3D once per size)
  EXPECT_EQ(live_sizes, (std::set<std::string>{"640x480", "1280x1024"}));
  EXPECT_TRUE(names.count("wrapped_phase_3step"));
  EXPECT_TRUE(names.count("quality_unwrap"));
}


// `fringe calibrate` on a small virtual calibration set: the documented output and every bad-input
// case of the calibration issue, each with a specific message and no output file.
class CalibrateCli : public CliTest {
 protected:
  static void SetUpTestSuite() {
    CliTest::SetUpTestSuite();
    pipeline::VirtualCalibrationSet set;
    set.views = 4;
    // A 640 x 512 camera (the standard rig's lens scaled): the messages and the solve's checks do
    // not depend on the size, and detection on a quarter of the pixels keeps the suite quick.
    set.rig.camera = set.rig.camera.ScaledTo(640, 512);
    ASSERT_TRUE(testing_support::CachedFixture(
        "cli_cal4_640", [&](const std::string& d) { return pipeline::WriteVirtualCalibrationSet(d, set).ok(); },
        root_ / "cal"));
    pipeline::VirtualCalibrationSet flat = set;
    flat.fringes = false;
    flat.poses.min_tilt_deg = flat.poses.max_tilt_deg = 0;
    ASSERT_TRUE(testing_support::CachedFixture(
        "cli_flat4_640", [&](const std::string& d) { return pipeline::WriteVirtualCalibrationSet(d, flat).ok(); },
        root_ / "flat"));
  }
  std::vector<std::string> Boards(const std::string& set, int n) const {
    std::vector<std::string> b;
    for (int i = 0; i < n; ++i) b.push_back(P(set + cv::format("/board_%02d.png", i)));
    return b;
  }
  std::vector<std::string> CameraArgs(const std::vector<std::string>& images, const std::string& out,
                                      const std::string& board = "chessboard:9x6:25mm") const {
    std::vector<std::string> a = {"calibrate", "camera", "--board", board, "--dist", "k1k2", "--out", out, "--images"};
    a.insert(a.end(), images.begin(), images.end());
    return a;
  }
};

TEST_F(CalibrateCli, CameraAndRigSucceedWithTheDocumentedJson) {
  const std::string cam_out = P("cam.yaml");
  auto args = CameraArgs({P("cal/board_*.png")}, cam_out);  // a quoted glob
  args.push_back("--json");
  const Result r = RunFringe(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.Json();
  EXPECT_LT(j["rms_px"].get<double>(), 0.3);
  EXPECT_NEAR(j["camera"]["fx"].get<double>(), 1000, 5);  // the rig's 2000 px at half the size
  EXPECT_TRUE(fs::exists(cam_out));
  const Result rig = RunFringe({"calibrate", "projector", "--board", "chessboard:9x6:25mm", "--dist", "k1k2",
                                "--captures", P("cal/view_00"), P("cal/view_01"), P("cal/view_02"), P("cal/view_03"),
                                "--out", P("rig.yaml"), "--json"});
  ASSERT_EQ(rig.code, 0) << rig.err;
  const json k = rig.Json();
  for (const char* key : {"camera_rms_px", "projector_rms_px", "stereo_rms_px"}) EXPECT_LT(k[key].get<double>(), 0.3) << key;
  EXPECT_EQ(k["projector_from_camera"]["rotation"].size(), 3u);
  EXPECT_EQ(k["projector_from_camera"]["translation"].size(), 3u);
  // The rig file scans: reconstruct accepts it.
  EXPECT_TRUE(geometry::ReadRigCalibration(P("rig.yaml")).ok());
}

TEST_F(CalibrateCli, BadInputGetsSpecificMessages) {
  const std::string out = P("bad.yaml");
  // No board in any image (fringe captures of a plain board).
  ExpectFails(CameraArgs({P("sim/frame_000.png"), P("sim/frame_001.png")}, out), "found in none of the 2 inputs", out);
  // Too few views.
  ExpectFails(CameraArgs(Boards("cal", 2), out), "too few views: 2 usable", out);
  // A wrong board size: the message says what was found instead, naming the file.
  ExpectFails(CameraArgs(Boards("cal", 3), out, "chessboard:8x6:25mm"),
              "board_00.png: found a chessboard with 54 inner corners, expected 8x6 = 48", out);
  // All views fronto-parallel.
  ExpectFails(CameraArgs(Boards("flat", 4), out), "degenerate poses", out);
  // Images of different sizes.
  cv::Mat small;
  cv::resize(cv::imread(P("cal/board_01.png"), cv::IMREAD_UNCHANGED), small, cv::Size(320, 256));
  cv::imwrite(P("small.png"), small);
  ExpectFails(CameraArgs({P("cal/board_00.png"), P("small.png"), P("cal/board_02.png")}, out),
              "small.png: image is 320x256 but " + P("cal/board_00.png") + " is 640x512", out);
  // A capture folder with a missing frame.
  fs::copy(root_ / "cal/view_01", root_ / "broken", fs::copy_options::recursive);
  fs::remove(root_ / "broken/frame_004.png");
  ExpectFails({"calibrate", "projector", "--board", "chessboard:9x6:25mm", "--captures", P("cal/view_00"), P("broken"),
               P("cal/view_02"), "--out", out},
              "frame_004.png", out);
  // Fringes in one direction only.
  ExpectFails({"calibrate", "projector", "--board", "chessboard:9x6:25mm", "--captures", P("sim"), "--out", out},
              "needs phase-shift sets in both directions", out);
  // Usage errors.
  EXPECT_EQ(RunFringe({"calibrate", "camera", "--board", "chessboard:9by6:25mm", "--images", "x.png"}).code, 2);
  EXPECT_EQ(RunFringe({"calibrate", "camera", "--board", "chessboard:9x6:25mm", "--dist", "k7", "--images", "x.png"}).code, 2);
  ExpectFails(CameraArgs({P("nothing_*.png")}, out), "no file matches", out);
}

}  // namespace
}  // namespace fringe::cli
