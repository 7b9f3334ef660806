#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/presets.h"
#include "core/sim/renderer.h"
#include "tests/support/small_scenario.h"

namespace fringe::sim {
namespace {

Scenario Small(const std::string& preset) { return testing_support::SmallScenario(preset); }

TEST(Presets, ListedPresetsAllBuildAndUnknownIsNamed) {
  for (const auto& p : ListPresets()) {
    auto s = MakePreset(p.name);
    ASSERT_TRUE(s.ok()) << p.name << ": " << s.status().ToString();
    std::string why;
    EXPECT_TRUE(s->sequence.Check(&why)) << p.name << ": " << why;
    EXPECT_TRUE(s->rig.Check(&why)) << why;
    EXPECT_FALSE(s->description.empty());
  }
  auto bad = MakePreset("teapot");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("plane500"), std::string::npos);
  const auto rig = StandardRig();
  EXPECT_NEAR(rig.projector_from_camera.TargetOriginInSource().norm(), 200.0, 1e-9);  // 200 mm baseline
}

TEST(VirtualRig, TruthIsGeometricallyConsistent) {
  const Scenario sc = Small("sphere");
  VirtualRig rig(sc.rig, sc.scene, sc.render);
  const GroundTruth t = rig.Truth();
  int checked = 0;
  for (int y = 0; y < 256; y += 9) {
    for (int x = 0; x < 320; x += 9) {
      if (!t.mask.at<uint8_t>(y, x)) continue;
      Eigen::Vector2d xn;
      ASSERT_TRUE(sc.rig.camera.PixelToNormalized(Eigen::Vector2d(x, y), &xn));
      const Eigen::Vector3d X = t.depth.at<float>(y, x) * Eigen::Vector3d(xn.x(), xn.y(), 1);
      // On the sphere surface...
      EXPECT_NEAR((X - sc.scene.spheres[0].center).norm(), sc.scene.spheres[0].radius, 1e-3);
      // ...and projecting to the recorded projector pixel.
      Eigen::Vector2d p;
      ASSERT_TRUE(sc.rig.projector.Project(sc.rig.projector_from_camera * X, &p));
      EXPECT_NEAR(p.x(), t.projector.at<cv::Vec2f>(y, x)[0], 2e-3);
      EXPECT_NEAR(p.y(), t.projector.at<cv::Vec2f>(y, x)[1], 2e-3);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

// The rig's pinhole behind the CameraModel interface renders what the rig's own camera does: the
// model path (fisheyes, mirror cameras) traces the same rays.
TEST(VirtualRig, ACameraModelTracesTheSameRaysAsTheRigsPinhole) {
  Scenario sc = Small("sphere");
  sc.render.noise_sigma = 0;
  sc.render.bit_depth = 16;
  const VirtualRig direct(sc.rig, sc.scene, sc.render);
  const VirtualRig modelled(sc.rig, sc.scene, sc.render, std::make_shared<geometry::PinholeModel>(sc.rig.camera));
  const cv::Mat a = direct.RenderFrame(sc.sequence, 1), b = modelled.RenderFrame(sc.sequence, 1);
  EXPECT_LE(cv::norm(a, b, cv::NORM_INF), 1.0);  // 16-bit DN: rounding of float sums
  const GroundTruth ta = direct.Truth(), tb = modelled.Truth();
  EXPECT_EQ(cv::countNonZero(ta.mask != tb.mask), 0);
  cv::Mat dz;
  cv::absdiff(ta.depth, tb.depth, dz);
  cv::patchNaNs(dz, 0);
  double worst = 0;
  cv::minMaxLoc(dz, nullptr, &worst);
  EXPECT_LT(worst, 1e-3);
  // Truth points are the depth along the pixel's ray.
  Eigen::Vector2d xn;
  ASSERT_TRUE(sc.rig.camera.PixelToNormalized(Eigen::Vector2d(160, 128), &xn));
  const cv::Vec3f p = tb.points.at<cv::Vec3f>(128, 160);
  EXPECT_NEAR(p[0], xn.x() * p[2], 1e-3);
  EXPECT_NEAR(p[1], xn.y() * p[2], 1e-3);
}

TEST(VirtualRig, NoiseFreePixelFollowsTheRadiometricModel) {
  Scenario sc = Small("plane500");
  sc.render.noise_sigma = 0;
  sc.render.supersampling = 1;
  sc.render.bit_depth = 16;
  VirtualRig rig(sc.rig, sc.scene, sc.render);
  const GroundTruth t = rig.Truth();
  const cv::Mat img = rig.RenderFrame(sc.sequence, 1);  // δ = 0, 64 px pitch
  const int x = 200, y = 100;
  ASSERT_TRUE(t.mask.at<uint8_t>(y, x));
  Eigen::Vector2d xn;
  sc.rig.camera.PixelToNormalized(Eigen::Vector2d(x, y), &xn);
  const Eigen::Vector3d X = t.depth.at<float>(y, x) * Eigen::Vector3d(xn.x(), xn.y(), 1);
  const Eigen::Vector3d l = (sc.rig.projector_from_camera.TargetOriginInSource() - X).normalized();
  const double cos_in = std::abs(l.z());  // plane normal is ±Z
  const double u = t.projector.at<cv::Vec2f>(y, x)[0];
  const double value = 0.5 + 0.5 * std::cos(2 * M_PI * u / 64.0);
  const double expected = 65535.0 * 0.9 * (sc.render.ambient + sc.render.gain * cos_in * value);
  EXPECT_NEAR(img.at<uint16_t>(y, x), expected, 1.0);
}

TEST(VirtualRig, NoiseHasTheRequestedSigma) {
  Scenario sc = Small("plane500");
  sc.render.noise_sigma = 1.0;
  VirtualRig rig(sc.rig, sc.scene, sc.render);
  Scenario clean = sc;
  clean.render.noise_sigma = 0;
  clean.render.bit_depth = 16;
  VirtualRig ref(clean.rig, clean.scene, clean.render);
  const cv::Mat noisy = rig.RenderFrame(sc.sequence, 0);
  const cv::Mat exact = ref.RenderFrame(sc.sequence, 0);
  double sum2 = 0;
  for (int i = 0; i < static_cast<int>(noisy.total()); ++i) {
    const double d = noisy.at<uint8_t>(i) - exact.at<uint16_t>(i) / 257.0;
    sum2 += d * d;
  }
  // Gaussian σ = 1 plus uniform rounding (σ² = 1/12): sqrt(1.0833) = 1.041; 81920 samples.
  EXPECT_NEAR(std::sqrt(sum2 / noisy.total()), 1.041, 0.02);
}

TEST(VirtualRig, StepCastsAShadowAndSphereLeavesBackgroundDark) {
  const Scenario step = Small("step");
  const GroundTruth t = VirtualRig(step.rig, step.scene, step.render).Truth();
  // Left of the step (lower plane, x < 0) just next to it lies in the raised part's shadow.
  int shadow = 0;
  for (int x = 0; x < 320; ++x) {
    const float z = t.depth.at<float>(128, x);
    if (std::abs(z - 500.f) < 0.01f && !t.mask.at<uint8_t>(128, x)) ++shadow;
  }
  EXPECT_GT(shadow, 3);  // ~8 mm of shadow at 0.9 mm/px
  const Scenario sphere = Small("sphere");
  const GroundTruth s = VirtualRig(sphere.rig, sphere.scene, sphere.render).Truth();
  EXPECT_TRUE(std::isnan(s.depth.at<float>(2, 2)));
  EXPECT_FALSE(std::isnan(s.depth.at<float>(128, 160)));
}

TEST(Scene, TransformMovesObjectsAndKeepsBackgrounds) {
  Scenario sc = Small("board");
  const Eigen::Vector3d before = sc.scene.planes[1].center;
  const geometry::Rigid3 pose = ObjectPose({0, 0, 500}, 30, 0, {0, 0, 20});
  TransformScene(pose, &sc.scene);
  EXPECT_NEAR(sc.scene.planes[0].center.z(), 560, 1e-9);  // the wall stays
  EXPECT_NEAR((sc.scene.planes[1].center - (pose * before)).norm(), 0, 1e-9);
  EXPECT_NEAR(sc.scene.planes[1].center.z(), 520, 1e-9);  // pivot at the board centre, +20 mm
  EXPECT_NEAR(sc.scene.planes[1].axis_u.dot(pose.rotation * Eigen::Vector3d(std::cos(20 * M_PI / 180), 0,
                                                                              std::sin(20 * M_PI / 180))),
              1.0, 1e-9);
}

TEST(VirtualRig, MeshPresetRendersTheResourceMesh) {
  const Scenario sc = Small("mesh");
  ASSERT_EQ(sc.scene.meshes.size(), 1u);
  const GroundTruth t = VirtualRig(sc.rig, sc.scene, sc.render).Truth();
  // The relief rises towards the camera from the wall at 600 mm.
  EXPECT_LT(t.depth.at<float>(128, 160), 540.f);
  EXPECT_NEAR(t.depth.at<float>(2, 2), 600.f, 1.0);
}

}  // namespace
}  // namespace fringe::sim
