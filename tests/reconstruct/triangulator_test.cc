#include <gtest/gtest.h>

#include <cmath>

#include "core/decode/decoder.h"
#include "core/pipeline/evaluate.h"
#include "core/reconstruct/triangulator.h"
#include "core/sim/presets.h"

namespace fringe::reconstruct {
namespace {

struct Outcome {
  geometry::PointCloud cloud;
  pipeline::TruthEvaluation ev;
};

Outcome Reconstruct(const sim::Scenario& sc, Method method, const geometry::RigCalibration* calib = nullptr) {
  sim::VirtualRig rig(sc.rig, sc.scene, sc.render);
  std::vector<cv::Mat> frames;
  EXPECT_TRUE(rig.RenderSequence(sc.sequence, &frames).ok());
  decode::DecodeResult dec;
  EXPECT_TRUE(decode::DecodeSequence(sc.sequence, frames, {}, &dec).ok());
  TriangulationOptions o;
  o.method = method;
  auto tri = Triangulator::Create(calib ? *calib : sc.rig, o);
  EXPECT_TRUE(tri.ok());
  Outcome r;
  EXPECT_TRUE((*tri)->Triangulate(dec, &r.cloud).ok());
  auto ev = pipeline::EvaluateAgainstTruth(r.cloud, rig.Truth(), sc.rig.camera, {});
  EXPECT_TRUE(ev.ok()) << ev.status().ToString();
  r.ev = *ev;
  return r;
}

TEST(Triangulator, NoiseFreeRenderingIsExact) {
  auto sc = sim::MakePreset("plane500-clean");
  ASSERT_TRUE(sc.ok());
  const Outcome r = Reconstruct(*sc, Method::kNonlinear);
  EXPECT_LT(r.ev.max_mm, 0.005);  // the maths is exact; float and 16-bit rounding only
  EXPECT_GT(r.ev.valid_fraction, 0.995);
}

TEST(Triangulator, LinearMethodIgnoresDistortionAndPaysForIt) {
  auto sc = sim::MakePreset("plane500-clean");
  ASSERT_TRUE(sc.ok());
  const Outcome lin = Reconstruct(*sc, Method::kLinear);
  const Outcome non = Reconstruct(*sc, Method::kNonlinear);
  // k1 = -0.08 bends rays by up to ~15 px at the corners: millimetres of error.
  EXPECT_GT(lin.ev.rms_mm, 100 * non.ev.rms_mm);
  // Without distortion both are the same solve.
  sim::Scenario flat = *sc;
  flat.rig.camera.distortion = {0, 0, 0, 0, 0};
  EXPECT_LT(Reconstruct(flat, Method::kLinear).ev.max_mm, 0.005);
}

TEST(Triangulator, EightImageMethodCorrectsProjectorDistortion) {
  auto sc = sim::MakePreset("plane500-xy");
  ASSERT_TRUE(sc.ok());
  sc->render.noise_sigma = 0;
  sc->render.bit_depth = 16;
  const Outcome eight = Reconstruct(*sc, Method::kEightImage);
  const Outcome one_row = Reconstruct(*sc, Method::kNonlinear);  // treats the projector as linear
  EXPECT_LT(eight.ev.max_mm, 0.005);
  EXPECT_GT(one_row.ev.rms_mm, 0.1);
}

TEST(Triangulator, HorizontalFringesAloneUseTheProjectorRow) {
  auto sc = sim::MakePreset("plane500-clean");
  ASSERT_TRUE(sc.ok());
  // Shift the projector vertically so rows carry depth information.
  sc->rig.projector_from_camera = geometry::Rigid3::LookAt({0, 200, 0}, {0, 0, 500});
  sc->sequence.groups.clear();
  sc->sequence.AddMultiFrequency(patterns::Direction::kHorizontal, {48, 768}, 3);
  sc->sequence.NameFiles();
  const Outcome r = Reconstruct(*sc, Method::kNonlinear);
  EXPECT_LT(r.ev.max_mm, 0.005);
}

TEST(Triangulator, RejectsMismatchedCalibrationAndMissingDirections) {
  auto sc = sim::MakePreset("plane500");
  ASSERT_TRUE(sc.ok());
  geometry::RigCalibration other = sc->rig;
  other.camera.width = 640;
  other.camera.height = 512;
  auto tri = Triangulator::Create(other, {});
  ASSERT_TRUE(tri.ok());
  decode::DecodeResult dec;
  dec.mask = cv::Mat(1024, 1280, CV_8U, cv::Scalar(0));
  dec.vertical.present = true;
  geometry::PointCloud cloud;
  base::Status s = (*tri)->Triangulate(dec, &cloud);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("1280x1024 but the calibration's camera is 640x512"), std::string::npos) << s.message();
  TriangulationOptions eight;
  eight.method = Method::kEightImage;
  auto t8 = Triangulator::Create(sc->rig, eight);
  ASSERT_TRUE(t8.ok());
  EXPECT_NE((*t8)->Triangulate(dec, &cloud).message().find("eight-image"), std::string::npos);
  geometry::RigCalibration zero = sc->rig;
  zero.projector_from_camera.translation.setZero();
  EXPECT_EQ(Triangulator::Create(zero, {}).status().code(), base::StatusCode::kInvalidArgument);
  Method m;
  EXPECT_TRUE(ParseMethod("eight-image", &m));
  EXPECT_EQ(m, Method::kEightImage);
  EXPECT_FALSE(ParseMethod("magic", &m));
}

}  // namespace
}  // namespace fringe::reconstruct
