#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/decode/fast_math.h"
#include "core/decode/phase.h"

#include <opencv2/imgproc.hpp>

namespace fringe::decode {
namespace {

// Synthetic fringes I_k = a + b cos(φ + δ_k) with known a, b, φ per pixel.
struct Synthetic {
  cv::Mat a, b, phi;
  std::vector<cv::Mat> images;
};

Synthetic MakeFringes(const std::vector<double>& shifts, int depth, double noise, unsigned seed) {
  Synthetic s;
  const int w = 257, h = 65;
  s.a.create(h, w, CV_32F);
  s.b.create(h, w, CV_32F);
  s.phi.create(h, w, CV_32F);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, noise);
  const double scale = depth == CV_16U ? 257.0 : 1.0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      s.a.at<float>(y, x) = static_cast<float>((100 + 0.2 * x) * scale);
      s.b.at<float>(y, x) = static_cast<float>((40 + 0.1 * y) * scale);
      s.phi.at<float>(y, x) = static_cast<float>(std::fmod(0.0731 * x + 0.37 * y, 2 * M_PI));
    }
  for (double d : shifts) {
    cv::Mat img(h, w, CV_32F);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        img.at<float>(y, x) = static_cast<float>(s.a.at<float>(y, x) +
                                                 s.b.at<float>(y, x) * std::cos(s.phi.at<float>(y, x) + d) +
                                                 n(rng) * scale);
    cv::Mat out;
    img.convertTo(out, depth);
    s.images.push_back(out);
  }
  return s;
}

double WrapDiff(double a, double b) { return std::remainder(a - b, 2 * M_PI); }

TEST(FastAtan2, MaxErrorOverTheCircle) {
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double t = 2 * M_PI * i / 200000.0;
    for (double r : {1e-3, 1.0, 1e4}) {
      const float y = static_cast<float>(r * std::sin(t)), x = static_cast<float>(r * std::cos(t));
      double ref = std::atan2(static_cast<double>(y), static_cast<double>(x));
      if (ref < 0) ref += 2 * M_PI;
      const float got = FastAtan2Positive(y, x);
      ASSERT_GE(got, 0.0f);
      ASSERT_LT(got, static_cast<float>(2 * M_PI));
      worst = std::max(worst, std::abs(WrapDiff(got, ref)));
    }
  }
  EXPECT_LT(worst, 2.5e-6) << worst;  // the bound documented in fast_math.h
  EXPECT_EQ(FastAtan2Positive(0.f, 0.f), 0.f);
}

TEST(WrappedPhase, ThreeStepExactOnNoiseFreeFloatInput) {
  const auto shifts = UniformShifts(3);
  const Synthetic s = MakeFringes(shifts, CV_32F, 0, 1);
  PhaseMaps m;
  ASSERT_TRUE(ComputeWrappedPhase(s.images, shifts, {}, &m).ok());
  for (int y = 0; y < s.phi.rows; y += 3)
    for (int x = 0; x < s.phi.cols; x += 5) {
      ASSERT_NEAR(WrapDiff(m.phase.at<float>(y, x), s.phi.at<float>(y, x)), 0, 2e-5);
      ASSERT_NEAR(m.bias.at<float>(y, x), s.a.at<float>(y, x), 1e-3);
      ASSERT_NEAR(m.modulation.at<float>(y, x), s.b.at<float>(y, x), 1e-3);
    }
  // The source's closed form for α = 2π/3: φ = atan2(√3 (I1 − I3), 2 I2 − I1 − I3).
  const float i1 = s.images[0].at<float>(10, 20), i2 = s.images[1].at<float>(10, 20),
              i3 = s.images[2].at<float>(10, 20);
  double closed = std::atan2(std::sqrt(3.0) * (i1 - i3), 2 * i2 - i1 - i3);
  if (closed < 0) closed += 2 * M_PI;
  EXPECT_NEAR(WrapDiff(m.phase.at<float>(10, 20), closed), 0, 1e-5);
  // γ = sqrt(3(I1−I3)² + (2I2−I1−I3)²) / (I1+I2+I3)
  const cv::Mat gamma = DataModulation(m);
  const double g = std::sqrt(3 * std::pow(i1 - i3, 2) + std::pow(2 * i2 - i1 - i3, 2)) / (i1 + i2 + i3);
  EXPECT_NEAR(gamma.at<float>(10, 20), g, 1e-5);
}

TEST(WrappedPhase, GeneralAlphaThreeStepMatchesTheSourceFormula) {
  const double alpha = M_PI / 2;  // non-uniform: −α, 0, +α with α ≠ 2π/3
  const std::vector<double> shifts = {-alpha, 0, alpha};
  const Synthetic s = MakeFringes(shifts, CV_32F, 0, 2);
  PhaseMaps m;
  ASSERT_TRUE(ComputeWrappedPhase(s.images, shifts, {}, &m).ok());
  for (int y = 0; y < s.phi.rows; y += 7)
    for (int x = 0; x < s.phi.cols; x += 11) {
      const double i1 = s.images[0].at<float>(y, x), i2 = s.images[1].at<float>(y, x),
                   i3 = s.images[2].at<float>(y, x);
      // φ = atan{[(1 − cos α)/sin α]·(I1 − I3)/(2I2 − I1 − I3)} with the quadrant from the signs.
      double phi = std::atan2((1 - std::cos(alpha)) / std::sin(alpha) * (i1 - i3), 2 * i2 - i1 - i3);
      if (phi < 0) phi += 2 * M_PI;
      ASSERT_NEAR(WrapDiff(m.phase.at<float>(y, x), phi), 0, 3e-5);
      const double bias = (i1 + i3 - 2 * i2 * std::cos(alpha)) / (2 * (1 - std::cos(alpha)));
      ASSERT_NEAR(m.bias.at<float>(y, x), bias, 1e-3);
    }
}

TEST(WrappedPhase, FastKernelMatchesReferenceOnNoisyIntegerImages) {
  for (int steps : {3, 4, 5, 8}) {
    for (int depth : {CV_8U, CV_16U}) {
      const auto shifts = UniformShifts(steps);
      const Synthetic s = MakeFringes(shifts, depth, 2.0, 10 + steps);
      PhaseMaps fast, ref;
      ASSERT_TRUE(ComputeWrappedPhase(s.images, shifts, {}, &fast).ok());
      ComputeWrappedPhaseReference(s.images, shifts, &ref);
      double worst = 0, worst_mod = 0;
      for (int y = 0; y < s.phi.rows; ++y)
        for (int x = 0; x < s.phi.cols; ++x) {
          worst = std::max(worst, std::abs(WrapDiff(fast.phase.at<float>(y, x), ref.phase.at<float>(y, x))));
          worst_mod = std::max(worst_mod, (double)std::abs(fast.modulation.at<float>(y, x) - ref.modulation.at<float>(y, x)) /
                                              ref.modulation.at<float>(y, x));
        }
      EXPECT_LT(worst, 1e-5) << steps << " steps, depth " << depth;
      EXPECT_LT(worst_mod, 1e-5);
    }
  }
}

TEST(WrappedPhase, NoiseMatchesTheory) {
  // σ_φ = σ·sqrt(2/N)/I'' for N uniform steps.
  const auto shifts = UniformShifts(3);
  const double sigma = 3.0;
  const Synthetic s = MakeFringes(shifts, CV_32F, sigma, 5);
  PhaseMaps m;
  ASSERT_TRUE(ComputeWrappedPhase(s.images, shifts, {}, &m).ok());
  double sum2 = 0, expected2 = 0;
  for (int y = 0; y < s.phi.rows; ++y)
    for (int x = 0; x < s.phi.cols; ++x) {
      sum2 += std::pow(WrapDiff(m.phase.at<float>(y, x), s.phi.at<float>(y, x)), 2);
      expected2 += std::pow(sigma * std::sqrt(2.0 / 3.0) / s.b.at<float>(y, x), 2);
    }
  const double n = s.phi.total();
  // 16705 samples: the sample RMS is within ~1.1 % (1σ) of the truth; allow 5 %.
  EXPECT_NEAR(std::sqrt(sum2 / n) / std::sqrt(expected2 / n), 1.0, 0.05);
}

TEST(WrappedPhase, SaturationIsFlagged) {
  const auto shifts = UniformShifts(3);
  Synthetic s = MakeFringes(shifts, CV_8U, 0, 3);
  s.images[1].at<uint8_t>(4, 4) = 255;
  PhaseMaps m;
  ASSERT_TRUE(ComputeWrappedPhase(s.images, shifts, {}, &m).ok());
  EXPECT_EQ(m.valid.at<uint8_t>(4, 4), 0);
  EXPECT_EQ(m.valid.at<uint8_t>(4, 5), 255);
  // Thresholds: I'' ≥ 45 DN keeps only the rows where b = 40 + 0.1 y ≥ 45.
  PhaseOptions strict;
  strict.min_modulation = 45;
  ASSERT_TRUE(ComputeWrappedPhase(s.images, shifts, strict, &m).ok());
  EXPECT_EQ(m.valid.at<uint8_t>(20, 5), 0);
  EXPECT_EQ(m.valid.at<uint8_t>(60, 5), 255);
}

TEST(WrappedPhase, BadInputIsReported) {
  const auto shifts = UniformShifts(3);
  Synthetic s = MakeFringes(shifts, CV_8U, 0, 4);
  PhaseMaps m;
  auto two = s.images;
  two.pop_back();
  EXPECT_EQ(ComputeWrappedPhase(two, {0, 1}, {}, &m).code(), base::StatusCode::kBadInput);
  auto resized = s.images;
  cv::resize(resized[2], resized[2], cv::Size(100, 40));
  const auto st = ComputeWrappedPhase(resized, shifts, {}, &m);
  EXPECT_EQ(st.code(), base::StatusCode::kBadInput);
  EXPECT_NE(st.message().find("frame 2"), std::string::npos) << st.message();
  auto typed = s.images;
  typed[1].convertTo(typed[1], CV_16U);
  EXPECT_NE(ComputeWrappedPhase(typed, shifts, {}, &m).message().find("type"), std::string::npos);
  // The shifts come from sequence.json: content, not usage.
  EXPECT_EQ(ComputeWrappedPhase(s.images, {0, 0, 0}, {}, &m).code(), base::StatusCode::kBadInput);
}

}  // namespace
}  // namespace fringe::decode
