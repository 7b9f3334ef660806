#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <opencv2/imgproc.hpp>

#include "core/decode/decoder.h"
#include "core/pipeline/evaluate.h"
#include "core/reconstruct/cubic.h"
#include "core/reconstruct/stereo_phase.h"
#include "core/reconstruct/stereo_visibility.h"
#include "core/decode/colour.h"
#include "core/geometry/omni_camera.h"
#include "core/reconstruct/triangulator.h"
#include "tests/support/small_scenario.h"
#include "core/sim/presets.h"

namespace fringe::reconstruct {
namespace {

struct Outcome {
  geometry::PointCloud cloud;
  pipeline::TruthEvaluation ev;
};

// A scenario rendered and decoded once, for triangulating it by several methods.
struct Decoded {
  decode::DecodeResult dec;
  sim::GroundTruth truth;
};

Decoded RenderAndDecode(const sim::Scenario& sc) {
  sim::VirtualRig rig(sc.rig, sc.scene, sc.render);
  std::vector<cv::Mat> frames;
  EXPECT_TRUE(rig.RenderSequence(sc.sequence, &frames).ok());
  Decoded d;
  EXPECT_TRUE(decode::DecodeSequence(sc.sequence, frames, {}, &d.dec).ok());
  d.truth = rig.Truth();
  return d;
}

Outcome Reconstruct(const sim::Scenario& sc, const Decoded& d, Method method, const geometry::RigCalibration* calib = nullptr) {
  TriangulationOptions o;
  o.method = method;
  auto tri = Triangulator::Create(calib ? *calib : sc.rig, o);
  EXPECT_TRUE(tri.ok());
  Outcome r;
  EXPECT_TRUE((*tri)->Triangulate(d.dec, &r.cloud).ok());
  auto ev = pipeline::EvaluateAgainstTruth(r.cloud, d.truth, sc.rig.camera, {});
  EXPECT_TRUE(ev.ok()) << ev.status().ToString();
  r.ev = *ev;
  return r;
}

Outcome Reconstruct(const sim::Scenario& sc, Method method, const geometry::RigCalibration* calib = nullptr) {
  return Reconstruct(sc, RenderAndDecode(sc), method, calib);
}

// Normals from the organized grid, checked against the true surface normal. With 0.09 mm depth noise
// and central differences over 4 pixels (~1 mm) each slope has sigma ~ 0.12 rad, so the angle error
// is Rayleigh-distributed with mean ~ 8 degrees; 10 degrees is the bound.
struct NormalStats {
  double coverage = 0;    ///< valid points with a normal / valid points
  double mean_deg = 0;    ///< over points seen within 45 degrees of the view ray
};

template <typename TrueNormal>
NormalStats CheckNormals(const geometry::PointCloud& cloud, TrueNormal true_normal) {
  size_t valid = 0, with_normal = 0, frontal = 0;
  double sum = 0;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!geometry::PointCloud::IsValid(p)) continue;
    ++valid;
    const Eigen::Vector3f& n = cloud.normals[i];
    if (n.squaredNorm() < 0.5f) continue;
    ++with_normal;
    const Eigen::Vector3f truth = true_normal(p);
    if (-truth.dot(p.normalized()) < std::cos(M_PI / 4)) continue;
    ++frontal;
    sum += std::acos(std::clamp<double>(n.dot(truth), -1, 1)) * 180 / M_PI;
  }
  EXPECT_GT(frontal, 10000u);
  return {static_cast<double>(with_normal) / std::max<size_t>(valid, 1), sum / std::max<size_t>(frontal, 1)};
}

TEST(Triangulator, NormalsFollowTheTrueSurfaceUpToItsEdges) {
  auto plane = sim::MakePreset("plane500");
  ASSERT_TRUE(plane.ok());
  const Outcome p = Reconstruct(*plane, Method::kNonlinear);
  const NormalStats ps = CheckNormals(p.cloud, [](const Eigen::Vector3f&) { return Eigen::Vector3f(0, 0, -1); });
  EXPECT_GT(ps.coverage, 0.9999);  // the image border and the board's edge included
  EXPECT_LT(ps.mean_deg, 10.0);

  auto sphere = sim::MakePreset("sphere");
  ASSERT_TRUE(sphere.ok());
  const Outcome s = Reconstruct(*sphere, Method::kNonlinear);
  const Eigen::Vector3f centre = sphere->scene.spheres.at(0).center.cast<float>();
  const NormalStats ss = CheckNormals(s.cloud, [&](const Eigen::Vector3f& x) { return (x - centre).normalized(); });
  // Only points on the limb, where neighbours lie beyond the depth-gap limit, go without.
  EXPECT_GT(ss.coverage, 0.98);
  EXPECT_LT(ss.mean_deg, 10.0);
}

TEST(Cubic, RootsOfKnownCubics) {
  double r[3];
  // (x − 1)(x − 2)(x − 3)
  ASSERT_EQ(SolveCubic(1, -6, 11, -6, r), 3);
  EXPECT_NEAR(r[0], 1, 1e-12);
  EXPECT_NEAR(r[1], 2, 1e-12);
  EXPECT_NEAR(r[2], 3, 1e-12);
  // x³ + x + 10 = (x + 2)(x² − 2x + 5): one real root.
  ASSERT_EQ(SolveCubic(1, 0, 1, 10, r), 1);
  EXPECT_NEAR(r[0], -2, 1e-12);
  // Tiny leading term (k1 → 0): the quadratic's roots, here 500 and 0.
  EXPECT_NEAR(CubicRootNearest(1e-20, -1, 500, 0, 480), 500, 1e-9);
  // The triangulation's shape: a small cubic term beside a linear one, root nearest Z0.
  EXPECT_NEAR(CubicRootNearest(-2e-9, 1e-3, -0.5, 0, 490), 500.0, 1.0);
}

// Spec §5/§6: lens distortion on both devices; a flat board; the nonlinear methods reduce the RMS
// plane error by at least 75% against the linear method (the source: 1.4 -> 0.35 mm).
TEST(Triangulator, NonlinearMethodsBeatTheLinearOneOnAFlatBoard) {
  auto sc = sim::MakePreset("plane500-xy");  // both directions, so the eight-image method runs too
  ASSERT_TRUE(sc.ok());
  sc->rig.projector.distortion = {0.04, 0, 0, 0, 0};  // k1 only: the source's projector model
  std::map<Method, double> plane_rms, truth_rms;
  const Decoded decoded = RenderAndDecode(*sc);  // one capture, triangulated by each method
  for (Method m : {Method::kLinear, Method::kNonlinear, Method::kEightImage, Method::kIterative, Method::kCubic}) {
    const Outcome o = Reconstruct(*sc, decoded, m);
    auto pe = pipeline::EvaluatePlane(o.cloud);
    ASSERT_TRUE(pe.ok());
    plane_rms[m] = pe->rms_mm;
    truth_rms[m] = o.ev.rms_mm;
    std::printf("%-12s plane RMS %.4f mm, peak-to-peak %.3f mm; vs truth RMS %.4f mm\n", MethodName(m), pe->rms_mm,
                pe->peak_to_peak_mm, o.ev.rms_mm);
  }
  for (Method m : {Method::kEightImage, Method::kIterative, Method::kCubic}) {
    EXPECT_LT(plane_rms[m], 0.25 * plane_rms[Method::kLinear]) << MethodName(m);
    // All three model the projector's distortion: they reach the noise floor (0.09 mm, 1 DN).
    EXPECT_LT(truth_rms[m], 0.12) << MethodName(m);
  }
  // The camera-only model leaves the projector's distortion in the surface.
  EXPECT_GT(truth_rms[Method::kNonlinear], 1.5 * truth_rms[Method::kCubic]);
}

// Noise-free, the iterative and cubic solutions are exact (the cubic: for a k1-only projector).
TEST(Triangulator, IterativeAndCubicAreExactWithoutNoise) {
  auto sc = sim::MakePreset("plane500-clean");
  ASSERT_TRUE(sc.ok());
  sc->rig.projector.distortion = {0.04, 0, 0, 0, 0};
  const Decoded decoded = RenderAndDecode(*sc);
  EXPECT_LT(Reconstruct(*sc, decoded, Method::kCubic).ev.max_mm, 0.005);
  EXPECT_LT(Reconstruct(*sc, decoded, Method::kIterative).ev.max_mm, 0.01);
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
  const Decoded decoded = RenderAndDecode(*sc);
  const Outcome lin = Reconstruct(*sc, decoded, Method::kLinear);
  const Outcome non = Reconstruct(*sc, decoded, Method::kNonlinear);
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
  const Decoded decoded = RenderAndDecode(*sc);
  const Outcome eight = Reconstruct(*sc, decoded, Method::kEightImage);
  const Outcome one_row = Reconstruct(*sc, decoded, Method::kNonlinear);  // treats the projector as linear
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

// A colour camera under the ordinary (grey) fringes: the phase from grey, and per channel the
// fringe-free I' + I'' — the surface's colour once the camera's channel mixing is undone.
TEST(Triangulator, ColourCamerasGiveTheSurfaceColour) {
  auto sc = sim::MakePreset("sphere-colour");
  ASSERT_TRUE(sc.ok());
  // Ambient light is white to every camera channel, not mixed through the projector's channels,
  // so undoing the mixing would bend it: a faint one keeps the comparison to the surface alone.
  sc->render.ambient = 1e-3;
  sim::VirtualRig rig(sc->rig, sc->scene, sc->render);
  std::vector<cv::Mat> frames;
  ASSERT_TRUE(rig.RenderSequence(sc->sequence, &frames).ok());
  ASSERT_EQ(frames[0].channels(), 3);
  const sim::GroundTruth truth = rig.Truth();
  decode::DecodeOptions opt;
  opt.colour = decode::ColourCompensation{sc->render.colour_mixing, {0, 0, 0}};
  decode::DecodeResult mixed, dec;
  ASSERT_TRUE(decode::DecodeSequence(sc->sequence, frames, {}, &mixed).ok());
  ASSERT_TRUE(decode::DecodeSequence(sc->sequence, frames, opt, &dec).ok());
  ASSERT_EQ(dec.colour_texture.type(), CV_32FC3);
  // Chroma (R, G, B over their mean) against the scene's, over the lit surface.
  const auto chroma = [](cv::Vec3f bgr) {
    const float m = (bgr[0] + bgr[1] + bgr[2]) / 3;
    return cv::Vec3f(bgr[2] / m, bgr[1] / m, bgr[0] / m);
  };
  std::vector<double> err, err_mixed;
  for (int y = 0; y < truth.mask.rows; y += 4)
    for (int x = 0; x < truth.mask.cols; x += 4) {
      if (!truth.mask.at<uint8_t>(y, x) || !dec.mask.at<uint8_t>(y, x)) continue;
      const cv::Vec3f t = truth.colour.at<cv::Vec3f>(y, x);
      const cv::Vec3f want = chroma(cv::Vec3f(t[2], t[1], t[0]));
      err.push_back(cv::norm(chroma(dec.colour_texture.at<cv::Vec3f>(y, x)) - want));
      err_mixed.push_back(cv::norm(chroma(mixed.colour_texture.at<cv::Vec3f>(y, x)) - want));
    }
  ASSERT_GT(err.size(), 40000u);
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  // Left: the noise, σ = 1 DN on channels of 50–200 DN (0.5–2 % each; 0.016 measured). The
  // camera's own mixing is far off.
  EXPECT_LT(median(err), 0.025);
  EXPECT_GT(median(err_mixed), 0.15);
  // The cloud carries it: the sphere is orange (R > G > B), the wall light blue (B > G > R).
  TriangulationOptions o;
  auto tri = Triangulator::Create(sc->rig, o);
  ASSERT_TRUE(tri.ok());
  geometry::PointCloud cloud;
  ASSERT_TRUE((*tri)->Triangulate(dec, &cloud).ok());
  const auto rgb_at = [&](int x, int y) { return cloud.colors[static_cast<size_t>(y) * truth.mask.cols + x]; };
  const auto sphere = rgb_at(700, 500), wall = rgb_at(1100, 500);
  EXPECT_TRUE(sphere[0] > sphere[1] && sphere[1] > sphere[2]) << int(sphere[0]) << " " << int(sphere[1]) << " " << int(sphere[2]);
  EXPECT_TRUE(wall[2] > wall[1] && wall[1] > wall[0]) << int(wall[0]) << " " << int(wall[1]) << " " << int(wall[2]);
  // One clipped channel makes the pixel saturated, though its grey is not.
  frames[1].at<cv::Vec3b>(500, 1100)[0] = 255;
  ASSERT_TRUE(decode::DecodeSequence(sc->sequence, frames, opt, &dec).ok());
  EXPECT_EQ(dec.mask.at<uint8_t>(500, 1100), 0);
  EXPECT_NE(dec.mask.at<uint8_t>(500, 1101), 0);
  // Grey captures have no colour texture.
  std::vector<cv::Mat> grey(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) cv::cvtColor(frames[i], grey[i], cv::COLOR_BGR2GRAY);
  ASSERT_TRUE(decode::DecodeSequence(sc->sequence, grey, {}, &dec).ok());
  EXPECT_TRUE(dec.colour_texture.empty());
}

// A Gray code alone — white, black and 10 column bits without inverses, as many scanners project
// — reconstructs on its own, to the centre of each decoded 1-pixel projector stripe.
TEST(Triangulator, GrayCodeAloneReconstructsToTheStripeCentresAndRefinesByTheirEdges) {
  auto sc = sim::MakePreset("plane500");
  ASSERT_TRUE(sc.ok());
  patterns::PatternSequence seq;
  seq.projector_width = sc->sequence.projector_width;
  seq.projector_height = sc->sequence.projector_height;
  patterns::PatternGroup white, black;
  white.type = patterns::GroupType::kWhite;
  black.type = patterns::GroupType::kBlack;
  seq.groups = {white, black};
  seq.AddGrayCode(patterns::Direction::kVertical, 1, false);
  ASSERT_EQ(seq.groups.back().bits, 10);
  std::string why;
  ASSERT_TRUE(seq.Check(&why)) << why;
  sim::VirtualRig rig(sc->rig, sc->scene, sc->render);
  std::vector<cv::Mat> frames;
  ASSERT_TRUE(rig.RenderSequence(seq, &frames).ok());
  ASSERT_EQ(frames.size(), 12u);
  decode::DecodeResult dec;
  decode::DecodeOptions centres;
  centres.gray.refine_edges = false;  // first the stripe centres alone
  ASSERT_TRUE(decode::DecodeSequence(seq, frames, centres, &dec).ok());
  ASSERT_TRUE(dec.vertical.present);
  const sim::GroundTruth truth = rig.Truth();
  double sum = 0, sum2 = 0;
  long n = 0, far = 0, truth_px = 0;
  for (int y = 0; y < truth.mask.rows; ++y)
    for (int x = 0; x < truth.mask.cols; ++x) {
      if (!truth.mask.at<uint8_t>(y, x)) continue;
      ++truth_px;
      const float u = dec.vertical.coordinate.at<float>(y, x);
      if (!dec.mask.at<uint8_t>(y, x) || !std::isfinite(u)) continue;
      const double e = u - truth.projector.at<cv::Vec2f>(y, x)[0];
      sum += e, sum2 += e * e, ++n, far += std::abs(e) > 2;
    }
  ASSERT_GT(n, 0.95 * truth_px);
  // Rounding to the stripe centre: uniform within ±0.5 px, RMS 1/√12 = 0.29 px; a bit read wrong
  // where the camera pixel straddles a stripe edge moves it by one stripe.
  EXPECT_NEAR(sum / n, 0, 0.05);
  EXPECT_LT(std::sqrt(sum2 / n), 0.45) << std::sqrt(sum2 / n);
  EXPECT_LT(far, 0.001 * n) << far;
  TriangulationOptions o;
  auto tri = Triangulator::Create(sc->rig, o);
  ASSERT_TRUE(tri.ok());
  geometry::PointCloud cloud;
  ASSERT_TRUE((*tri)->Triangulate(dec, &cloud).ok());
  auto ev = pipeline::EvaluateAgainstTruth(cloud, truth, sc->rig.camera, {});
  ASSERT_TRUE(ev.ok());
  // In depth the rounding is 0.32 mm RMS here (1 projector px ≈ 1 mm at 500 mm), ~4× the
  // 3-step fringes' noise; no point is off by a stripe.
  EXPECT_LT(ev->rms_mm, 0.45);
  EXPECT_LT(ev->outlier_fraction, 0.01);
  EXPECT_GE(ev->valid_fraction, 0.99);
  // Refined between the stripe edges (the default): the rounding staircase is gone, down to the
  // noise of reading the edges (σ = 1 DN).
  decode::DecodeResult refined;
  ASSERT_TRUE(decode::DecodeSequence(seq, frames, {}, &refined).ok());
  EXPECT_GT(refined.vertical.gray.refined, 0.9 * refined.vertical.gray.labelled);  // 94 %: the rest lack an edge pair
  double rsum2 = 0;
  long rn = 0;
  for (int y = 0; y < truth.mask.rows; ++y)
    for (int x = 0; x < truth.mask.cols; ++x) {
      const float u = refined.vertical.coordinate.at<float>(y, x);
      if (!truth.mask.at<uint8_t>(y, x) || !refined.mask.at<uint8_t>(y, x) || !std::isfinite(u)) continue;
      const double e = u - truth.projector.at<cv::Vec2f>(y, x)[0];
      rsum2 += e * e, ++rn;
    }
  ASSERT_GT(rn, 0.95 * truth_px);
  EXPECT_LT(std::sqrt(rsum2 / rn), 0.5 * std::sqrt(sum2 / n)) << std::sqrt(rsum2 / rn);
  geometry::PointCloud refined_cloud;
  ASSERT_TRUE((*tri)->Triangulate(refined, &refined_cloud).ok());
  auto rev = pipeline::EvaluateAgainstTruth(refined_cloud, truth, sc->rig.camera, {});
  ASSERT_TRUE(rev.ok());
  EXPECT_LT(rev->rms_mm, 0.5 * ev->rms_mm) << rev->rms_mm;
  EXPECT_LT(rev->outlier_fraction, 0.001);
  // Without inverses and without white/black frames there is nothing to threshold against.
  patterns::PatternSequence bare;
  bare.projector_width = seq.projector_width;
  bare.projector_height = seq.projector_height;
  bare.AddGrayCode(patterns::Direction::kVertical, 1, false);
  const std::vector<cv::Mat> bits(frames.begin() + 2, frames.end());
  const base::Status s = decode::DecodeSequence(bare, bits, {}, &dec);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("white and a black frame"), std::string::npos) << s.message();
}

// The virtual scanner's scenes through wide-angle camera models: a 190° equidistant fisheye, a
// central catadioptric (mirror) camera and the Taylor model of omni_taylor.md §6 (at half size),
// with a wide projector beside them. The truth's surface points project back onto their own
// pixels through each model, and TriangulateRays with the model's rays recovers them: exactly
// without noise (both fringe directions with the projector's distortion undone, and one direction
// by the iterative solve), and with 1 DN of noise to the phase noise's level, without a gross
// error (the far wall, 68° off the axis and 1.2 m away, triangulates over a 7° angle).
TEST(RayTriangulation, WideAngleCamerasScanThroughTheirModels) {
  auto preset = sim::MakePreset("plane500-xy");  // vertical + horizontal fringes, projector distortion
  ASSERT_TRUE(preset.ok());
  geometry::RigCalibration rig = preset->rig;
  rig.camera = geometry::PinholeCamera::FromFov(640, 512, 90);  // only its size counts
  rig.projector.fx = rig.projector.fy = 450;                    // ±49° across its columns
  rig.projector_from_camera = geometry::Rigid3::LookAt(Eigen::Vector3d(150, 0, 0), Eigen::Vector3d(0, 0, 400));
  sim::Scene scene;
  sim::PlaneObject wall;
  wall.center = Eigen::Vector3d(0, 0, 450);
  scene.planes.push_back(wall);
  sim::SphereObject ball;
  ball.center = Eigen::Vector3d(-60, 30, 330);
  ball.radius = 70;
  scene.spheres.push_back(ball);

  auto fisheye = std::make_shared<geometry::EquidistantFisheye>();
  fisheye->width = 640, fisheye->height = 512, fisheye->xc = 320.4, fisheye->yc = 255.8;
  fisheye->k = 250 / fisheye->max_theta;  // 190°, the image circle 250 px
  auto mirror = std::make_shared<geometry::CatadioptricUnified>();
  mirror->width = 640, mirror->height = 512, mirror->cx = 319.6, mirror->cy = 256.2;
  mirror->fx = mirror->fy = 170, mirror->xi = 0.9, mirror->min_theta = 0;
  auto taylor = std::make_shared<geometry::TaylorOmniCamera>();
  taylor->width = 640, taylor->height = 512, taylor->xc = 320.35, taylor->yc = 256.15;
  taylor->poly = {-115, 0, 2.3e-3, -1.6e-6, 4e-9};  // §6's quartic for pixels half the size
  ASSERT_TRUE(taylor->FitInverse().ok());
  const std::vector<std::pair<const char*, std::shared_ptr<const geometry::CameraModel>>> models = {
      {"equidistant 190", fisheye}, {"catadioptric xi 0.9", mirror}, {"Taylor quartic", taylor}};

  patterns::PatternSequence one_direction;
  one_direction.AddMultiFrequency(patterns::Direction::kVertical, {1024.0 / 16.0, 1024.0}, 3);
  for (const auto& [name, model] : models) {
    SCOPED_TRACE(name);
    const cv::Mat rays = geometry::RayMapOf(*model);
    for (const int run : {0, 1, 2}) {
      const bool noisy = run == 2;
      sim::RenderOptions render = preset->render;
      if (!noisy) render.noise_sigma = 0, render.bit_depth = 16;
      const sim::VirtualRig virtual_rig(rig, scene, render, model);
      const sim::GroundTruth truth = virtual_rig.Truth();
      const patterns::PatternSequence& seq = run == 1 ? one_direction : preset->sequence;
      std::vector<cv::Mat> frames;
      ASSERT_TRUE(virtual_rig.RenderSequence(seq, &frames).ok());
      decode::DecodeResult dec;
      ASSERT_TRUE(decode::DecodeSequence(seq, frames, {}, &dec).ok());
      geometry::PointCloud cloud;
      ASSERT_TRUE(TriangulateRays(rays, rig.projector, rig.projector_from_camera, dec, {}, &cloud).ok());
      // Over the pixels wholly lit (the truth's mask) away from the sphere's silhouette.
      size_t lit = 0, found = 0, back_projected = 0, beyond_projector = 0;
      double widest_deg = 0;
      std::vector<double> err;
      for (int y = 2; y < truth.mask.rows - 2; ++y)
        for (int x = 2; x < truth.mask.cols - 2; ++x) {
          if (!truth.mask.at<uint8_t>(y, x)) continue;
          const cv::Vec3f t = truth.points.at<cv::Vec3f>(y, x);
          const Eigen::Vector3d tp(t[0], t[1], t[2]);
          bool edge = false;
          for (int j = -2; j <= 2; ++j)
            for (int i = -2; i <= 2; ++i) edge = edge || !truth.mask.at<uint8_t>(y + j, x + i) ||
                                                std::abs(truth.points.at<cv::Vec3f>(y + j, x + i)[2] - t[2]) > 3;
          if (edge) continue;
          ++lit;
          // Lit only inside the projector's own field (its radial polynomial, past its reach,
          // folds far points back into the image; the renderer must not light them).
          const Eigen::Vector3d in_proj = rig.projector_from_camera * tp;
          const Eigen::Vector2d lin = rig.projector.K().topLeftCorner<2, 3>() * (in_proj / in_proj.z());
          beyond_projector += lin.x() < -0.2 * rig.projector.width || lin.x() > 1.2 * rig.projector.width ||
                              lin.y() < -0.2 * rig.projector.height || lin.y() > 1.2 * rig.projector.height;
          widest_deg = std::max(widest_deg, std::acos(tp.normalized().z()) * 180 / M_PI);
          Eigen::Vector2d px;
          if (model->ProjectPoint(tp, &px) && (px - Eigen::Vector2d(x, y)).norm() < 1e-3) ++back_projected;
          const Eigen::Vector3f& p = cloud.points[static_cast<size_t>(y) * cloud.width + x];
          if (!geometry::PointCloud::IsValid(p)) continue;
          ++found;
          err.push_back((p.cast<double>() - tp).norm());
        }
      ASSERT_GT(lit, 20000u);
      std::sort(err.begin(), err.end());
      const double median = err[err.size() / 2], p99 = err[err.size() * 99 / 100];
      double ss = 0;
      for (double e : err) ss += e * e;
      const size_t gross = err.end() - std::upper_bound(err.begin(), err.end(), 20.0);
      std::printf("%s, %s: %zu lit pixels (up to %.0f deg off the axis), %.2f%% reconstructed; error median %.4f, "
                  "99%% %.4f, RMS %.4f mm, %zu over 20 mm\n",
                  name, run == 0 ? "no noise, both directions" : run == 1 ? "no noise, one direction" : "noise 1 DN",
                  lit, widest_deg, 100.0 * found / lit, median, p99, std::sqrt(ss / err.size()), gross);
      EXPECT_EQ(back_projected, lit);
      EXPECT_EQ(beyond_projector, 0u);
      EXPECT_GT(static_cast<double>(found) / lit, 0.995);
      if (!noisy) {
        EXPECT_LT(median, 0.02);
        EXPECT_LT(p99, 0.1);
      } else {
        EXPECT_LT(median, 0.5);
        EXPECT_LT(gross, err.size() / 1000);
      }
    }
  }
  // Bad input: rays of another size, no ray map.
  decode::DecodeResult dec;
  dec.mask = cv::Mat(100, 100, CV_8U, cv::Scalar(255));
  dec.vertical.present = true;
  geometry::PointCloud cloud;
  EXPECT_EQ(TriangulateRays(geometry::RayMapOf(*fisheye), rig.projector, rig.projector_from_camera, dec, {}, &cloud)
                .code(),
            base::StatusCode::kBadInput);
  EXPECT_EQ(TriangulateRays(cv::Mat(100, 100, CV_32F), rig.projector, rig.projector_from_camera, dec, {}, &cloud)
                .code(),
            base::StatusCode::kInvalidArgument);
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

// The pair's rectification, on stereo-plane-vm's cameras (each with its own distortion) and on
// the same pair verged by 10° and raised by 30 mm: a surface point's two images land on one
// rectified row, the maps send each rectified position back to the pixel that sees it, and the
// two rectified rays meet at the point. A baseline along the optical axes is refused.
TEST(StereoRectification, RowsAreEpipolarLinesThroughBothModels) {
  auto sc = sim::MakeStereoPreset("stereo-plane-vm");
  ASSERT_TRUE(sc.ok());
  geometry::StereoPair verged = sc->stereo;
  verged.right_from_left.rotation =
      Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix() * verged.right_from_left.rotation;
  verged.right_from_left.translation += Eigen::Vector3d(0, 30, 0);
  for (const geometry::StereoPair* rig : {&sc->stereo, &verged}) {
    SCOPED_TRACE(rig == &verged ? "verged" : "stereo-plane-vm");
    const StereoRays rays = MakeStereoRays(*rig);
    const StereoRectification& r = rays.rect;
    ASSERT_FALSE(r.empty());
    const Eigen::Vector3d c2 = -rig->right_from_left.rotation.transpose() * rig->right_from_left.translation;
    double worst_row = 0, worst_back = 0, worst_gap = 0;
    int seen = 0;
    for (int i = 0; i < 400; ++i) {
      // Points over the left image at 400–700 mm.
      const double px = 20 + (i % 20) * 62.0, py = 20 + (i / 20) * 49.0, z = 400 + 15 * (i % 21);
      Eigen::Vector2d n;
      ASSERT_TRUE(rig->left.PixelToNormalized(Eigen::Vector2d(px, py), &n));
      const Eigen::Vector3d p(n.x() * z, n.y() * z, z);
      Eigen::Vector2d right_px;
      if (!rig->right.Project(rig->right_from_left * p, &right_px) || right_px.x() < 0 || right_px.y() < 0 ||
          right_px.x() > rig->right.width - 1 || right_px.y() > rig->right.height - 1)
        continue;
      ++seen;
      const cv::Vec2f l = r.left_to_rect.at<cv::Vec2f>(static_cast<int>(py), static_cast<int>(px));
      const Eigen::Vector3d vr = r.rect_from_left * (p - c2);
      const double xr = r.f * vr.x() / vr.z() + r.cx_right, yr = r.f * vr.y() / vr.z() + r.cy;
      worst_row = std::max(worst_row, std::abs(yr - l[1]));
      // The right map at that rectified position: the right pixel that sees the point.
      const int xi = static_cast<int>(xr), yi = static_cast<int>(yr);
      ASSERT_TRUE(xi >= 0 && yi >= 0 && xi + 1 < r.right_from_rect.cols && yi + 1 < r.right_from_rect.rows);
      const float fx = static_cast<float>(xr - xi), fy = static_cast<float>(yr - yi);
      const cv::Vec2f m = (1 - fy) * ((1 - fx) * r.right_from_rect.at<cv::Vec2f>(yi, xi) + fx * r.right_from_rect.at<cv::Vec2f>(yi, xi + 1)) +
                          fy * ((1 - fx) * r.right_from_rect.at<cv::Vec2f>(yi + 1, xi) + fx * r.right_from_rect.at<cv::Vec2f>(yi + 1, xi + 1));
      worst_back = std::max(worst_back, std::hypot(m[0] - right_px.x(), m[1] - right_px.y()));
      // The two rectified rays (the left one from its map) meet at the point.
      const Eigen::Vector3d d1 = r.rect_from_left.transpose() * Eigen::Vector3d((l[0] - r.cx_left) / r.f, (l[1] - r.cy) / r.f, 1);
      const Eigen::Vector3d d2 = r.rect_from_left.transpose() * Eigen::Vector3d((xr - r.cx_right) / r.f, (yr - r.cy) / r.f, 1);
      Eigen::Vector2d ab;
      ASSERT_TRUE(ClosestOnRays(d1, d2, c2, &ab));
      worst_gap = std::max(worst_gap, (0.5 * (ab(0) * d1 + c2 + ab(1) * d2) - p).norm());
    }
    std::printf("%d points: rows %.2e px apart, the right map %.3f px off, the rays' midpoint %.4f mm from the point\n", seen,
                worst_row, worst_back, worst_gap);
    EXPECT_GT(seen, 200);
    EXPECT_LT(worst_row, 1e-3);   // float maps
    EXPECT_LT(worst_back, 0.02);  // bilinear over a smooth map
    EXPECT_LT(worst_gap, 0.01);
  }
  geometry::StereoPair along = sc->stereo;
  along.right_from_left.rotation.setIdentity();
  along.right_from_left.translation = Eigen::Vector3d(0, 0, -100);
  EXPECT_TRUE(MakeStereoRays(along).rect.empty());
  decode::DecodeResult dummy;
  dummy.mask = cv::Mat(along.left.height, along.left.width, CV_8U, cv::Scalar(255));
  dummy.vertical.present = true;
  dummy.vertical.coordinate = cv::Mat(dummy.mask.size(), CV_32F, cv::Scalar(100));
  dummy.gamma = cv::Mat(dummy.mask.size(), CV_32F, cv::Scalar(0.5));
  geometry::PointCloud cloud;
  StereoPhaseReport rep;
  const base::Status s = TriangulateStereoVisibility(dummy, dummy, along, {}, &cloud, &rep);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("cannot be rectified"), std::string::npos) << s.ToString();
}

// The colour variant (§9): the three visibility-modulated steps packed into R, G, B of one
// projector image, one colour shot per camera through a camera whose channels mix (crosstalk up
// to 25 %), separated by the known mixing (fringe calibrate colour), then matched by phase + γ.
// Half-size cameras (640x512), one sample per pixel.
TEST(StereoVisibility, ColourSingleShotPacksTheThreeStepsInOneImage) {
  const sim::StereoScenario st = testing_support::SmallStereoScenario("stereo-plane-vm", 0.5);
  const cv::Matx33d mixing(0.80, 0.22, 0.03, 0.18, 1.00, 0.20, 0.03, 0.25, 0.75);
  decode::DecodeOptions dopt;
  dopt.colour = decode::ColourCompensation{mixing, {0, 0, 0}};
  decode::DecodeResult dec[2];
  sim::GroundTruth truth;
  for (int k = 0; k < 2; ++k) {
    sim::Scenario c = k == 0 ? st.left : st.right;
    c.render.colour_camera = true;
    c.render.colour_mixing = mixing;
    c.sequence.groups[0].rgb_packed = true;
    c.sequence.NameFiles();
    c.sequence.groups[0].files.resize(1);  // one colour shot
    const sim::VirtualRig rig(c.rig, c.scene, c.render);
    const std::vector<cv::Mat> shot = {rig.RenderRgbPacked(c.sequence, 0)};
    ASSERT_EQ(shot[0].type(), CV_8UC3);
    const base::Status s = decode::DecodeSequence(c.sequence, shot, dopt, &dec[k]);
    ASSERT_TRUE(s.ok()) << s.ToString();
    if (k == 0) truth = rig.Truth();
  }
  geometry::PointCloud single, stereo;
  auto tri = Triangulator::Create(st.left.rig, {});
  ASSERT_TRUE(tri.ok());
  ASSERT_TRUE((*tri)->Triangulate(dec[0], &single).ok());
  StereoPhaseReport rep;
  const base::Status s = TriangulateStereoVisibility(dec[0], dec[1], st.stereo, {}, &stereo, &rep);
  ASSERT_TRUE(s.ok()) << s.ToString();
  auto es = pipeline::EvaluateAgainstTruth(single, truth, st.left.rig.camera, {});
  auto ec = pipeline::EvaluateAgainstTruth(stereo, truth, st.left.rig.camera, {});
  ASSERT_TRUE(es.ok() && ec.ok());
  std::printf("colour single shot (640x512): single %.4f mm, stereo VM %.4f mm (%.1fx) on %.1f%% of the left image\n",
              es->rms_mm, ec->rms_mm, es->rms_mm / ec->rms_mm, 100 * ec->valid_fraction);
  EXPECT_GT(es->rms_mm, 3 * ec->rms_mm);
  EXPECT_GT(ec->valid_fraction, 0.9);
  EXPECT_LT(ec->outlier_fraction, 0.001);
}

}  // namespace
}  // namespace fringe::reconstruct

namespace fringe::reconstruct {
namespace {

// Combined phase shifting + stereo (phase_shifting.md §8): the projector's gamma (2.2, not
// compensated) and pattern errors are the same for both cameras at a surface point, so matching
// by phase cancels them; single-camera phase shifting on the same left captures does not.
struct StereoRun {
  double single_rms = 0, stereo_rms = 0, stereo_coverage = 0, stereo_outliers = 0;
  StereoPhaseReport report;
  decode::DecodeResult left, right;
  geometry::StereoPair stereo_rig;
};

StereoRun RunStereo(const std::string& preset, double max_unwrap_residual) {
  StereoRun out;
  auto sc = sim::MakeStereoPreset(preset);
  EXPECT_TRUE(sc.ok());
  decode::DecodeOptions dopt;
  dopt.max_unwrap_residual = max_unwrap_residual;
  decode::DecodeResult dec[2];
  sim::GroundTruth truth;
  for (int k = 0; k < 2; ++k) {
    const sim::Scenario& c = k == 0 ? sc->left : sc->right;
    sim::RenderOptions render = c.render;
    render.supersampling = 1;  // one sample per pixel: the suite's time (both methods see the same images)
    sim::VirtualRig rig(c.rig, c.scene, render);
    std::vector<cv::Mat> frames;
    EXPECT_TRUE(rig.RenderSequence(c.sequence, &frames).ok());
    EXPECT_TRUE(decode::DecodeSequence(c.sequence, frames, dopt, &dec[k]).ok());
    if (k == 0) truth = rig.Truth();
  }
  auto tri = Triangulator::Create(sc->left.rig, {});
  EXPECT_TRUE(tri.ok());
  geometry::PointCloud single, stereo;
  EXPECT_TRUE((*tri)->Triangulate(dec[0], &single).ok());
  const base::Status s = TriangulateStereoPhase(dec[0], dec[1], sc->stereo, cv::Size(1024, 768), {}, &stereo, &out.report);
  EXPECT_TRUE(s.ok()) << s.ToString();
  auto es = pipeline::EvaluateAgainstTruth(single, truth, sc->left.rig.camera, {});
  auto ec = pipeline::EvaluateAgainstTruth(stereo, truth, sc->left.rig.camera, {});
  EXPECT_TRUE(es.ok() && ec.ok());
  out.single_rms = es->rms_mm;
  out.stereo_rms = ec->rms_mm;
  out.stereo_coverage = ec->valid_fraction;
  out.stereo_outliers = ec->outlier_fraction;
  out.left = dec[0];
  out.right = dec[1];
  out.stereo_rig = sc->stereo;
  std::printf("%-24s single %.4f mm, stereo %.4f mm (%.1fx), stereo covers %.1f%%, epipolar RMS %.3f px\n",
              preset.c_str(), out.single_rms, out.stereo_rms, out.single_rms / out.stereo_rms, 100 * out.stereo_coverage,
              out.report.epipolar_rms_px);
  return out;
}

TEST(StereoPhase, MatchingByPhaseCancelsTheProjectorsErrors) {
  const StereoRun plain = RunStereo("stereo-plane", 1.2);
  EXPECT_GT(plain.single_rms, 5 * plain.stereo_rms);
  EXPECT_GT(plain.stereo_coverage, 0.4);  // where both cameras see the board
  EXPECT_LT(plain.stereo_outliers, 0.001);
  EXPECT_LT(plain.report.epipolar_rms_px, 0.5);
  {
    // Bad input: a calibration for another camera size, and cameras that see different parts of
    // the projector (no overlap: the right phases point 3000 px away).
    geometry::PointCloud cloud;
    StereoPhaseReport rep;
    geometry::StereoPair other = plain.stereo_rig;
    other.left.width = 640;
    const base::Status size = TriangulateStereoPhase(plain.left, plain.right, other, cv::Size(1024, 768), {}, &cloud, &rep);
    EXPECT_EQ(size.code(), base::StatusCode::kBadInput);
    EXPECT_NE(size.message().find("left captures are 1280x1024"), std::string::npos) << size.ToString();
    decode::DecodeResult apart = plain.right;
    apart.vertical.coordinate = apart.vertical.coordinate.clone() + 3000.0;
    const base::Status none = TriangulateStereoPhase(plain.left, apart, plain.stereo_rig, cv::Size(1024, 768), {}, &cloud, &rep);
    EXPECT_EQ(none.code(), base::StatusCode::kNoSignal) << none.ToString();
    EXPECT_NE(none.message().find("same projected fringes"), std::string::npos) << none.ToString();
  }
  const StereoRun distorted = RunStereo("stereo-plane-distorted", 1.2);
  EXPECT_GT(distorted.single_rms, 5 * distorted.stereo_rms);
  // The distorted fine phase disagrees with the coarse sets' prediction by more than the default
  // 1.2 rad at many pixels, which temporal unwrapping then leaves out (both methods alike).
  EXPECT_GT(distorted.stereo_coverage, 0.15);
  EXPECT_LT(distorted.stereo_outliers, 0.005);
}

// The visibility-modulated pattern (§9) on two cameras: 3 images, one phase + γ.
struct VmRun {
  // wrong/cover: a match is correct when its point's image in the right camera lies within 1 px
  // of the true one (disparity error ≤ 1 px); gross: the share of matches off by more than 2 px.
  double single_rms = 0, stereo_rms = 0, wrong = 0, cover_of_overlap = 0, gross = 0;
  StereoPhaseReport report;
};

VmRun RunVisibility(const std::string& preset) {
  VmRun out;
  auto sc = sim::MakeStereoPreset(preset);
  EXPECT_TRUE(sc.ok());
  decode::DecodeResult dec[2];
  sim::GroundTruth truth[2];
  for (int k = 0; k < 2; ++k) {
    const sim::Scenario& c = k == 0 ? sc->left : sc->right;
    EXPECT_EQ(c.sequence.FrameCount(), 3);
    sim::RenderOptions render = c.render;
    render.supersampling = 1;  // one sample per pixel: the suite's time (both methods see the same images)
    sim::VirtualRig rig(c.rig, c.scene, render);
    std::vector<cv::Mat> frames;
    EXPECT_TRUE(rig.RenderSequence(c.sequence, &frames).ok());
    const base::Status s = decode::DecodeSequence(c.sequence, frames, {}, &dec[k]);
    EXPECT_TRUE(s.ok()) << s.ToString();
    truth[k] = rig.Truth();
  }
  auto tri = Triangulator::Create(sc->left.rig, {});
  EXPECT_TRUE(tri.ok());
  geometry::PointCloud single, stereo;
  EXPECT_TRUE((*tri)->Triangulate(dec[0], &single).ok());
  const base::Status s = TriangulateStereoVisibility(dec[0], dec[1], sc->stereo, {}, &stereo, &out.report);
  EXPECT_TRUE(s.ok()) << s.ToString();
  auto es = pipeline::EvaluateAgainstTruth(single, truth[0], sc->left.rig.camera, {});
  auto ec = pipeline::EvaluateAgainstTruth(stereo, truth[0], sc->left.rig.camera, {});
  EXPECT_TRUE(es.ok() && ec.ok());
  out.single_rms = es->rms_mm;
  out.stereo_rms = ec->rms_mm;
  // The overlap: left pixels whose true surface point the right camera sees too. A match is
  // correct when the right camera sees its point within 1 px of where it sees the true point
  // (a disparity error of at most 1 px, ~0.8 mm here); off by more than 2 px it is a gross error
  // (Middlebury's "bad 2.0"), a match to another surface point rather than a noisy one.
  long overlap = 0, correct = 0, matched_in_overlap = 0, gross = 0;
  const geometry::Rigid3& right_from_left = sc->stereo.right_from_left;
  for (int y = 0; y < truth[0].depth.rows; ++y) {
    for (int x = 0; x < truth[0].depth.cols; ++x) {
      const float z = truth[0].depth.at<float>(y, x);
      if (!std::isfinite(z) || !truth[0].mask.at<uint8_t>(y, x)) continue;
      Eigen::Vector2d n;
      if (!sc->left.rig.camera.PixelToNormalized(Eigen::Vector2d(x, y), &n)) continue;
      const Eigen::Vector3d p(n.x() * z, n.y() * z, z);
      const Eigen::Vector3d q = right_from_left * p;
      Eigen::Vector2d px;
      if (!sc->stereo.right.Project(q, &px)) continue;
      const int rx = static_cast<int>(std::lround(px.x())), ry = static_cast<int>(std::lround(px.y()));
      if (rx < 1 || ry < 1 || rx + 1 >= truth[1].depth.cols || ry + 1 >= truth[1].depth.rows) continue;
      const float zr = truth[1].depth.at<float>(ry, rx);
      if (!std::isfinite(zr) || std::abs(zr - q.z()) > 1.0 || !truth[1].mask.at<uint8_t>(ry, rx)) continue;
      ++overlap;
      const Eigen::Vector3f& m = stereo.points[static_cast<size_t>(y) * stereo.width + x];
      if (!geometry::PointCloud::IsValid(m)) continue;
      ++matched_in_overlap;
      Eigen::Vector2d seen;
      const double off = sc->stereo.right.Project(right_from_left * m.cast<double>(), &seen) ? (seen - px).norm() : 1e9;
      correct += off <= 1.0;
      gross += off > 2.0;
    }
  }
  out.wrong = matched_in_overlap ? 1.0 - static_cast<double>(correct) / matched_in_overlap : 1.0;
  out.cover_of_overlap = overlap ? static_cast<double>(correct) / overlap : 0.0;
  out.gross = matched_in_overlap ? static_cast<double>(gross) / matched_in_overlap : 1.0;
  std::printf("%-18s single %.4f mm, stereo VM %.4f mm (%.1fx); %ld overlap px, correct matches on %.2f%% of it, "
              "%.3f%% of the matches off by > 1 px, %.3f%% by > 2 px; epipolar RMS %.3f px\n",
              preset.c_str(), out.single_rms, out.stereo_rms, out.single_rms / out.stereo_rms, overlap,
              100 * out.cover_of_overlap, 100 * out.wrong, 100 * out.gross, out.report.epipolar_rms_px);
  return out;
}

TEST(StereoVisibility, ThreeImagesMatchedByPhaseAndModulation) {
  // Measured (one sample per pixel): plane 2.95 vs 0.133 mm (22.2x), correct matches on 99.84 %
  // of the overlap, 0.02 % off by > 1 px; relief 3.90 vs 0.54 mm (7.2x), 99.23 % of the overlap,
  // 0.26 % off by > 1 px and 0.01 % by > 2 px. The relief's missing pixels are its depth edges'
  // own (their phase is cut there), the right camera's edges, and on its bumps' flanks, where
  // the fringes are stretched in one camera, matches whose phase noise exceeds the 1 px check
  // (none without noise).
  const VmRun plane = RunVisibility("stereo-plane-vm");
  EXPECT_GT(plane.single_rms, 3 * plane.stereo_rms);
  EXPECT_LT(plane.wrong, 0.001);
  EXPECT_GT(plane.cover_of_overlap, 0.995);
  const VmRun relief = RunVisibility("stereo-relief-vm");
  EXPECT_GT(relief.single_rms, 3 * relief.stereo_rms);
  EXPECT_LT(relief.wrong, 0.01);
  EXPECT_LT(relief.gross, 0.001);
  EXPECT_GT(relief.cover_of_overlap, 0.99);
}

}  // namespace
}  // namespace fringe::reconstruct
