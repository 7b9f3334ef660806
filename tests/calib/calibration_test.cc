#include <gtest/gtest.h>

#include <ceres/gradient_checker.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/calib/board.h"
#include "core/calib/camera_calibration.h"
#include "core/calib/cost_functions.h"
#include "core/calib/projector_mapping.h"
#include "core/sim/presets.h"
#include "tests/support/calib_views.h"

namespace fringe::calib {
namespace {

using testing_support::MakeBoardPoses;
using testing_support::Observe;

TEST(BoardSpec, ParsesPrintsAndRejects) {
  auto b = BoardSpec::Parse("chessboard:9x6:25mm");
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->cols, 9);
  EXPECT_EQ(b->rows, 6);
  EXPECT_EQ(b->square_mm, 25);
  EXPECT_EQ(b->ToString(), "chessboard:9x6:25mm");
  EXPECT_EQ(b->PointCount(), 54);
  EXPECT_EQ(b->ObjectPoints()[10], Eigen::Vector3d(25, 25, 0));
  auto c = BoardSpec::Parse("charuco:7x5:30mm:22mm:DICT_4X4_50");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->PointCount(), 24);
  EXPECT_EQ(BoardSpec::Parse(c->ToString())->ToString(), c->ToString());
  auto g = BoardSpec::Parse("circles:4x11:20");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->ObjectPoints()[4], Eigen::Vector3d(20, 20, 0));  // second row is offset by one spacing
  for (const char* bad : {"chessboard", "chess:9x6:25mm", "chessboard:9by6:25mm", "chessboard:9x6:-1mm",
                          "chessboard:7x7:20mm", "charuco:7x5:30mm", "charuco:7x5:30mm:40mm",
                          "charuco:7x5:30mm:22mm:DICT_NOPE", "chessboard:9x6:25mm:extra"}) {
    auto r = BoardSpec::Parse(bad);
    EXPECT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find(bad), std::string::npos) << r.status().message();
  }
}

// Each board type, drawn, seen through a perspective warp, is detected at the true corner positions.
TEST(BoardDetection, FindsEveryBoardTypeSubPixel) {
  for (const char* spec : {"chessboard:9x6:20mm", "circles:4x11:20mm", "charuco:7x5:30mm:22mm"}) {
    const BoardSpec b = *BoardSpec::Parse(spec);
    const double ppm = 4;  // drawing resolution, px/mm
    cv::Mat board_from_pixel;
    const cv::Mat drawing = DrawBoard(b, ppm, b.square_mm, &board_from_pixel);
    // A camera-like view: a homography from board mm to image pixels, rendered from the drawing.
    const cv::Mat h_mm = (cv::Mat_<double>(3, 3) << 3.1, 0.4, 180, -0.3, 3.0, 150, 2e-4, -3e-4, 1);
    cv::Mat pixel_to_mm = cv::Mat::eye(3, 3, CV_64F);
    board_from_pixel.copyTo(pixel_to_mm(cv::Rect(0, 0, 3, 2)));
    cv::Mat view;
    cv::warpPerspective(drawing, view, h_mm * pixel_to_mm, cv::Size(1280, 1024), cv::INTER_AREA, cv::BORDER_CONSTANT,
                        cv::Scalar(128));
    auto d = DetectBoard(view, b);
    ASSERT_TRUE(d.ok()) << spec << ": " << d.status().ToString();
    EXPECT_GE(d->ids.size(), static_cast<size_t>(b.PointCount() * 0.8)) << spec;
    const auto object = b.ObjectPoints();
    // Corners may be numbered from the opposite end (a 180° turn of the board); accept either.
    auto worst_error = [&](const BoardDetection& det) {
      double best = 1e9;
      for (bool turned : {false, true}) {
        double worst = 0;
        for (size_t i = 0; i < det.ids.size(); ++i) {
          const Eigen::Vector3d& o = object[turned ? object.size() - 1 - det.ids[i] : det.ids[i]];
          const double w = h_mm.at<double>(2, 0) * o.x() + h_mm.at<double>(2, 1) * o.y() + 1;
          const Eigen::Vector2d truth((h_mm.at<double>(0, 0) * o.x() + h_mm.at<double>(0, 1) * o.y() + 180) / w,
                                      (h_mm.at<double>(1, 0) * o.x() + h_mm.at<double>(1, 1) * o.y() + 150) / w);
          worst = std::max(worst, (det.image_points[i] - truth).norm());
        }
        best = std::min(best, worst);
      }
      return best;
    };
    const double worst = worst_error(*d);
    EXPECT_LT(worst, 0.35) << spec << ": worst corner error " << worst << " px";
    if (b.type == BoardType::kChessboard) {
      // The live preview's quick search: the same board, its corners good enough to show.
      DetectionOptions quick;
      quick.quick = true;
      auto q = DetectBoard(view, b, quick);
      ASSERT_TRUE(q.ok()) << q.status().ToString();
      ASSERT_EQ(q->ids.size(), d->ids.size());
      std::printf("quick search: worst corner error %.3f px (full %.3f)\n", worst_error(*q), worst);
      EXPECT_LT(worst_error(*q), 1.0);
    }
  }
  // A plain image is "no board", a board of another size says so.
  const cv::Mat grey(480, 640, CV_8U, cv::Scalar(128));
  EXPECT_EQ(DetectBoard(grey, *BoardSpec::Parse("chessboard:9x6:20mm")).status().code(), base::StatusCode::kNoSignal);
  DetectionOptions quick;
  quick.quick = true;
  const auto none = DetectBoard(grey, *BoardSpec::Parse("chessboard:9x6:20mm"), quick);
  EXPECT_EQ(none.status().code(), base::StatusCode::kNoSignal);
  EXPECT_NE(none.status().message().find("quick search"), std::string::npos) << none.status().message();
}

TEST(BoardDetection, PrintableSvgIsTrueScale) {
  const BoardSpec b = *BoardSpec::Parse("chessboard:9x6:25mm");
  const std::string path = ::testing::TempDir() + "/board.svg";
  ASSERT_TRUE(WriteBoardSvg(b, 25, path).ok());
  std::ifstream in(path);
  const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(svg.find("width=\"300mm\" height=\"225mm\""), std::string::npos);  // 10 x 7 squares + 2 margins
  size_t squares = 0;
  for (size_t at = svg.find("width=\"25\""); at != std::string::npos; at = svg.find("width=\"25\"", at + 1)) ++squares;
  EXPECT_EQ(squares, 35u);  // half of the 10 x 7 squares are black
}

// Every cost functor's autodiff Jacobian agrees with numeric differentiation.
TEST(CostFunctions, GradientsCheck) {
  const geometry::RigCalibration rig = sim::StandardRig();
  std::array<double, kIntrinsicsSize> intr = {2000, 1.001, 641.3, 509.7, -0.08, 0.05, 0.001, -0.002, 0.01};
  std::array<double, kPoseSize> pose = {0.2, -0.3, 0.1, 20, -30, 520};
  std::array<double, kPoseSize> rel = {0.01, -0.4, 0.02, -200, 5, 60};
  const Eigen::Vector3d object(40, 60, 0);
  const Eigen::Vector2d observed(700, 400);
  ceres::NumericDiffOptions nd;
  ceres::GradientChecker::ProbeResults results;
  {
    std::unique_ptr<ceres::CostFunction> f(ReprojectionCost::Create(object, observed));
    ceres::GradientChecker checker(f.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
    std::vector<double*> params = {intr.data(), pose.data()};
    EXPECT_TRUE(checker.Probe(params.data(), 1e-7, &results)) << results.error_log;
  }
  {
    std::unique_ptr<ceres::CostFunction> f(StereoReprojectionCost::Create(object, observed));
    ceres::GradientChecker checker(f.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
    std::vector<double*> params = {intr.data(), rel.data(), pose.data()};
    EXPECT_TRUE(checker.Probe(params.data(), 1e-7, &results)) << results.error_log;
  }
  (void)rig;
}

// The functor's projection is PinholeCamera::Project.
TEST(CostFunctions, ProjectionMatchesTheCameraModel) {
  geometry::PinholeCamera cam = sim::StandardRig().camera;
  cam.fy = 2003;
  cam.distortion = {-0.08, 0.05, 0.001, -0.002, 0.01};
  const std::array<double, kIntrinsicsSize> intr = {cam.fx, cam.fy / cam.fx, cam.cx, cam.cy, -0.08, 0.05, 0.001, -0.002, 0.01};
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(10, -20, 500), Eigen::Vector3d(-150, 120, 480)}) {
    Eigen::Vector2d a, b;
    ASSERT_TRUE(cam.Project(x, &a));
    ProjectWithIntrinsics(intr.data(), x.data(), b.data());
    EXPECT_LT((a - b).norm(), 1e-9);
  }
}

struct Truth {
  geometry::PinholeCamera camera, projector;
  geometry::Rigid3 projector_from_camera;
};

Truth DistortedRig() {
  const auto rig = sim::StandardRig();
  Truth t{rig.camera, rig.projector, rig.projector_from_camera};
  t.projector.distortion = {0.04, -0.02, 0.0, 0.0, 0.0};
  return t;
}

TEST(CameraCalibration, RecoversTheVirtualCameraWithinTolerance) {
  const Truth t = DistortedRig();
  const BoardSpec board = *BoardSpec::Parse("chessboard:11x8:20mm");
  std::mt19937 rng(7);
  const auto poses = MakeBoardPoses(board, t.camera, t.projector, t.projector_from_camera, 15, &rng);
  ASSERT_EQ(poses.size(), 15u);
  const auto views = Observe(board, t.camera, poses, geometry::Rigid3(), 0.1, &rng);
  CameraCalibrationOptions o;
  o.model = DistortionModel::kK1K2;
  auto c = CalibrateCamera(views, t.camera.width, t.camera.height, o);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_NEAR(c->camera.fx, t.camera.fx, 0.001 * t.camera.fx);
  EXPECT_NEAR(c->camera.fy, t.camera.fy, 0.001 * t.camera.fy);
  EXPECT_NEAR(c->camera.cx, t.camera.cx, 1.0);
  EXPECT_NEAR(c->camera.cy, t.camera.cy, 1.0);
  EXPECT_NEAR(c->camera.distortion[0], t.camera.distortion[0], 0.005);
  // 0.1 px per coordinate: RMS per point ≈ 0.1·√2 = 0.141 px.
  EXPECT_NEAR(c->rms_px, 0.1 * std::sqrt(2.0), 0.015);
  EXPECT_NEAR(c->sigma_px, 0.1, 0.01);
  EXPECT_EQ(c->view_rms_px.size(), 15u);
  EXPECT_EQ(c->residuals[3].size(), static_cast<size_t>(board.PointCount()));
  EXPECT_GT(c->std.fx, 0);
  EXPECT_EQ(c->std.distortion[2], 0);  // p1 is not in the model
}

// The reported standard deviations match the scatter of repeated calibrations (within 2x).
TEST(CameraCalibration, ReportedStdMatchesMonteCarloScatter) {
  const Truth t = DistortedRig();
  const BoardSpec board = *BoardSpec::Parse("chessboard:11x8:20mm");
  std::mt19937 rng(11);
  const auto poses = MakeBoardPoses(board, t.camera, t.projector, t.projector_from_camera, 10, &rng);
  CameraCalibrationOptions o;
  o.model = DistortionModel::kK1K2;
  constexpr int kTrials = 40;
  std::vector<double> fx, cx, k1;
  double std_fx = 0, std_cx = 0, std_k1 = 0;
  for (int i = 0; i < kTrials; ++i) {
    auto c = CalibrateCamera(Observe(board, t.camera, poses, geometry::Rigid3(), 0.1, &rng), 1280, 1024, o);
    ASSERT_TRUE(c.ok());
    fx.push_back(c->camera.fx);
    cx.push_back(c->camera.cx);
    k1.push_back(c->camera.distortion[0]);
    std_fx += c->std.fx / kTrials;
    std_cx += c->std.cx / kTrials;
    std_k1 += c->std.distortion[0] / kTrials;
  }
  auto scatter = [](const std::vector<double>& v) {
    double m = 0, s = 0;
    for (double x : v) m += x / v.size();
    for (double x : v) s += (x - m) * (x - m) / (v.size() - 1);
    return std::sqrt(s);
  };
  for (auto [name, empirical, reported] : {std::tuple{"fx", scatter(fx), std_fx}, {"cx", scatter(cx), std_cx},
                                          {"k1", scatter(k1), std_k1}}) {
    EXPECT_GT(reported, 0.5 * empirical) << name << ": reported " << reported << ", scatter " << empirical;
    EXPECT_LT(reported, 2.0 * empirical) << name << ": reported " << reported << ", scatter " << empirical;
  }
}

TEST(CameraCalibration, ProjectorAndStereoWithinTolerance) {
  const Truth t = DistortedRig();
  const BoardSpec board = *BoardSpec::Parse("chessboard:11x8:20mm");
  std::mt19937 rng(3);
  const auto poses = MakeBoardPoses(board, t.camera, t.projector, t.projector_from_camera, 12, &rng);
  const auto cam_views = Observe(board, t.camera, poses, geometry::Rigid3(), 0.1, &rng);
  const auto proj_views = Observe(board, t.projector, poses, t.projector_from_camera, 0.1, &rng);
  CameraCalibrationOptions o;
  o.model = DistortionModel::kK1K2;
  auto c = CalibrateCamera(cam_views, 1280, 1024, o);
  auto p = CalibrateCamera(proj_views, 1024, 768, o);
  ASSERT_TRUE(c.ok() && p.ok());
  EXPECT_NEAR(p->camera.fx, t.projector.fx, 0.001 * t.projector.fx);
  EXPECT_NEAR(p->camera.cx, t.projector.cx, 1.0);
  EXPECT_NEAR(p->camera.cy, t.projector.cy, 1.0);
  auto s = CalibrateStereo(*c, cam_views, *p, proj_views, {});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_LT((s->b_from_a.translation - t.projector_from_camera.translation).norm(), 0.5);
  const Eigen::AngleAxisd dr(s->b_from_a.rotation * t.projector_from_camera.rotation.transpose());
  EXPECT_LT(dr.angle() * 180 / M_PI, 0.05);
  EXPECT_NEAR(s->rms_px, 0.1 * std::sqrt(2.0), 0.02);
  EXPECT_GT(s->translation_std.norm(), 0);
  // Refining the intrinsics in the stereo solve keeps them and the pose within tolerance too.
  StereoCalibrationOptions refine;
  refine.fix_intrinsics = false;
  auto s2 = CalibrateStereo(*c, cam_views, *p, proj_views, refine);
  ASSERT_TRUE(s2.ok());
  EXPECT_LT((s2->b_from_a.translation - t.projector_from_camera.translation).norm(), 0.5);
  EXPECT_NEAR(s2->b.fx, t.projector.fx, 0.001 * t.projector.fx);
}

// The projector_from_camera translation's reported std matches the scatter of repeated runs.
TEST(CameraCalibration, StereoStdMatchesMonteCarloScatter) {
  const Truth t = DistortedRig();
  const BoardSpec board = *BoardSpec::Parse("chessboard:11x8:20mm");
  std::mt19937 rng(13);
  const auto poses = MakeBoardPoses(board, t.camera, t.projector, t.projector_from_camera, 8, &rng);
  CameraCalibrationOptions o;
  o.model = DistortionModel::kK1K2;
  constexpr int kTrials = 30;
  std::vector<Eigen::Vector3d> tr;
  Eigen::Vector3d reported = Eigen::Vector3d::Zero();
  for (int i = 0; i < kTrials; ++i) {
    const auto cv = Observe(board, t.camera, poses, geometry::Rigid3(), 0.1, &rng);
    const auto pv = Observe(board, t.projector, poses, t.projector_from_camera, 0.1, &rng);
    auto c = CalibrateCamera(cv, 1280, 1024, o);
    auto p = CalibrateCamera(pv, 1024, 768, o);
    ASSERT_TRUE(c.ok() && p.ok());
    auto s = CalibrateStereo(*c, cv, *p, pv, {});
    ASSERT_TRUE(s.ok());
    tr.push_back(s->b_from_a.translation);
    reported += s->translation_std / kTrials;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), scatter = Eigen::Vector3d::Zero();
  for (const auto& x : tr) mean += x / kTrials;
  for (const auto& x : tr) scatter += (x - mean).cwiseAbs2() / (kTrials - 1);
  scatter = scatter.cwiseSqrt();
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(reported(k), 0.5 * scatter(k)) << k << ": reported " << reported(k) << ", scatter " << scatter(k);
    EXPECT_LT(reported(k), 2.0 * scatter(k)) << k << ": reported " << reported(k) << ", scatter " << scatter(k);
  }
}

TEST(CameraCalibration, RejectsBadViewsWithSpecificMessages) {
  const Truth t = DistortedRig();
  const BoardSpec board = *BoardSpec::Parse("chessboard:11x8:20mm");
  std::mt19937 rng(5);
  const auto poses = MakeBoardPoses(board, t.camera, t.projector, t.projector_from_camera, 6, &rng);
  auto views = Observe(board, t.camera, poses, geometry::Rigid3(), 0.1, &rng);
  CameraCalibrationOptions o;
  // Too few views.
  auto few = CalibrateCamera({views[0], views[1]}, 1280, 1024, o);
  EXPECT_EQ(few.status().code(), base::StatusCode::kBadInput);
  EXPECT_NE(few.status().message().find("too few views: 2"), std::string::npos) << few.status().message();
  // A calibration for another image size: points fall outside.
  auto small = CalibrateCamera(views, 640, 512, o);
  EXPECT_NE(small.status().message().find("outside the 640x512 image"), std::string::npos) << small.status().message();
  EXPECT_NE(small.status().message().find(views[0].name), std::string::npos);
  // Fronto-parallel views only.
  std::vector<geometry::Rigid3> flat;
  for (int i = 0; i < 5; ++i) flat.push_back({Eigen::Matrix3d::Identity(), Eigen::Vector3d(-100 + 10 * i, -70, 450 + 30 * i)});
  auto degenerate = CalibrateCamera(Observe(board, t.camera, flat, geometry::Rigid3(), 0.1, &rng), 1280, 1024, o);
  EXPECT_EQ(degenerate.status().code(), base::StatusCode::kBadInput);
  EXPECT_NE(degenerate.status().message().find("degenerate poses"), std::string::npos) << degenerate.status().message();
  // Too few points in a view.
  views[2].object.resize(4);
  views[2].image.resize(4);
  auto sparse = CalibrateCamera(views, 1280, 1024, o);
  EXPECT_NE(sparse.status().message().find(views[2].name + ": 4 board points"), std::string::npos)
      << sparse.status().message();
}

TEST(CameraCalibration, ModelComparisonRecommendsADeterminedModel) {
  Truth t = DistortedRig();
  t.camera.distortion = {-0.08, 0, 0, 0, 0};  // k1 only, as the source found best
  const BoardSpec board = *BoardSpec::Parse("chessboard:11x8:20mm");
  std::mt19937 rng(9);
  const auto poses = MakeBoardPoses(board, t.camera, t.projector, t.projector_from_camera, 8, &rng);
  const auto views = Observe(board, t.camera, poses, geometry::Rigid3(), 0.1, &rng);
  DistortionModel rec;
  auto cmp = CompareDistortionModels(views, 1280, 1024, {}, &rec);
  ASSERT_TRUE(cmp.ok()) << cmp.status().ToString();
  ASSERT_EQ(cmp->size(), 5u);
  EXPECT_GT((*cmp)[0].rms_px, 1.5 * (*cmp)[1].rms_px);  // ignoring k1 = -0.08 costs visibly
  EXPECT_NEAR((*cmp)[1].rms_px, 0.1 * std::sqrt(2.0), 0.02);  // k1 alone explains the data
  EXPECT_GT((*cmp)[3].worst_relative_std, 1.0);              // p1, p2 are not determined
  EXPECT_EQ(rec, DistortionModel::kK1);
}

TEST(ProjectorMapping, LocalHomographiesMapCornersSubPixel) {
  // Camera -> projector is a homography here (a plane), so the local fit is exact up to the noise.
  cv::Mat h = (cv::Mat_<double>(3, 3) << 0.8, 0.05, 30, -0.03, 0.78, 12, 1e-5, -2e-5, 1);
  cv::Mat u(400, 500, CV_32F), v(400, 500, CV_32F), mask(400, 500, CV_8U, cv::Scalar(255));
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0, 0.05f);
  for (int y = 0; y < 400; ++y)
    for (int x = 0; x < 500; ++x) {
      const double w = h.at<double>(2, 0) * x + h.at<double>(2, 1) * y + 1;
      u.at<float>(y, x) = static_cast<float>((h.at<double>(0, 0) * x + h.at<double>(0, 1) * y + 30) / w) + noise(rng);
      v.at<float>(y, x) = static_cast<float>((h.at<double>(1, 0) * x + h.at<double>(1, 1) * y + 12) / w) + noise(rng);
      if ((x / 8 + y / 8) % 2) mask.at<uchar>(y, x) = 0;  // black squares decode poorly
    }
  ViewObservations cam;
  cam.name = "synthetic";
  for (int i = 0; i < 20; ++i) {
    cam.object.emplace_back(i, 0, 0);
    cam.image.emplace_back(50 + 20.3 * i, 30 + 17.1 * i);
  }
  cam.object.emplace_back(20, 0, 0);
  cam.image.emplace_back(2, 2);  // at the image corner: a quarter window, still enough pixels
  mask(cv::Rect(240, 188, 30, 30)).setTo(0);  // a shadow over corner 10's window: it is dropped
  for (auto e : {HomographyEstimator::kLeastSquares, HomographyEstimator::kLmeds, HomographyEstimator::kRansac}) {
    CornerMappingOptions o;
    o.estimator = e;
    CornerMappingReport report;
    auto p = MapCornersToProjector(cam, u, v, mask, o, &report);
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(report.dropped, 1);
    EXPECT_EQ(report.mapped, 20);
    for (size_t i = 0; i < p->image.size(); ++i) {
      const Eigen::Vector2d c = cam.image[static_cast<size_t>(p->object[i].x())];
      const double w = h.at<double>(2, 0) * c.x() + h.at<double>(2, 1) * c.y() + 1;
      const Eigen::Vector2d truth((h.at<double>(0, 0) * c.x() + h.at<double>(0, 1) * c.y() + 30) / w,
                                  (h.at<double>(1, 0) * c.x() + h.at<double>(1, 1) * c.y() + 12) / w);
      // ~200 pixels of σ = 0.05 px noise: the fitted corner is good to well under 0.02 px.
      EXPECT_LT((p->image[i] - truth).norm(), 0.02) << static_cast<int>(e) << " corner " << i;
    }
  }
}

// A view is usable only with the points its solve takes: corners that map outside the projector's
// image are dropped by the mapping (the calibration's own InsideImage rule), and counted.
TEST(CornerMapping, CornersMappedOutsideTheProjectorAreDroppedByTheCalibrationsRule) {
  cv::Mat u(300, 600, CV_32F), v(300, 600, CV_32F);
  for (int y = 0; y < u.rows; ++y)
    for (int x = 0; x < u.cols; ++x) {
      u.at<float>(y, x) = 2.0f * x;  // projector column = twice the camera column
      v.at<float>(y, x) = 2.0f * y;
    }
  ViewObservations cam;
  cam.name = "view_00";
  for (const Eigen::Vector2d c : {Eigen::Vector2d(200, 100), Eigen::Vector2d(511.79, 183.25), Eigen::Vector2d(511.5, 150)}) {
    cam.image.push_back(c);
    cam.object.emplace_back(c.x(), c.y(), 0);
  }
  CornerMappingOptions o;
  o.projector = cv::Size(1024, 768);
  CornerMappingReport r;
  auto mapped = MapCornersToProjector(cam, u, v, cv::Mat(), o, &r);
  ASSERT_TRUE(mapped.ok()) << mapped.status().ToString();
  // (1023.58, 366.5) lies outside a 1024-wide image, (1023, 300) on its last column.
  EXPECT_EQ(r.mapped, 2);
  EXPECT_EQ(r.outside, 1);
  EXPECT_EQ(r.dropped, 1);
  for (const auto& p : mapped->image) EXPECT_TRUE(InsideImage(p, 1024, 768)) << p.transpose();
  EXPECT_FALSE(InsideImage({1023.58, 366.5}, 1024, 768));
  EXPECT_TRUE(InsideImage({-0.5, 767.5}, 1024, 768));
  // Without the projector's size nothing is dropped for it (the old behaviour, for callers that check later).
  CornerMappingOptions unbounded;
  ASSERT_TRUE(MapCornersToProjector(cam, u, v, cv::Mat(), unbounded, &r).ok());
  EXPECT_EQ(r.mapped, 3);
}

}  // namespace
}  // namespace fringe::calib
