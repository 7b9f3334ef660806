#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <map>
#include <random>

#include "core/decode/decoder.h"
#include "core/decode/spatial_unwrap.h"
#include "core/sim/renderer.h"
#include "tests/support/small_scenario.h"

namespace fringe::decode {
namespace {

constexpr double kTwoPi = 2 * M_PI;

cv::Mat WrapMap(const cv::Mat& abs) {
  cv::Mat w(abs.size(), CV_32F);
  for (int i = 0; i < static_cast<int>(abs.total()); ++i) {
    const float a = abs.at<float>(i);
    if (std::isnan(a)) {
      w.at<float>(i) = NAN;
      continue;
    }
    double v = std::fmod(static_cast<double>(a), kTwoPi);
    w.at<float>(i) = static_cast<float>(v < 0 ? v + kTwoPi : v);
  }
  return w;
}

// A smooth phase: a tilt of ~12 periods across plus a bowl, in [0, ~90] rad.
cv::Mat SmoothPhase(int w, int h) {
  cv::Mat p(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = (x - w / 2.0) / w, v = (y - h / 2.0) / h;
      p.at<float>(y, x) = static_cast<float>(12 * kTwoPi * (x + 0.3 * y) / w + 20 * (u * u + v * v));
    }
  return p;
}

// Unwrapped vs truth up to one constant 2π·k (or one per region).
struct Comparison {
  int compared = 0;
  int wrong = 0;  ///< off by a whole turn (or more) from the truth, after the offset
  double worst_fraction_of_turn = 0;  ///< of the pixels not wrong: largest |error| / 2π
};

Comparison Compare(const cv::Mat& unwrapped, const cv::Mat& truth, const cv::Mat& where = {},
                   const cv::Mat& regions = {}) {
  const TurnAgreement t = CompareUpToTurns(unwrapped, truth, regions, where);
  return {t.compared, t.compared - t.agreeing, t.worst_agreeing_rad / kTwoPi};
}

TEST(SpatialUnwrap, TurnAgreementTakesOneOffsetPerRegion) {
  cv::Mat truth(1, 6, CV_32F), relative(1, 6, CV_32F);
  const float a[6] = {1, 2, 3, 4, 5, 6};
  // Region 0 one turn below, region 1 two turns above, and one pixel of region 1 a turn off.
  const float b[6] = {1 - 6.2831853f, 2 - 6.2831853f, 3 - 6.2831853f, 4 + 12.566371f, 5 + 12.566371f, 6 + 6.2831853f};
  for (int i = 0; i < 6; ++i) truth.at<float>(i) = a[i], relative.at<float>(i) = b[i];
  cv::Mat regions = (cv::Mat_<int32_t>(1, 6) << 0, 0, 0, 1, 1, 1);
  TurnAgreement t = CompareUpToTurns(relative, truth, regions, {});
  EXPECT_EQ(t.compared, 6);
  EXPECT_EQ(t.agreeing, 5);
  EXPECT_LT(t.worst_agreeing_rad, 1e-5);
  t = CompareUpToTurns(relative, truth, {}, {});  // one offset for all: region 0 is off
  EXPECT_EQ(t.agreeing, 3);
  cv::Mat where = (cv::Mat_<uint8_t>(1, 6) << 255, 255, 255, 255, 255, 0);
  EXPECT_EQ(CompareUpToTurns(relative, truth, regions, where).agreeing, 5);
  EXPECT_EQ(CompareUpToTurns(relative, truth, regions, where).compared, 5);
}

TEST(SpatialUnwrap, BothMethodsRecoverASmoothNoisyMapUpToOneTurn) {
  const cv::Mat truth = SmoothPhase(400, 300);
  cv::Mat noisy = truth.clone();
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.f, 0.15f);  // σ 0.15 rad: a poor but usable phase
  for (int i = 0; i < static_cast<int>(noisy.total()); ++i) noisy.at<float>(i) += noise(rng);
  for (SpatialMethod m : {SpatialMethod::kQualityGuided, SpatialMethod::kRaster}) {
    SpatialUnwrapOptions o;
    o.method = m;
    SpatialUnwrapResult r;
    ASSERT_TRUE(UnwrapSpatial(WrapMap(noisy), {}, o, &r).ok()) << SpatialMethodName(m);
    EXPECT_EQ(r.region_list.size(), 1u);
    EXPECT_EQ(r.unwrapped_pixels, 400 * 300);
    EXPECT_EQ(r.failed_pixels, 0);
    const Comparison c = Compare(r.unwrapped, noisy);
    EXPECT_EQ(c.compared, 400 * 300);
    EXPECT_EQ(c.wrong, 0) << SpatialMethodName(m);
    EXPECT_LT(c.worst_fraction_of_turn, 1e-4) << "the same map, whole turns apart";
    // The start pixel keeps its wrapped phase.
    const cv::Point s = r.region_list[0].start;
    EXPECT_FLOAT_EQ(r.unwrapped.at<float>(s), WrapMap(noisy).at<float>(s));
  }
}

TEST(SpatialUnwrap, QualityIsThePhaseDerivativeAndIgnoresInvalidNeighbours) {
  cv::Mat psi(3, 4, CV_32F, cv::Scalar(1.0f));
  psi.at<float>(1, 2) = 1.5f;                 // right neighbour of (1,1) differs by 0.5
  psi.at<float>(0, 1) = 1.0f + 6.0f;          // above: wraps to 6 − 2π ≈ −0.283
  psi.at<float>(2, 1) = NAN;                  // below: invalid, not counted
  cv::Mat valid(psi.size(), CV_8U);
  for (int i = 0; i < 12; ++i) valid.at<uint8_t>(i) = std::isfinite(psi.at<float>(i)) ? 255 : 0;
  const cv::Mat q = PhaseDerivativeQuality(psi, valid);
  const double dv = std::fabs(6.0 - kTwoPi);
  EXPECT_NEAR(q.at<float>(1, 1), std::sqrt(0.5 * 0.5 + dv * dv), 1e-5);
  EXPECT_TRUE(std::isnan(q.at<float>(2, 1)));
  EXPECT_NEAR(q.at<float>(0, 3), 0.0, 1e-6);
}

// The source's case: a 20 mm step seen with one 16-period set. Quality-guided unwrapping reaches
// the step's edge last and keeps the error there; the scan line carries it along the rows.
TEST(SpatialUnwrap, OnTheStepQualityGuidedAgreesWithTemporalAndRasterDoesNot) {
  // Full size: at 320x256 the shadow is a few pixels of noise between the two sides, and half
  // the map comes out one turn off.
  const auto preset = sim::MakePreset("step");
  ASSERT_TRUE(preset.ok());
  const sim::Scenario& sc = *preset;
  sim::VirtualRig rig(sc.rig, sc.scene, sc.render);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < sc.sequence.FrameCount(); ++i) frames.push_back(rig.RenderFrame(sc.sequence, i));
  DecodeResult dec;
  ASSERT_TRUE(DecodeSequence(sc.sequence, frames, {}, &dec).ok());
  const cv::Mat& temporal = dec.vertical.absolute;  // the 6-image answer
  // The 3 fine images alone, every pixel (the shadow's noise too, as the source's methods see it).
  const PhaseMaps& fine = dec.vertical.sets.back();
  const cv::Mat mask;
  // Pixels a few pixels away from what the decoder could not use (the step's shadow).
  cv::Mat away;
  cv::erode(dec.mask, away, cv::getStructuringElement(cv::MORPH_RECT, {7, 7}));
  // Quality-guided: each region with its own offset (without a mask there is one).
  SpatialUnwrapResult q;
  ASSERT_TRUE(UnwrapSpatial(fine.phase, mask, {}, &q).ok());
  const Comparison per_region = Compare(q.unwrapped, temporal, away, q.regions);
  const int wrong = per_region.wrong, compared = per_region.compared;
  ASSERT_GT(compared, 0.9 * cv::countNonZero(away));
  std::map<SpatialMethod, double> wrong_fraction;
  wrong_fraction[SpatialMethod::kQualityGuided] = double(wrong) / compared;
  // Raster: one path, so one offset for the whole map.
  SpatialUnwrapOptions o;
  o.method = SpatialMethod::kRaster;
  SpatialUnwrapResult r;
  ASSERT_TRUE(UnwrapSpatial(fine.phase, mask, o, &r).ok());
  const Comparison c = Compare(r.unwrapped, temporal, away);
  ASSERT_GT(c.compared, 0.9 * cv::countNonZero(away));
  wrong_fraction[SpatialMethod::kRaster] = double(c.wrong) / c.compared;
  for (const auto& [m, f] : wrong_fraction) RecordProperty(std::string(SpatialMethodName(m)) + "_wrong", std::to_string(f));
  EXPECT_LE(wrong_fraction[SpatialMethod::kQualityGuided], 0.001);
  EXPECT_GT(wrong_fraction[SpatialMethod::kRaster], 0.01);
}

TEST(SpatialUnwrap, DisconnectedRegionsAreReportedAndChosen) {
  cv::Mat truth = SmoothPhase(200, 100);
  cv::Mat psi = WrapMap(truth);
  psi.colRange(120, 130).setTo(NAN);        // a gap: regions of 120x100 and 70x100
  psi(cv::Rect(180, 10, 5, 5)).setTo(NAN);  // a hole inside the right region (still one region)
  cv::Mat mask(psi.size(), CV_8U, cv::Scalar(255));
  mask(cv::Rect(0, 0, 4, 4)).setTo(0);      // masked corner of the left one
  // A 3x3 island cut out of the left region by a NaN ring.
  psi(cv::Rect(59, 39, 5, 1)).setTo(NAN);
  psi(cv::Rect(59, 43, 5, 1)).setTo(NAN);
  psi(cv::Rect(59, 39, 1, 5)).setTo(NAN);
  psi(cv::Rect(63, 39, 1, 5)).setTo(NAN);

  SpatialUnwrapOptions o;
  o.all_regions = false;
  SpatialUnwrapResult r;
  ASSERT_TRUE(UnwrapSpatial(psi, mask, o, &r).ok());
  ASSERT_EQ(r.region_list.size(), 3u);
  EXPECT_EQ(r.region_list[0].pixels, 120 * 100 - 16 - 16 - 9);
  EXPECT_EQ(r.region_list[1].pixels, 70 * 100 - 25);
  EXPECT_EQ(r.region_list[2].pixels, 9);
  EXPECT_EQ(r.chosen, 0) << "the largest by default";
  EXPECT_TRUE(r.region_list[0].unwrapped);
  EXPECT_FALSE(r.region_list[1].unwrapped);
  EXPECT_FALSE(r.region_list[2].unwrapped);
  EXPECT_EQ(r.failed_pixels, 70 * 100 - 25 + 9);
  EXPECT_EQ(r.failed.at<uint8_t>(50, 150), 255);
  EXPECT_EQ(r.failed.at<uint8_t>(50, 125), 0) << "invalid input is not a failure";
  EXPECT_EQ(r.regions.at<int32_t>(50, 125), -1);
  EXPECT_EQ(r.regions.at<int32_t>(41, 61), 2);
  EXPECT_TRUE(std::isnan(r.unwrapped.at<float>(0, 0))) << "masked";
  EXPECT_EQ(Compare(r.unwrapped, truth).wrong, 0);

  // A reference pixel picks its region.
  o.reference = {150, 50};
  ASSERT_TRUE(UnwrapSpatial(psi, mask, o, &r).ok());
  EXPECT_EQ(r.chosen, 1);
  EXPECT_TRUE(r.region_list[1].unwrapped && !r.region_list[0].unwrapped);
  EXPECT_EQ(r.region_list[1].start, cv::Point(150, 50));
  EXPECT_FLOAT_EQ(r.unwrapped.at<float>(50, 150), psi.at<float>(50, 150));
  // Raster crosses the gap on its one path: every region at least min_region_pixels is there.
  o.method = SpatialMethod::kRaster;
  ASSERT_TRUE(UnwrapSpatial(psi, mask, o, &r).ok());
  EXPECT_TRUE(r.region_list[0].unwrapped && r.region_list[1].unwrapped && !r.region_list[2].unwrapped);
  EXPECT_EQ(Compare(r.unwrapped, truth, r.regions == 0).wrong, 0);

  // All regions (the default): each unwrapped on its own; the 9-pixel island is below
  // min_region_pixels.
  o = {};
  EXPECT_TRUE(o.all_regions);
  ASSERT_TRUE(UnwrapSpatial(psi, mask, o, &r).ok());
  EXPECT_TRUE(r.region_list[0].unwrapped && r.region_list[1].unwrapped && !r.region_list[2].unwrapped);
  EXPECT_EQ(r.failed_pixels, 9);
  for (int k = 0; k < 2; ++k) {
    const Comparison c = Compare(r.unwrapped, truth, r.regions == k);
    EXPECT_EQ(c.wrong, 0) << "region " << k;
    EXPECT_EQ(c.compared, r.region_list[k].pixels);
  }
  o.min_region_pixels = 9;
  ASSERT_TRUE(UnwrapSpatial(psi, mask, o, &r).ok());
  EXPECT_EQ(r.failed_pixels, 0);
}

TEST(SpatialUnwrap, BadInputIsRefusedWithAReason) {
  SpatialUnwrapResult r;
  const cv::Mat psi = WrapMap(SmoothPhase(40, 30));
  auto message = [&](const cv::Mat& p, const cv::Mat& m, SpatialUnwrapOptions o) {
    const base::Status s = UnwrapSpatial(p, m, o, &r);
    EXPECT_FALSE(s.ok());
    return s.ToString();
  };
  EXPECT_NE(message(cv::Mat(30, 40, CV_8U), {}, {}).find("single-channel float"), std::string::npos);
  EXPECT_NE(message(cv::Mat(), {}, {}).find("single-channel float"), std::string::npos);
  EXPECT_NE(message(psi, cv::Mat(10, 10, CV_8U), {}).find("mask must be 8-bit and 40x30"), std::string::npos);
  SpatialUnwrapOptions o;
  o.reference = {40, 0};
  EXPECT_NE(message(psi, {}, o).find("outside the 40x30 map"), std::string::npos);
  o.reference = {3, -1};
  EXPECT_NE(message(psi, {}, o).find("outside"), std::string::npos);
  o = {};
  o.bins = 0;
  EXPECT_NE(message(psi, {}, o).find("bins"), std::string::npos);
  cv::Mat nan(30, 40, CV_32F, cv::Scalar(NAN));
  EXPECT_EQ(UnwrapSpatial(nan, {}, {}, &r).code(), base::StatusCode::kNoSignal);
  cv::Mat holed = psi.clone();
  holed.at<float>(5, 5) = NAN;
  o = {};
  o.reference = {5, 5};
  EXPECT_NE(message(holed, {}, o).find("reference pixel (5, 5) has no valid phase"), std::string::npos);
  // Everything masked but a few pixels: the largest region is too small.
  cv::Mat mask = cv::Mat::zeros(psi.size(), CV_8U);
  mask(cv::Rect(0, 0, 3, 3)).setTo(255);
  EXPECT_NE(message(psi, mask, {}).find("fewer than min_region_pixels 64"), std::string::npos);
  // Infinite phase counts as invalid like NaN.
  cv::Mat inf = psi.clone();
  inf.at<float>(0, 0) = INFINITY;
  ASSERT_TRUE(UnwrapSpatial(inf, {}, {}, &r).ok());
  EXPECT_EQ(r.regions.at<int32_t>(0, 0), -1);
  EXPECT_TRUE(std::isnan(r.unwrapped.at<float>(0, 0)));
}

}  // namespace
}  // namespace fringe::decode
