// Calibration sessions end to end on the virtual rig: rendered board images and fringe captures
// (detection, decoding, corner mapping, bundle adjustment) against the exact rig.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <random>
#include <unistd.h>

#include "tests/support/fixture_cache.h"
#include "core/pipeline/calibrate.h"
#include "core/pipeline/calibration_views.h"
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include "core/devices/virtual_devices.h"
#include "core/pipeline/maps_io.h"
#include "core/pipeline/virtual_calibration.h"
#include "core/sim/renderer.h"

namespace fringe::pipeline {
namespace {
namespace fs = std::filesystem;

// The covered fraction of one view's set, for comparing with more views.
double Coverage0(const CalibrationViewSet& set) {
  CalibrationViewSet one(set.kind(), set.board(), set.options());
  if (!set.views().empty()) {
    (void)one.AddImage(set.views()[0].name, set.views()[0].image);
  }
  return one.Coverage().covered_fraction;
}

class VirtualRigCalibration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("fringe_vcal_" + std::to_string(::getpid()));
    VirtualCalibrationSet set;
    set.views = 8;
    set.rig.camera = set.rig.camera.ScaledTo(640, 512);  // the distorted lens at half the size
    // Rendered once for all the suite's processes (ctest runs each test case on its own).
    ASSERT_TRUE(testing_support::CachedFixture(
        "vcal8_640", [&](const std::string& d) { return WriteVirtualCalibrationSet(d, set).ok(); }, dir_));
    truth_ = set.rig;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::vector<std::string> Folders() {
    std::vector<std::string> f;
    for (int i = 0; i < 8; ++i) f.push_back((dir_ / cv::format("view_%02d", i)).string());
    return f;
  }
  static fs::path dir_;
  static geometry::RigCalibration truth_;
};
fs::path VirtualRigCalibration::dir_;
geometry::RigCalibration VirtualRigCalibration::truth_;

// The error of an estimate is within 3 reported standard deviations (plus a floor for the
// renderer's own approximations), and the std is not inflated either.
void ExpectConsistent(const char* what, double estimate, double truth, double std, double floor) {
  EXPECT_LT(std::abs(estimate - truth), 3 * std + floor) << what << ": " << estimate << " vs " << truth << " ± " << std;
  EXPECT_GT(std, 0) << what;
}

TEST_F(VirtualRigCalibration, RigFromRenderedCapturesMatchesTheTruth) {
  RigSessionOptions o;
  o.camera.model = o.projector.model = calib::DistortionModel::kK1K2;
  base::JobContext job;
  auto r = CalibrateRigFromFolders(Folders(), *calib::BoardSpec::Parse("chessboard:9x6:25mm"), o, &job);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->views.size(), 8u);
  for (const auto& v : r->views) EXPECT_TRUE(v.used) << v.source << ": " << v.problem;
  const auto& c = r->camera;
  const auto& p = r->projector;
  std::printf("camera fx %.2f±%.2f cx %.2f±%.2f cy %.2f±%.2f k1 %.4f; projector fx %.2f±%.2f cx %.2f±%.2f cy %.2f±%.2f; rms %.3f %.3f %.3f\n",
              c.camera.fx, c.std.fx, c.camera.cx, c.std.cx, c.camera.cy, c.std.cy, c.camera.distortion[0], p.camera.fx,
              p.std.fx, p.camera.cx, p.std.cx, p.camera.cy, p.std.cy, c.rms_px, p.rms_px, r->stereo.rms_px);
  ExpectConsistent("camera fx", c.camera.fx, truth_.camera.fx, c.std.fx, 0.5);
  ExpectConsistent("camera cx", c.camera.cx, truth_.camera.cx, c.std.cx, 0.5);
  ExpectConsistent("camera cy", c.camera.cy, truth_.camera.cy, c.std.cy, 0.5);
  ExpectConsistent("projector fx", p.camera.fx, truth_.projector.fx, p.std.fx, 0.5);
  ExpectConsistent("projector cx", p.camera.cx, truth_.projector.cx, p.std.cx, 0.5);
  ExpectConsistent("projector cy", p.camera.cy, truth_.projector.cy, p.std.cy, 0.5);
  EXPECT_LT(std::abs(c.camera.fx / truth_.camera.fx - 1), 0.002);
  EXPECT_LT(std::abs(p.camera.fx / truth_.projector.fx - 1), 0.002);
  const Eigen::Vector3d dt = r->rig.projector_from_camera.translation - truth_.projector_from_camera.translation;
  const double dr = Eigen::AngleAxisd(r->rig.projector_from_camera.rotation *
                                      truth_.projector_from_camera.rotation.transpose()).angle() * 180 / M_PI;
  std::printf("translation error (%.3f, %.3f, %.3f) mm, std (%.3f, %.3f, %.3f); rotation error %.4f deg\n", dt.x(),
              dt.y(), dt.z(), r->stereo.translation_std.x(), r->stereo.translation_std.y(), r->stereo.translation_std.z(), dr);
  EXPECT_LT(dt.norm(), 1.0);
  for (int k = 0; k < 3; ++k) ExpectConsistent("translation", dt(k), 0, r->stereo.translation_std(k), 0.1);
  EXPECT_LT(dr, 0.1);
  // Rendered corners are good to ~0.1 px: the RMS says so.
  EXPECT_LT(c.rms_px, 0.25);
  EXPECT_LT(p.rms_px, 0.25);
  EXPECT_GT(job.fraction(), 0.99);
}

// A camera that stops delivering after `good` frames (a cable pulled mid-capture).
class FailingCamera : public devices::Camera {
 public:
  FailingCamera(std::shared_ptr<devices::Camera> inner, int good) : inner_(std::move(inner)), good_(good) {}
  devices::CameraInfo Info() const override { return inner_->Info(); }
  base::Status Capture(cv::Mat* frame) override {
    if (good_-- <= 0) return base::Status::IoError("no frame within 1000 ms");
    return inner_->Capture(frame);
  }

 private:
  std::shared_ptr<devices::Camera> inner_;
  int good_;
};

// Views captured live from devices: a rig pose is shown and captured into a capture folder that
// loads back as the same view, a camera frame is kept as a PNG, and a camera that fails mid-way
// is named with the frame and how many frames are kept where, the set unchanged.
TEST_F(VirtualRigCalibration, ViewsCapturedFromDevicesAreKeptAsFiles) {
  const VirtualCalibrationSet defaults;
  std::mt19937 rng(4);
  const auto poses = RandomBoardPoses(defaults.board, truth_, 1, defaults.poses, &rng);
  ASSERT_EQ(poses.size(), 1u);
  sim::Scenario sc;
  sc.rig = truth_;
  auto scene = BoardScene(defaults.board, poses[0], defaults.board.square_mm);
  ASSERT_TRUE(scene.ok());
  sc.scene = *scene;
  const devices::DeviceSet dev = devices::MakeVirtualDevices(sc);
  const fs::path live = dir_ / "live";

  CalibrationViewSet rig(CalibrationViewSet::Kind::kRig, defaults.board);
  auto r = rig.CaptureRigView(dev, (live / "view_01").string());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->used) << r->problem;
  ASSERT_TRUE(fs::exists(live / "view_01" / "sequence.json"));
  CalibrationViewSet loaded(CalibrationViewSet::Kind::kRig, defaults.board);
  auto l = loaded.AddCaptureFolder((live / "view_01").string());
  ASSERT_TRUE(l.ok() && l->used);
  ASSERT_EQ(loaded.views()[0].projector.image.size(), rig.views()[0].projector.image.size());
  for (size_t i = 0; i < rig.views()[0].projector.image.size(); ++i)
    EXPECT_EQ(loaded.views()[0].projector.image[i], rig.views()[0].projector.image[i]);  // PNG is lossless

  devices::DeviceSet failing = dev;
  failing.camera = std::make_shared<FailingCamera>(dev.camera, 2);
  auto f = rig.CaptureRigView(failing, (live / "view_02").string());
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("camera, frame 3/"), std::string::npos) << f.status().message();
  EXPECT_NE(f.status().message().find("2 frames captured so far are in " + (live / "view_02").string()), std::string::npos)
      << f.status().message();
  EXPECT_FALSE(fs::exists(live / "view_02" / "sequence.json"));
  EXPECT_EQ(rig.views().size(), 1u);

  patterns::PatternSequence white;
  white.projector_width = dev.projector->Width();
  white.projector_height = dev.projector->Height();
  white.groups.resize(1);
  white.groups[0].type = patterns::GroupType::kWhite;
  ASSERT_TRUE(dev.projector->Show(white, 0).ok());
  CalibrationViewSet camera(CalibrationViewSet::Kind::kCamera, defaults.board);
  auto c = camera.CaptureImage(*dev.camera, (live / "cam_01.png").string());
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_TRUE(c->used) << c->problem;
  EXPECT_EQ(c->source, (live / "cam_01.png").string());
  EXPECT_EQ(cv::imread((live / "cam_01.png").string(), cv::IMREAD_UNCHANGED).size(), cv::Size(truth_.camera.width, truth_.camera.height));
  FailingCamera dead(dev.camera, 0);
  auto d = camera.CaptureImage(dead, (live / "cam_02.png").string());
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().message(), "camera: no frame within 1000 ms");
  EXPECT_FALSE(fs::exists(live / "cam_02.png"));
  EXPECT_FALSE(camera.CaptureRigView(dev, (live / "x").string()).ok());  // a camera set takes images
}

TEST_F(VirtualRigCalibration, CancellingStopsTheSession) {
  int calls = 0;
  base::JobContext job([&](const base::Progress&) { return ++calls < 3; });
  auto r = CalibrateRigFromFolders(Folders(), *calib::BoardSpec::Parse("chessboard:9x6:25mm"), {}, &job);
  EXPECT_EQ(r.status().code(), base::StatusCode::kCancelled);
}

TEST_F(VirtualRigCalibration, CameraFromBoardImages) {
  std::vector<std::string> images;
  for (int i = 0; i < 8; ++i) images.push_back((dir_ / cv::format("board_%02d.png", i)).string());
  calib::CameraCalibrationOptions o;
  o.model = calib::DistortionModel::kK1K2;
  auto r = CalibrateCameraFromImages(images, *calib::BoardSpec::Parse("chessboard:9x6:25mm"), o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_LT(std::abs(r->calibration.camera.fx / truth_.camera.fx - 1), 0.002);
  EXPECT_LT(r->calibration.rms_px, 0.25);
}

// The view set the CLI and the wizard share: views one by one, the same refusals, coverage that
// counts the image corners, hints that go away as the poses come in.
TEST_F(VirtualRigCalibration, ViewSetRulesCoverageAndHints) {
  const auto board = *calib::BoardSpec::Parse("chessboard:9x6:25mm");
  CalibrationViewSet set(CalibrationViewSet::Kind::kCamera, board);
  EXPECT_EQ(set.MinViews(), 3);
  EXPECT_FALSE(set.CanSolve().ok());
  EXPECT_EQ(set.Coverage().width, 0);
  ASSERT_FALSE(set.Hints().empty());
  auto first = set.AddImageFile((dir_ / "board_00.png").string());
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_TRUE(first->used);
  EXPECT_EQ(first->corners, 54);
  // One view covers some cells, not the image corners; a solve needs 2 more.
  CoverageReport c = set.Coverage();
  EXPECT_EQ(c.counts.size(), 12u);
  EXPECT_EQ(std::accumulate(c.counts.begin(), c.counts.end(), 0), 54);
  EXPECT_LT(c.covered_fraction, 1.0);
  EXPECT_FALSE(set.CanSolve().ok());
  EXPECT_NE(set.CanSolve().message().find("too few views: 1 usable of 1, at least 3 needed"), std::string::npos)
      << set.CanSolve().message();
  EXPECT_NE(set.HintText().find("2 more view(s)"), std::string::npos) << set.HintText();
  // An image of another size is refused, naming both files (as `fringe calibrate camera` does).
  const std::string small = (dir_ / "small.png").string();
  cv::Mat img = cv::imread((dir_ / "board_01.png").string(), cv::IMREAD_UNCHANGED);
  cv::Mat half;
  cv::resize(img, half, img.size() / 2);
  ASSERT_TRUE(WriteImageAtomically(small, half).ok());
  auto refused = set.AddImageFile(small);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("small.png: image is 320x256 but"), std::string::npos) << refused.status().message();
  EXPECT_NE(refused.status().message().find("board_00.png is 640x512"), std::string::npos);
  auto cli = CalibrateCameraFromImages({(dir_ / "board_00.png").string(), small}, board, {});
  ASSERT_FALSE(cli.ok());
  EXPECT_EQ(cli.status().message(), refused.status().message());
  // A blank image is kept as skipped, with why.
  const std::string blank = (dir_ / "blank.png").string();
  ASSERT_TRUE(WriteImageAtomically(blank, cv::Mat(img.size(), img.type(), cv::Scalar(128))).ok());
  auto skipped = set.AddImageFile(blank);
  ASSERT_TRUE(skipped.ok());
  EXPECT_FALSE(skipped->used);
  EXPECT_FALSE(skipped->problem.empty());
  EXPECT_EQ(set.reports().size(), 2u);
  for (int i = 1; i < 8; ++i) ASSERT_TRUE(set.AddImageFile((dir_ / cv::format("board_%02d.png", i)).string()).ok());
  EXPECT_EQ(set.views().size(), 8u);
  EXPECT_TRUE(set.CanSolve().ok());
  c = set.Coverage();
  EXPECT_GT(c.covered_fraction, Coverage0(set));
  for (const auto& h : set.Hints()) EXPECT_EQ(h.find("more view"), std::string::npos) << h;
  auto solved = set.SolveCamera();
  ASSERT_TRUE(solved.ok()) << solved.status().ToString();
  EXPECT_LT(std::abs(solved->camera.fx / truth_.camera.fx - 1), 0.01);
  // Removing views brings the count (and its message) back.
  while (set.views().size() > 2) set.Remove(0);
  EXPECT_FALSE(set.CanSolve().ok());
}

// Two cameras that see the same rendered board poses: the relative pose is recovered.
TEST(StereoCameras, FromPairedRenderedImages) {
  const auto board = *calib::BoardSpec::Parse("chessboard:9x6:25mm");
  geometry::RigCalibration lit = sim::StandardRig();  // camera 1 + the projector that lights the board
  lit.camera = lit.camera.ScaledTo(640, 512);           // the standard lens at half the size
  geometry::PinholeCamera cam2 = lit.camera;
  cam2.distortion = {-0.05, 0.02, 0, 0, 0};
  const geometry::Rigid3 c2_from_c1 = geometry::Rigid3::LookAt(Eigen::Vector3d(120, 0, 0), Eigen::Vector3d(0, 0, 650));
  geometry::RigCalibration both;  // for picking poses both cameras see whole
  both.camera = lit.camera;
  both.projector = cam2;
  both.projector_from_camera = c2_from_c1;
  BoardPoseOptions po;
  po.min_distance_mm = 600;
  po.max_distance_mm = 800;
  std::mt19937 rng(21);
  const auto poses = RandomBoardPoses(board, both, 10, po, &rng);
  ASSERT_EQ(poses.size(), 10u);
  const fs::path dir = fs::temp_directory_path() / ("fringe_stereo_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<std::string> left, right;
  for (size_t i = 0; i < poses.size(); ++i) {
    auto scene1 = BoardScene(board, poses[i], board.square_mm);
    auto scene2 = BoardScene(board, c2_from_c1 * poses[i], board.square_mm);
    ASSERT_TRUE(scene1.ok() && scene2.ok());
    geometry::RigCalibration rig2 = lit;  // the projector seen from camera 2
    rig2.camera = cam2;
    rig2.projector_from_camera = lit.projector_from_camera * c2_from_c1.Inverse();
    // Only the board moves with the camera frame; the wall stays behind it.
    left.push_back((dir / cv::format("left_%zu.png", i)).string());
    right.push_back((dir / cv::format("right_%zu.png", i)).string());
    sim::RenderOptions ro;
    ro.seed = 7 + i;
    ASSERT_TRUE(WriteImageAtomically(left.back(), sim::VirtualRig(lit, *scene1, ro).RenderUniform(1.0, 0)).ok());
    ASSERT_TRUE(WriteImageAtomically(right.back(), sim::VirtualRig(rig2, *scene2, ro).RenderUniform(1.0, 0)).ok());
  }
  calib::CameraCalibrationOptions o;
  o.model = calib::DistortionModel::kK1K2;
  auto r = CalibrateStereoFromImages(left, right, board, o);
  fs::remove_all(dir);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const double dt = (r->stereo.b_from_a.translation - c2_from_c1.translation).norm();
  const double dr = Eigen::AngleAxisd(r->stereo.b_from_a.rotation * c2_from_c1.rotation.transpose()).angle() * 180 / M_PI;
  std::printf("stereo cameras: RMS %.3f px, translation error %.3f mm, rotation error %.4f deg\n", r->stereo.rms_px, dt, dr);
  EXPECT_LT(r->stereo.rms_px, 0.3);
  EXPECT_LT(dt, 1.0);
  EXPECT_LT(dr, 0.1);
}

// Gamma 2.2 in the virtual projector bends the fringes: a periodic phase error. The ramp recovers
// the exponent, and fringes pre-compensated with the fitted LUT lose at least 5x of the error.
TEST(GammaCalibration, LutRemovesThePeriodicPhaseError) {
  auto sc = sim::MakePreset("plane500");
  ASSERT_TRUE(sc.ok());
  sc->render.gamma = 2.2;
  const devices::DeviceSet dev = devices::MakeVirtualDevices(*sc);
  base::JobContext job;
  auto r = CalibrateGamma(dev, sc->sequence, {}, &job);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::printf("gamma %.3f (fit RMS %.4f); phase error %.4f rad -> %.4f rad (%.1fx); wrong orders %.2f%% -> %.2f%%\n",
              r->gamma.gamma, r->gamma.fit_rms, r->before.rms_rad, r->after.rms_rad, r->before.rms_rad / r->after.rms_rad,
              100 * r->before.unwrap_error_fraction, 100 * r->after.unwrap_error_fraction);
  EXPECT_NEAR(r->gamma.gamma, 2.2, 0.05);
  ASSERT_TRUE(r->checked);
  EXPECT_GT(r->before.rms_rad, 5 * r->after.rms_rad);
  EXPECT_GT(job.fraction(), 0.99);
  // A linear projector shows no such error: "before" is then already at the noise floor.
  sc->render.gamma = 1.0;
  auto linear = CalibrateGamma(devices::MakeVirtualDevices(*sc), sc->sequence, {}, nullptr);
  ASSERT_TRUE(linear.ok());
  EXPECT_NEAR(linear->gamma.gamma, 1.0, 0.03);
  EXPECT_LT(linear->before.rms_rad, 2 * r->after.rms_rad);
  // The YAML round-trips into a sequence's pre-compensation.
  const std::string path = (fs::temp_directory_path() / ("fringe_gamma_" + std::to_string(::getpid()) + ".yaml")).string();
  ASSERT_TRUE(WriteGammaCalibration(path, *r).ok());
  auto lut = ReadGammaLut(path);
  ASSERT_TRUE(lut.ok()) << lut.status().ToString();
  EXPECT_EQ(lut->size(), 256u);
  EXPECT_NEAR((*lut)[128], std::pow(128 / 255.0, 1 / 2.2), 0.02);
  fs::remove(path);
}

TEST(GammaCalibration, DarkRampIsNoSignal) {
  std::vector<cv::Mat> frames(6, cv::Mat(100, 100, CV_8U, cv::Scalar(3)));
  auto r = calib::MeasureResponse(frames, {0, 0.2, 0.4, 0.6, 0.8, 1});
  EXPECT_EQ(r.status().code(), base::StatusCode::kNoSignal);
  EXPECT_NE(r.status().message().find("respond to the projector"), std::string::npos);
}

}  // namespace
}  // namespace fringe::pipeline
