#include <gtest/gtest.h>

#include <random>

#include "core/geometry/camera.h"
#include "core/geometry/pose.h"
#include "core/geometry/triangulation.h"

namespace fringe::geometry {
namespace {

PinholeCamera TestCamera() {
  PinholeCamera c;
  c.width = 1280;
  c.height = 1024;
  c.fx = 2000;
  c.fy = 1995;
  c.cx = 640.5;
  c.cy = 511.2;
  c.distortion = {-0.12, 0.08, 0.001, -0.0015, -0.02};
  return c;
}

TEST(PinholeCamera, UndistortInvertsDistortOverTheImage) {
  const PinholeCamera c = TestCamera();
  double worst = 0;
  for (int y = 0; y < c.height; y += 37) {
    for (int x = 0; x < c.width; x += 41) {
      Eigen::Vector2d xn;
      ASSERT_TRUE(c.PixelToNormalized(Eigen::Vector2d(x, y), &xn));
      Eigen::Vector2d back;
      ASSERT_TRUE(c.Project(Eigen::Vector3d(xn.x(), xn.y(), 1.0) * 500.0, &back));
      worst = std::max(worst, (back - Eigen::Vector2d(x, y)).norm());
    }
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(PinholeCamera, DistortionMatchesOpenCvFormula) {
  // cv::projectPoints is the reference for the coefficient order (k1, k2, p1, p2, k3).
  const PinholeCamera c = TestCamera();
  const Eigen::Vector3d x(40, -25, 300);
  Eigen::Vector2d ours;
  ASSERT_TRUE(c.Project(x, &ours));
  const double xn = x.x() / x.z(), yn = x.y() / x.z(), r2 = xn * xn + yn * yn;
  const auto& d = c.distortion;
  const double radial = 1 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  const double xd = xn * radial + 2 * d[2] * xn * yn + d[3] * (r2 + 2 * xn * xn);
  const double yd = yn * radial + d[2] * (r2 + 2 * yn * yn) + 2 * d[3] * xn * yn;
  EXPECT_NEAR(ours.x(), c.fx * xd + c.cx, 1e-9);
  EXPECT_NEAR(ours.y(), c.fy * yd + c.cy, 1e-9);
}

TEST(PinholeCamera, BatchProjectionMatchesSinglePoints) {
  const PinholeCamera c = TestCamera();
  std::vector<Eigen::Vector3d> pts = {{10, 20, 500}, {-100, 50, 400}, {0, 0, -5}};
  const auto px = c.ProjectPoints(pts);
  Eigen::Vector2d one;
  ASSERT_TRUE(c.Project(pts[1], &one));
  EXPECT_NEAR((px[1] - one).norm(), 0, 1e-12);
  EXPECT_TRUE(std::isnan(px[2].x()));  // behind the camera
}

TEST(PinholeCamera, RayMapMatchesPerPixelUndistortion) {
  PinholeCamera c = TestCamera();
  c.width = 64;
  c.height = 48;
  c.cx = 31.5;
  c.cy = 23.5;
  c.fx = c.fy = 100;
  const cv::Mat map = c.NormalizedRayMap();
  Eigen::Vector2d xn;
  ASSERT_TRUE(c.PixelToNormalized(Eigen::Vector2d(10, 40), &xn));
  EXPECT_NEAR(map.at<cv::Vec2f>(40, 10)[0], xn.x(), 1e-6);
  EXPECT_NEAR(map.at<cv::Vec2f>(40, 10)[1], xn.y(), 1e-6);
}

TEST(PinholeCamera, CheckNamesTheBadField) {
  PinholeCamera c = TestCamera();
  std::string why;
  EXPECT_TRUE(c.Check(&why));
  c.fx = -1;
  EXPECT_FALSE(c.Check(&why));
  EXPECT_NE(why.find("focal"), std::string::npos);
}

TEST(Rigid3, ComposeInverseAndLookAt) {
  const Rigid3 a = Rigid3::LookAt(Eigen::Vector3d(200, 0, 0), Eigen::Vector3d(0, 0, 500));
  // The target lies on the device's optical axis.
  const Eigen::Vector3d t = a * Eigen::Vector3d(0, 0, 500);
  EXPECT_NEAR(t.x(), 0, 1e-9);
  EXPECT_NEAR(t.y(), 0, 1e-9);
  EXPECT_GT(t.z(), 0);
  EXPECT_NEAR((a.TargetOriginInSource() - Eigen::Vector3d(200, 0, 0)).norm(), 0, 1e-9);
  const Rigid3 id = a * a.Inverse();
  EXPECT_NEAR((id.rotation - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR(id.translation.norm(), 0, 1e-9);
  // Image "up" is world -Y: a point above the target projects above the centre (smaller v).
  EXPECT_LT((a * Eigen::Vector3d(0, -10, 500)).y(), 0);
}

TEST(Triangulation, RayPlaneAndRayRay) {
  Plane p;
  p.normal = Eigen::Vector3d(0, 0, 1);
  p.d = -500;
  double t;
  ASSERT_TRUE(IntersectRayPlane(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0.2, 1), p, &t));
  EXPECT_NEAR(t, 500, 1e-9);
  EXPECT_FALSE(IntersectRayPlane(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0), p, &t));
  EXPECT_FALSE(IntersectRayPlane(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -1), p, &t));

  const Eigen::Vector3d X(12, -7, 480), oa(0, 0, 0), ob(200, 0, 0);
  Eigen::Vector3d out;
  double gap;
  ASSERT_TRUE(TriangulateRays(oa, X - oa, ob, X - ob, &out, &gap));
  EXPECT_NEAR((out - X).norm(), 0, 1e-9);
  EXPECT_NEAR(gap, 0, 1e-9);
  EXPECT_FALSE(TriangulateRays(oa, Eigen::Vector3d(0, 0, 1), ob, Eigen::Vector3d(0, 0, 2), &out));
}

TEST(Triangulation, FitPlaneRecoversNoisyPlane) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.05);
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1).normalized();
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d q(std::uniform_real_distribution<double>(-100, 100)(rng),
                      std::uniform_real_distribution<double>(-100, 100)(rng), 0);
    q.z() = (500 - n.x() * q.x() - n.y() * q.y()) / n.z();
    pts.push_back(q + noise(rng) * n);
  }
  Plane p;
  double rms;
  ASSERT_TRUE(FitPlane(pts, &p, &rms));
  EXPECT_GT(std::abs(p.normal.dot(n)), 1 - 1e-5);
  EXPECT_NEAR(rms, 0.05, 0.005);  // 2000 samples: the RMS estimate is within ~2 % (1σ)
  std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  EXPECT_FALSE(FitPlane(line, &p));
}

}  // namespace
}  // namespace fringe::geometry
