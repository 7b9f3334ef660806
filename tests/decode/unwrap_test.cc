#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/decode/decoder.h"
#include "core/decode/unwrap.h"
#include "core/sim/presets.h"
#include "tests/support/small_scenario.h"

namespace fringe::decode {
namespace {

using patterns::Direction;
using patterns::PatternSequence;

cv::Mat Wrap(const cv::Mat& abs) {
  cv::Mat w(abs.size(), CV_32F);
  for (int i = 0; i < static_cast<int>(abs.total()); ++i) {
    double v = std::fmod(abs.at<float>(i), 2 * M_PI);
    w.at<float>(i) = static_cast<float>(v < 0 ? v + 2 * M_PI : v);
  }
  return w;
}

TEST(UnwrapTemporal, RecoversTheFineOrderAndRejectsInconsistency) {
  cv::Mat coarse(1, 1000, CV_32F), fine_abs(1, 1000, CV_32F);
  for (int x = 0; x < 1000; ++x) {
    coarse.at<float>(x) = static_cast<float>(2 * M_PI * x / 1000.0);
    fine_abs.at<float>(x) = static_cast<float>(2 * M_PI * 16 * x / 1000.0);
  }
  cv::Mat out;
  UnwrapTemporal(coarse, 16.0, Wrap(fine_abs), 1.2, &out);
  for (int x = 0; x < 1000; ++x) ASSERT_NEAR(out.at<float>(x), fine_abs.at<float>(x), 1e-4) << x;
  // A coarse error of 0.1 rad is amplified to 1.6 rad > 1.2: rejected (NaN), not mis-ordered.
  cv::Mat bad = coarse.clone();
  bad.at<float>(500) += 0.1f;
  UnwrapTemporal(bad, 16.0, Wrap(fine_abs), 1.2, &out);
  EXPECT_TRUE(std::isnan(out.at<float>(500)));
  EXPECT_FALSE(std::isnan(out.at<float>(501)));
}

TEST(GrayCode, DecodesRenderedPatternsAndToleratesOneWeakBit) {
  PatternSequence s;
  s.AddGrayCodeForPitch(Direction::kVertical, 64);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < s.FrameCount(); ++i) frames.push_back(s.Render(i).rowRange(0, 2));
  cv::Mat stripe;
  ASSERT_TRUE(DecodeGrayCode(frames, s.groups[0].bits, true, 4.0, {}, &stripe).ok());
  for (int u = 0; u < 1024; ++u) ASSERT_EQ(stripe.at<int>(0, u), u / 32) << u;
  // One bit without contrast (as at a stripe edge) still decodes; two do not.
  frames[0].at<uint8_t>(1, 100) = frames[1].at<uint8_t>(1, 100) = 128;
  ASSERT_TRUE(DecodeGrayCode(frames, s.groups[0].bits, true, 4.0, {}, &stripe).ok());
  EXPECT_GE(stripe.at<int>(1, 100), 0);
  frames[2].at<uint8_t>(1, 100) = frames[3].at<uint8_t>(1, 100) = 128;
  ASSERT_TRUE(DecodeGrayCode(frames, s.groups[0].bits, true, 4.0, {}, &stripe).ok());
  EXPECT_EQ(stripe.at<int>(1, 100), -1);
}

TEST(GrayCode, AssistedUnwrapIsExactEvenWhenTheStripeIsOffByOne) {
  cv::Mat abs(1, 1024, CV_32F), stripe(1, 1024, CV_32S);
  for (int u = 0; u < 1024; ++u) {
    abs.at<float>(u) = static_cast<float>(2 * M_PI * u / 64.0);
    stripe.at<int>(u) = u / 32;
  }
  stripe.at<int>(63) = 2;  // wrong by one right at a stripe edge
  stripe.at<int>(64) = 1;
  cv::Mat out;
  UnwrapWithGrayCode(Wrap(abs), stripe, &out);
  for (int u = 0; u < 1024; ++u) ASSERT_NEAR(out.at<float>(u), abs.at<float>(u), 1e-3) << u;
}

TEST(PhaseToProjectorCoordinate, ScalesAndRejectsOutOfRange) {
  cv::Mat abs = (cv::Mat_<float>(1, 4) << 0.f, static_cast<float>(M_PI), 1000.f, -1.f);
  cv::Mat u;
  PhaseToProjectorCoordinate(abs, 64, 1024, &u);
  EXPECT_NEAR(u.at<float>(1), 32.0f, 1e-4);
  EXPECT_TRUE(std::isnan(u.at<float>(2)));  // 10186 px > 1023.5
  EXPECT_TRUE(std::isnan(u.at<float>(3)));  // -10 px
}

using testing_support::SmallScenario;

std::vector<cv::Mat> Render(const sim::Scenario& sc) {
  sim::VirtualRig rig(sc.rig, sc.scene, sc.render);
  std::vector<cv::Mat> frames;
  EXPECT_TRUE(rig.RenderSequence(sc.sequence, &frames).ok());
  return frames;
}

TEST(DecodeSequence, ProjectorCoordinatesMatchTheTruth) {
  sim::Scenario sc = SmallScenario("plane500-clean");
  const auto frames = Render(sc);
  DecodeResult r;
  ASSERT_TRUE(DecodeSequence(sc.sequence, frames, {}, &r).ok());
  const sim::GroundTruth t = sim::VirtualRig(sc.rig, sc.scene, sc.render).Truth();
  double worst = 0;
  int compared = 0;
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 320; ++x) {
      if (!t.mask.at<uint8_t>(y, x) || !r.mask.at<uint8_t>(y, x)) continue;
      worst = std::max(worst, (double)std::abs(r.vertical.coordinate.at<float>(y, x) - t.projector.at<cv::Vec2f>(y, x)[0]));
      ++compared;
    }
  EXPECT_GT(compared, 0.99 * cv::countNonZero(t.mask));
  // Noise-free 16-bit: quantisation (1/65535) and supersampling keep u^p within 0.005 px.
  EXPECT_LT(worst, 0.005);
  EXPECT_GT(r.valid_fraction, 0.98);
}

TEST(DecodeSequence, GrayCodeAndThreeFrequencySetsDecode) {
  for (const char* preset : {"plane500-gray", "plane500-3freq", "plane500-xy"}) {
    sim::Scenario sc = SmallScenario(preset);
    DecodeResult r;
    ASSERT_TRUE(DecodeSequence(sc.sequence, Render(sc), {}, &r).ok()) << preset;
    const sim::GroundTruth t = sim::VirtualRig(sc.rig, sc.scene, sc.render).Truth();
    double sum2 = 0;
    int n = 0;
    for (int y = 0; y < 256; ++y)
      for (int x = 0; x < 320; ++x) {
        if (!t.mask.at<uint8_t>(y, x) || !r.mask.at<uint8_t>(y, x)) continue;
        sum2 += std::pow(r.vertical.coordinate.at<float>(y, x) - t.projector.at<cv::Vec2f>(y, x)[0], 2);
        if (r.horizontal.present)
          sum2 += std::pow(r.horizontal.coordinate.at<float>(y, x) - t.projector.at<cv::Vec2f>(y, x)[1], 2);
        ++n;
      }
    // σ = 1 DN, I'' ≈ 100 DN: σ_u ≈ sqrt(2/N)/100·pitch/2π ≈ 0.08 px for 64 px pitch; no order errors
    // (an order error would add 64 px).
    EXPECT_LT(std::sqrt(sum2 / n), 0.15) << preset;
    EXPECT_GT(r.valid_fraction, 0.97) << preset;
  }
}

TEST(DecodeSequence, DarkOrSaturatedCapturesReportNoFringeContrast) {
  sim::Scenario sc = SmallScenario("plane500");
  std::vector<cv::Mat> dark(6, cv::Mat(256, 320, CV_8U, cv::Scalar(3)));
  DecodeResult r;
  base::Status s = DecodeSequence(sc.sequence, dark, {}, &r);
  EXPECT_EQ(s.code(), base::StatusCode::kNoSignal);
  EXPECT_NE(s.message().find("no fringe contrast: 0.00% of pixels usable"), std::string::npos) << s.message();
  std::vector<cv::Mat> saturated = Render(sc);
  for (auto& f : saturated) f = cv::min(f * 4, 255);
  s = DecodeSequence(sc.sequence, saturated, {}, &r);
  EXPECT_EQ(s.code(), base::StatusCode::kNoSignal) << s.ToString();
  EXPECT_NE(s.message().find("no fringe contrast"), std::string::npos);
}

TEST(DecodeSequence, WrongCountsSizesAndSequencesAreBadInput) {
  sim::Scenario sc = SmallScenario("plane500");
  auto frames = Render(sc);
  DecodeResult r;
  auto five = frames;
  five.pop_back();
  base::Status s = DecodeSequence(sc.sequence, five, {}, &r);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("needs 6 images, got 5"), std::string::npos) << s.message();
  auto sized = frames;
  cv::resize(sized[3], sized[3], cv::Size(160, 128));
  s = DecodeSequence(sc.sequence, sized, {}, &r);
  EXPECT_NE(s.message().find("frame 3: size 160x128"), std::string::npos) << s.message();
  PatternSequence only_fine;
  only_fine.AddPhaseShift(Direction::kVertical, 64, 3);
  // One fringe set: unwrapped spatially by default (relative), and temporal unwrapping is refused.
  s = DecodeSequence(only_fine, std::vector<cv::Mat>(frames.begin(), frames.begin() + 3), {}, &r);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_TRUE(r.vertical.relative);
  DecodeOptions temporal;
  temporal.unwrap = UnwrapMethod::kTemporal;
  s = DecodeSequence(only_fine, std::vector<cv::Mat>(frames.begin(), frames.begin() + 3), temporal, &r);
  EXPECT_EQ(s.code(), base::StatusCode::kUnsupported);
  EXPECT_NE(s.message().find("1-period cue"), std::string::npos);
}

}  // namespace
}  // namespace fringe::decode
