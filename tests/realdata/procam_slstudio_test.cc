// Real captures (../shared/data/procam_slstudio, SLStudio's example data, 3 board poses with 2x3
// phase shifts in both directions): camera, projector and stereo calibration from the CLI must be
// no worse than the OpenCV re-run of SLStudio's procedure on the same poses (same models), and the
// projector_from_camera translation within 3 mm of SLStudio's own result. Skipped, with the
// reason, when the data folder is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "core/decode/spatial_unwrap.h"
#include "core/geometry/calibration_io.h"
#include "tests/support/run_fringe.h"

namespace fringe {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using testing_support::RunFringe;

fs::path DataDir() {
  if (const char* d = std::getenv("FRINGE_DATA_DIR")) return fs::path(d) / "procam_slstudio";
  return fs::path(FRINGE_SHARED_DATA_DIR) / "procam_slstudio";
}

class ProcamSlstudio : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = DataDir();
    if (!fs::exists(data_ / "calseq1" / "frameSeq_00.png"))
      GTEST_SKIP() << "real data not found at " << data_ << " (set FRINGE_DATA_DIR)";
    root_ = fs::temp_directory_path() / ("fringe_realdata_" + std::to_string(::getpid()));
    fs::create_directories(root_);
    // Describe each pose's captures for the CLI: SLStudio projects
    // I_k = 0.5 (1 + cos(2 pi x / pitch - 2 pi k / 3)) on a 1824 x 1140 screen.
    for (int s : {1, 4, 5}) {
      const fs::path src = data_ / ("calseq" + std::to_string(s));
      auto files = [&](int a, int b) {
        json f = json::array();
        for (int i = a; i < b; ++i) f.push_back((src / cv::format("frameSeq_%02d.png", i)).string());
        return f;
      };
      const json shifts = {0.0, -2 * M_PI / 3, -4 * M_PI / 3};
      json seq = {{"projector", {{"width", 1824}, {"height", 1140}}},
                  {"groups",
                   {{{"type", "phase_shift"}, {"direction", "vertical"}, {"pitch_px", 114}, {"steps", 3},
                     {"shifts_rad", shifts}, {"files", files(0, 3)}},
                    {{"type", "phase_shift"}, {"direction", "vertical"}, {"pitch_px", 1824}, {"steps", 3},
                     {"shifts_rad", shifts}, {"files", files(3, 6)}},
                    {{"type", "phase_shift"}, {"direction", "horizontal"}, {"pitch_px", 71.25}, {"steps", 3},
                     {"shifts_rad", shifts}, {"files", files(6, 9)}},
                    {{"type", "phase_shift"}, {"direction", "horizontal"}, {"pitch_px", 1140}, {"steps", 3},
                     {"shifts_rad", shifts}, {"files", files(9, 12)}}}}};
      const fs::path dir = root_ / ("calseq" + std::to_string(s));
      fs::create_directories(dir);
      std::ofstream(dir / "sequence.json") << seq.dump(1);
      folders_.push_back(dir.string());
      // The board image of SLStudio's procedure: max(frames 3..5), for the camera-only run.
      cv::Mat m = cv::imread((src / "frameSeq_03.png").string(), cv::IMREAD_GRAYSCALE);
      for (int i = 4; i <= 5; ++i) cv::max(m, cv::imread((src / cv::format("frameSeq_%02d.png", i)).string(), cv::IMREAD_GRAYSCALE), m);
      const std::string board = (root_ / ("board_" + std::to_string(s) + ".png")).string();
      cv::imwrite(board, m);
      boards_.push_back(board);
    }
    std::ifstream in(data_ / "opencv_recomputed_reference.json");
    reference_ = json::parse(in)["subset_saved_here_calseq_1_4_5"];
    cv::FileStorage xml((data_ / "calibration.xml").string(), cv::FileStorage::READ);
    cv::Mat tp;
    xml["Tp"] >> tp;
    tp.convertTo(tp, CV_64F);
    slstudio_t_ = Eigen::Vector3d(tp.at<double>(0), tp.at<double>(1), tp.at<double>(2));
  }
  void TearDown() override {
    if (!root_.empty()) fs::remove_all(root_);
  }

  std::vector<std::string> RigArgs(const std::string& sub, const std::string& out) const {
    std::vector<std::string> args = {"calibrate", sub, "--board", "chessboard:13x9:10mm", "--dist", "k1",
                                     "--fix-aspect", "--fix-pp", "--projector-dist", "k1k2p1p2",
                                     "--projector-fix-aspect", "--out", out, "--json", "--captures"};
    for (const auto& f : folders_) args.push_back(f);
    return args;
  }

  fs::path data_, root_;
  std::vector<std::string> folders_, boards_;
  json reference_;
  Eigen::Vector3d slstudio_t_;
};

// A little slack for corner-detector differences between OpenCV builds.
constexpr double kSlack = 5e-4;

TEST_F(ProcamSlstudio, CameraCalibrationFromBoardImages) {
  const std::string out = (root_ / "camera.yaml").string();
  std::vector<std::string> args = {"calibrate", "camera", "--board", "chessboard:13x9:10mm", "--dist", "k1",
                                   "--fix-aspect", "--fix-pp", "--out", out, "--json", "--images"};
  args.insert(args.end(), boards_.begin(), boards_.end());
  const auto r = RunFringe(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.Json();
  EXPECT_LE(j["rms_px"].get<double>(), reference_["cam_error"].get<double>() + kSlack);
  EXPECT_NEAR(j["camera"]["fx"].get<double>(), reference_["Kc"][0][0].get<double>(), 3.0);
  auto cam = geometry::ReadCameraCalibration(out);
  ASSERT_TRUE(cam.ok()) << cam.status().ToString();
  EXPECT_EQ(cam->width, 1688);
}

TEST_F(ProcamSlstudio, ProjectorAndStereoCalibrationFromCaptureFolders) {
  for (const std::string sub : {"projector", "stereo"}) {
    const std::string out = (root_ / (sub + ".yaml")).string();
    const auto r = RunFringe(RigArgs(sub, out));
    ASSERT_EQ(r.code, 0) << r.err;
    const json j = r.Json();
    const double cam = j["camera_rms_px"], proj = j["projector_rms_px"], stereo = j["stereo_rms_px"];
    std::printf("%s: camera %.4f (OpenCV %.4f), projector %.4f (%.4f), stereo %.4f (%.4f) px\n", sub.c_str(), cam,
                reference_["cam_error"].get<double>(), proj, reference_["proj_error"].get<double>(), stereo,
                reference_["stereo_error"].get<double>());
    EXPECT_LE(cam, reference_["cam_error"].get<double>() + kSlack);
    EXPECT_LE(proj, reference_["proj_error"].get<double>() + kSlack);
    EXPECT_LE(stereo, reference_["stereo_error"].get<double>() + kSlack);
    const auto& t = j["projector_from_camera"]["translation"];
    const Eigen::Vector3d ours(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
    std::printf("  translation (%.2f, %.2f, %.2f) mm, %.2f mm from SLStudio's\n", ours.x(), ours.y(), ours.z(),
                (ours - slstudio_t_).norm());
    EXPECT_LT((ours - slstudio_t_).norm(), 3.0);
    for (const auto& v : j["views"]) EXPECT_TRUE(v["used"].get<bool>()) << v.dump();
    // The file is a rig calibration the rest of the studio reads, with the uncertainties added.
    auto rig = geometry::ReadRigCalibration(out);
    ASSERT_TRUE(rig.ok()) << rig.status().ToString();
    EXPECT_EQ(rig->projector.width, 1824);
    cv::FileStorage fs(out, cv::FileStorage::READ);
    EXPECT_GT(static_cast<double>(fs["projector_calibration"]["fx_std"]), 0.0);
    EXPECT_NEAR(static_cast<double>(fs["stereo_calibration"]["rms_px"]), stereo, 1e-9);
  }
}

// Spatial unwrapping on real captures (issue 9): the 3 fine vertical images of each pose alone,
// unwrapped quality-guided, agree with the temporally unwrapped 12-image decode up to one whole
// number of turns per region on at least 99 % of the pixels both have.
TEST_F(ProcamSlstudio, ThreeFineImagesUnwrapSpatiallyLikeTheTemporalDecode) {
  for (size_t i = 0; i < folders_.size(); ++i) {
    SCOPED_TRACE(folders_[i]);
    std::ifstream in(fs::path(folders_[i]) / "sequence.json");
    json seq = json::parse(in);
    seq["groups"] = json::array({seq["groups"][0]});  // the fine vertical set only
    const fs::path three = root_ / ("three_" + std::to_string(i));
    fs::create_directories(three);
    std::ofstream(three / "sequence.json") << seq.dump(1);
    const fs::path maps3 = root_ / ("maps3_" + std::to_string(i)), maps = root_ / ("maps_" + std::to_string(i));
    const auto rel = RunFringe({"decode", "--captures", three.string(), "--unwrap", "quality", "--out", maps3.string(), "--json"});
    ASSERT_EQ(rel.code, 0) << rel.err;
    EXPECT_TRUE(rel.Json()["relative"].get<bool>());
    const auto full = RunFringe({"decode", "--captures", folders_[i], "--out", maps.string()});
    ASSERT_EQ(full.code, 0) << full.err;
    const cv::Mat relative = cv::imread((maps3 / "relative_phase_u.tiff").string(), cv::IMREAD_UNCHANGED);
    const cv::Mat absolute = cv::imread((maps / "absolute_phase_u.tiff").string(), cv::IMREAD_UNCHANGED);
    const cv::Mat regions_f = cv::imread((maps3 / "regions_u.tiff").string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(relative.empty() || absolute.empty() || regions_f.empty());
    cv::Mat regions(regions_f.size(), CV_32S);
    for (int k = 0; k < static_cast<int>(regions_f.total()); ++k) {
      const float r = regions_f.at<float>(k);
      regions.at<int>(k) = std::isfinite(r) ? static_cast<int>(r) : -1;
    }
    const decode::TurnAgreement t = decode::CompareUpToTurns(relative, absolute, regions, {});
    EXPECT_GT(t.compared, 100000);
    EXPECT_GE(t.Fraction(), 0.99) << t.agreeing << " of " << t.compared;
    // Many regions are specks cut off by noise; the largest (index 0) must carry a large part of it
    // and agree on its own, with one offset.
    const cv::Mat largest = regions == 0;
    const decode::TurnAgreement big = decode::CompareUpToTurns(relative, absolute, {}, largest);
    EXPECT_GE(big.compared, 0.4 * t.compared);  // measured 50–69 %: the dark squares cut the board
    EXPECT_GE(big.Fraction(), 0.99);
    std::printf("pose %zu: %d of %d pixels agree up to a turn per region (%.4f), %d regions; the largest: %d of %d\n",
                i, t.agreeing, t.compared, t.Fraction(), rel.Json()["vertical"]["regions"].get<int>(), big.agreeing,
                big.compared);
  }
}

}  // namespace
}  // namespace fringe
