// Gray code decoded per pixel with confidence and as an MRF (graycode.h), the inverse projector
// map and camera–camera disparity (inverse_map.h), and the degradation study of Tardif & Roy
// (graycode_study.h) on the virtual scanner.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "core/decode/decoder.h"
#include "core/decode/graycode.h"
#include "core/decode/inverse_map.h"
#include "core/patterns/sequence.h"
#include "core/pipeline/graycode_study.h"
#include "core/sim/presets.h"

namespace fringe::decode {
namespace {

// Frames of a T-bit Gray code with inverses over a `size` image whose column x sees projector
// stripe index(x, y) (−1: no projector light), with `high`/`low` the lit/unlit levels.
template <typename Index>
std::vector<cv::Mat> GrayFrames(cv::Size size, int bits, Index index, float high = 200, float low = 20) {
  std::vector<cv::Mat> f;
  for (int b = 0; b < bits; ++b) {
    const int t = bits - 1 - b;
    cv::Mat on(size, CV_8U), off(size, CV_8U);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        const int s = index(x, y);
        const bool bit = s >= 0 && ((GrayFromIndex(static_cast<uint32_t>(s)) >> t) & 1u);
        on.at<uint8_t>(y, x) = static_cast<uint8_t>(s < 0 ? 10 : bit ? high : low);
        off.at<uint8_t>(y, x) = static_cast<uint8_t>(s < 0 ? 10 : bit ? low : high);
      }
    f.push_back(on);
    f.push_back(off);
  }
  return f;
}

TEST(GrayCode, GrayCodeRoundTrips) {
  for (uint32_t i = 0; i < 4096; ++i) {
    EXPECT_EQ(IndexFromGray(GrayFromIndex(i)), i);
    EXPECT_EQ(__builtin_popcount(GrayFromIndex(i) ^ GrayFromIndex(i + 1)), 1);  // one bit per step
  }
}

TEST(GrayCode, ConfidenceModelsFollowTheSpec) {
  // One pixel, 4 bits, bit 0 (the finest, last frame pair) made ambiguous: |d| = 0.05·δ.
  const cv::Size size(1, 1);
  std::vector<cv::Mat> f = GrayFrames(size, 4, [](int, int) { return 5; });  // Gray 0111
  // δ = 200 − 20 = 180; d_0 from the last pair: set them 9 DN apart (0.05 δ) with bit 0 read as 1.
  f[6].at<uint8_t>(0, 0) = 115;
  f[7].at<uint8_t>(0, 0) = 106;
  GrayCodeOptions o;
  o.k_c = 0.1;
  o.k_r = 15;
  o.rho = 1;
  o.margin = 1;
  o.labeling = GrayLabeling::kM2;
  GrayBits g;
  ASSERT_TRUE(DecodeGrayBits(f, 4, true, {}, {}, 16, o, 255, &g).ok());
  EXPECT_FLOAT_EQ(g.contrast.at<float>(0, 0), 180.f);
  EXPECT_EQ(g.code.at<int>(0, 0), static_cast<int>(GrayFromIndex(5)));
  EXPECT_EQ(g.unknown.at<int>(0, 0), 1);  // bit 0 only
  EXPECT_EQ(g.confident_bits.at<uint8_t>(0, 0), 3);
  // M2: H = (|d| + K_c δ)/(2 K_c δ) = (9 + 18)/36 = 0.75; confident bits 1.
  EXPECT_NEAR(g.h[0].at<float>(0, 0), 0.75f, 1e-6);
  EXPECT_FLOAT_EQ(g.h[1].at<float>(0, 0), 1.f);
  EXPECT_EQ(g.required_bits, 3);  // T − max(log2(1/ρ), 0) − ε = 4 − 0 − 1
  EXPECT_EQ(g.sites.at<uint8_t>(0, 0), 255);
  // The validity rule: with ε = 0 all 4 bits are needed, so the pixel no longer takes part, and
  // as it is the only one the decode explains why.
  o.margin = 0;
  const base::Status s = DecodeGrayBits(f, 4, true, {}, {}, 16, o, 255, &g);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("rho = 1"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("needs 4 of the 4 bits"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("best has 3"), std::string::npos) << s.message();
  // ρ = 0.5 (two projector stripes per camera pixel): the finest bit cannot be resolved, so 3
  // confident bits are enough even with ε = 0.
  o.rho = 0.5;
  ASSERT_TRUE(DecodeGrayBits(f, 4, true, {}, {}, 16, o, 255, &g).ok());
  EXPECT_EQ(g.required_bits, 3);
  // M1: the same bit is simply unknown (no probabilities kept).
  o.labeling = GrayLabeling::kM1;
  ASSERT_TRUE(DecodeGrayBits(f, 4, true, {}, {}, 16, o, 255, &g).ok());
  EXPECT_TRUE(g.h.empty());
  EXPECT_EQ(g.unknown.at<int>(0, 0), 1);
}

// A ramp of stripes (1.0 camera px per stripe along x) whose bit 3 is unreadable at half the
// pixels of a band of columns: the MRF fills it from the neighbours, the raw decode reads noise
// (a wrong bit 3 moves the stripe by up to 15).
struct Ramp {
  cv::Size size{120, 40};
  int bits = 7;
  std::vector<cv::Mat> frames;
  Ramp() {
    frames = GrayFrames(size, bits, [](int x, int) { return x; });
    cv::RNG rng(3);
    const int b = bits - 1 - 3;  // the frame pair of bit 3
    for (int y = 0; y < size.height; ++y)
      for (int x = 40; x < 80; ++x) {
        if (rng.uniform(0, 2) == 0) continue;
        frames[2 * b].at<uint8_t>(y, x) = static_cast<uint8_t>(110 + rng.uniform(-3, 4));
        frames[2 * b + 1].at<uint8_t>(y, x) = static_cast<uint8_t>(110 + rng.uniform(-3, 4));
      }
  }
};

double MeanError(const cv::Mat& position) {
  double sum = 0;
  long n = 0;
  for (int y = 0; y < position.rows; ++y)
    for (int x = 0; x < position.cols; ++x)
      if (position.at<int>(y, x) >= 0) sum += std::abs(position.at<int>(y, x) - x), ++n;
  return n ? sum / n : 1e9;
}

TEST(GrayCode, MrfFillsUnknownFineBitsAndMatchesTheRawDecodeAtXiZero) {
  Ramp r;
  GrayCodeOptions o;
  o.rho = 1;
  o.labeling = GrayLabeling::kM2;
  GrayBits g;
  ASSERT_TRUE(DecodeGrayBits(r.frames, r.bits, true, {}, {}, 128, o, 255, &g).ok());
  EXPECT_EQ(g.site_count, r.size.area());  // one unknown bit each, within ε = 1
  cv::Mat p, q, m1, m2, m2_zero, m2_large;
  GrayLabelReport rep;
  o.labeling = GrayLabeling::kRaw;
  ASSERT_TRUE(LabelGrayCode(g, o, &p, &rep).ok());
  o.labeling = GrayLabeling::kFiltered;
  ASSERT_TRUE(LabelGrayCode(g, o, &q, &rep).ok());
  o.labeling = GrayLabeling::kM1;
  ASSERT_TRUE(LabelGrayCode(g, o, &m1, &rep).ok());
  EXPECT_GE(rep.icm_iterations, 1);
  EXPECT_LE(rep.energy, rep.initial_energy);
  for (size_t k = 1; k < rep.energy_per_iteration.size(); ++k)  // ICM never raises the energy
    EXPECT_LE(rep.energy_per_iteration[k], rep.energy_per_iteration[k - 1] + 1e-9);
  o.labeling = GrayLabeling::kM2;
  ASSERT_TRUE(LabelGrayCode(g, o, &m2, &rep).ok());
  o.xi = 0;
  ASSERT_TRUE(LabelGrayCode(g, o, &m2_zero, &rep).ok());
  o.xi = 1e4;
  ASSERT_TRUE(LabelGrayCode(g, o, &m2_large, &rep).ok());
  // The raw decode is far off where it guessed bit 3; the MRF is exact.
  EXPECT_GT(MeanError(p), 0.5) << MeanError(p);
  EXPECT_LT(MeanError(q), MeanError(p) + 1.0) << MeanError(q);
  EXPECT_LT(MeanError(m1), 0.02) << MeanError(m1);
  EXPECT_LT(MeanError(m2), 0.02) << MeanError(m2);
  EXPECT_EQ(cv::countNonZero(m2_zero != p), 0);  // M2 at ξ = 0 is P
  // And at large ξ, M1 (but where the smoothness ties, which M2's evidence breaks).
  EXPECT_LE(cv::countNonZero(m2_large != m1), 0.01 * r.size.area()) << MeanError(m2_large);
  // Every label is compatible: the confident bits of C are kept.
  for (int y = 0; y < r.size.height; ++y)
    for (int x = 0; x < r.size.width; ++x) {
      const uint32_t c = static_cast<uint32_t>(g.code.at<int>(y, x)), u = static_cast<uint32_t>(g.unknown.at<int>(y, x));
      EXPECT_EQ(GrayFromIndex(static_cast<uint32_t>(m1.at<int>(y, x))) & ~u, c & ~u);
    }
  // Deterministic for a seed.
  cv::Mat again;
  o.labeling = GrayLabeling::kM1;
  o.xi = 0.4;
  ASSERT_TRUE(LabelGrayCode(g, o, &again, &rep).ok());
  EXPECT_EQ(cv::countNonZero(again != m1), 0);
}

TEST(GrayCode, UncertainPixelsAreLeftUnmatchedAndCounted) {
  // A shadow (no contrast) over a quarter of the image: those pixels are not sites, never labelled.
  const cv::Size size(64, 32);
  auto f = GrayFrames(size, 6, [](int x, int y) { return x < 16 && y < 16 ? -1 : x; });
  GrayCodeOptions o;
  o.rho = 1;
  GrayBits g;
  ASSERT_TRUE(DecodeGrayBits(f, 6, true, {}, {}, 64, o, 255, &g).ok());
  EXPECT_EQ(g.lit, size.area() - 256);
  EXPECT_EQ(g.site_count, size.area() - 256);
  cv::Mat pos;
  GrayLabelReport rep;
  ASSERT_TRUE(LabelGrayCode(g, o, &pos, &rep).ok());
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) ASSERT_EQ(pos.at<int>(y, x), -1);
  EXPECT_EQ(cv::countNonZero(pos < 0), 256);
  // Through the decoder: the summary counts them.
  patterns::PatternSequence seq;
  seq.projector_width = 64;
  seq.projector_height = 32;
  seq.AddGrayCode(patterns::Direction::kVertical, 1, true);
  seq.NameFiles();
  DecodeResult r;
  ASSERT_TRUE(DecodeSequence(seq, f, {}, &r).ok());
  EXPECT_EQ(r.vertical.gray.unmatched, 256);
  EXPECT_EQ(r.vertical.gray.sites, size.area() - 256);
  EXPECT_FLOAT_EQ(r.vertical.coordinate.at<float>(20, 40), 40.f);
  EXPECT_TRUE(std::isnan(r.vertical.coordinate.at<float>(3, 3)));
  // All pixels uncertain: explained, not guessed.
  auto dark = GrayFrames(size, 6, [](int, int) { return -1; });
  const base::Status s = DecodeGrayBits(dark, 6, true, {}, {}, 64, o, 255, &g);
  EXPECT_EQ(s.code(), base::StatusCode::kNoSignal);
  EXPECT_NE(s.message().find("no pixel has a contrast"), std::string::npos) << s.message();
}

TEST(GrayCode, BadInputIsNamed) {
  const cv::Size size(64, 32);
  auto f = GrayFrames(size, 6, [](int x, int) { return x; });
  GrayCodeOptions o;
  GrayBits g;
  // A missing inverse pattern.
  std::vector<cv::Mat> missing(f.begin(), f.end() - 1);
  base::Status s = DecodeGrayBits(missing, 6, true, {}, {}, 64, o, 255, &g);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("each followed by its inverse"), std::string::npos) << s.message();
  // In sequence.json: the files list is one short.
  patterns::PatternSequence seq;
  seq.projector_width = 64;
  seq.projector_height = 32;
  seq.AddGrayCode(patterns::Direction::kVertical, 1, true);
  seq.NameFiles();
  seq.groups[0].files.pop_back();
  std::string why;
  EXPECT_FALSE(seq.Check(&why));
  EXPECT_NE(why.find("an inverse pattern is missing"), std::string::npos) << why;
  // More bits than the projector needs: 7 bits for 64 columns.
  auto seven = GrayFrames(size, 7, [](int x, int) { return x; });
  s = DecodeGrayBits(seven, 7, true, {}, {}, 64, o, 255, &g);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("more bits than the projector needs"), std::string::npos) << s.message();
  patterns::PatternSequence too_many = seq;
  too_many.groups[0].bits = 7;
  too_many.groups[0].files.clear();
  EXPECT_FALSE(too_many.Check(&why));
  EXPECT_NE(why.find("need only 6 bits"), std::string::npos) << why;
  // Frames of different exposure: one bit frame 40 % brighter.
  std::vector<cv::Mat> bright;
  for (const cv::Mat& m : f) bright.push_back(m.clone());
  bright[4].convertTo(bright[4], CV_8U, 1.4);
  s = DecodeGrayBits(bright, 6, true, {}, {}, 64, o, 255, &g);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("frames 4 and 5"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("different exposure"), std::string::npos) << s.message();
  // Without inverses: a bit frame brighter than the white frame.
  std::vector<cv::Mat> bits_only;
  for (int b = 0; b < 6; ++b) bits_only.push_back(f[2 * b].clone());
  const cv::Mat white(size, CV_8U, cv::Scalar(200)), black(size, CV_8U, cv::Scalar(20));
  s = DecodeGrayBits(bits_only, 6, false, white, black, 64, o, 255, &g);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(IndexFromGray(static_cast<uint32_t>(g.code.at<int>(5, 33))), 33u);
  bits_only[2] = bits_only[2] * 1.4;  // its lit stripes clip at 255, far above the white's 200
  s = DecodeGrayBits(bits_only, 6, false, white, black, 64, o, 255, &g);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("frame 2"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("exposure"), std::string::npos) << s.message();
  // No inverses and no white/black.
  s = DecodeGrayBits(bits_only, 6, false, {}, {}, 64, o, 255, &g);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  // Options out of range.
  o.k_c = 1.5;
  s = DecodeGrayBits(f, 6, true, {}, {}, 64, o, 255, &g);
  EXPECT_EQ(s.code(), base::StatusCode::kInvalidArgument);
}

TEST(GrayCode, StripeEdgesRefineTheCoordinate) {
  // 4 camera pixels per stripe, edges blurred linearly: the refined coordinate follows the ramp.
  const cv::Size size(200, 8);
  const int bits = 6;
  std::vector<cv::Mat> f;
  auto level = [](double u, int t, bool inverse) {
    // The bit's value at projector coordinate u, averaged over a camera pixel (4 per stripe).
    double sum = 0;
    for (int k = 0; k < 16; ++k) {
      const double uu = u + (k + 0.5) / 16 * 0.25 - 0.125;
      const long s = static_cast<long>(std::floor(uu + 0.5));
      const bool on = s >= 0 && ((GrayFromIndex(static_cast<uint32_t>(s)) >> t) & 1u);
      sum += (on != inverse) ? 200 : 20;
    }
    return sum / 16;
  };
  for (int b = 0; b < bits; ++b) {
    for (bool inverse : {false, true}) {
      cv::Mat m(size, CV_32F);
      for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) m.at<float>(y, x) = static_cast<float>(level(0.25 * x + 2.1, bits - 1 - b, inverse));
      f.push_back(m);
    }
  }
  GrayCodeOptions o;
  o.rho = 4;
  GrayBits g;
  ASSERT_TRUE(DecodeGrayBits(f, bits, true, {}, {}, 64, o, 255, &g).ok());
  cv::Mat pos, coord;
  GrayLabelReport rep;
  ASSERT_TRUE(LabelGrayCode(g, o, &pos, &rep).ok());
  long refined = 0;
  RefineStripeEdges(g, pos, 1.0, true, &coord, &refined);
  EXPECT_GT(refined, 0.9 * size.area());
  double centre_err = 0, refined_err = 0;
  long n = 0;
  for (int y = 0; y < size.height; ++y)
    for (int x = 8; x < size.width - 8; ++x) {
      const double truth = 0.25 * x + 2.1;
      centre_err += std::abs(pos.at<int>(y, x) - truth);
      refined_err += std::abs(coord.at<float>(y, x) - truth);
      ++n;
    }
  centre_err /= n;
  refined_err /= n;
  EXPECT_NEAR(centre_err, 0.25, 0.05);  // uniform within ±½ stripe
  EXPECT_LT(refined_err, 0.03) << refined_err;
}

TEST(InverseMap, HomographyQuadsInvertASmoothMapAndSkipDiscontinuities) {
  // Camera pixel (x, y) sees projector (1.7 x + 0.2 y + 3, 0.1 x + 1.9 y + 5) (ρ ≈ 0.55), with a
  // jump of 40 projector columns at x = 60.
  const cv::Size cam(100, 80), proj(256, 200);
  cv::Mat u(cam, CV_32F), v(cam, CV_32F);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      u.at<float>(y, x) = static_cast<float>(1.7 * x + 0.2 * y + 3 + (x >= 60 ? 40 : 0));
      v.at<float>(y, x) = static_cast<float>(0.1 * x + 1.9 * y + 5);
    }
  cv::Mat inverse;
  InverseMapReport rep;
  ASSERT_TRUE(InverseProjectorMap(u, v, proj, {}, &inverse, &rep).ok());
  EXPECT_EQ(rep.discontinuous, cam.height - 1);  // the column of quads across the jump
  EXPECT_EQ(rep.degenerate, 0);
  EXPECT_GT(rep.filled, 10000);
  // Wherever filled, the inverse maps back exactly (the map is affine, so the homography is).
  double worst = 0;
  long gap = 0;
  for (int py = 0; py < proj.height; ++py)
    for (int px = 0; px < proj.width; ++px) {
      const cv::Vec2f c = inverse.at<cv::Vec2f>(py, px);
      if (!std::isfinite(c[0])) continue;
      const double x = c[0], y = c[1];
      const double pu = 1.7 * x + 0.2 * y + 3 + (x >= 60 ? 40 : 0), pv = 0.1 * x + 1.9 * y + 5;
      worst = std::max(worst, std::hypot(pu - px, pv - py));
      gap += x > 59 && x < 60;
    }
  EXPECT_LT(worst, 1e-3);
  EXPECT_EQ(gap, 0);  // nothing interpolated across the discontinuity
  // Matching a second camera shifted by 7.5 px: every match is 7.5 px away, the round trip holds.
  cv::Mat u2(cam, CV_32F), v2(cam, CV_32F);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const double xs = x + 7.5;
      u2.at<float>(y, x) = static_cast<float>(1.7 * xs + 0.2 * y + 3);
      v2.at<float>(y, x) = static_cast<float>(0.1 * xs + 1.9 * y + 5);
    }
  cv::Mat inv2, match, disparity;
  ASSERT_TRUE(InverseProjectorMap(u2, v2, proj, {}, &inv2, &rep).ok());
  cv::Mat u0 = u.clone();
  for (int y = 0; y < cam.height; ++y)
    for (int x = 60; x < cam.width; ++x) u0.at<float>(y, x) = NAN;  // camera 0: the left part only
  MatchReport mr;
  ASSERT_TRUE(MatchThroughProjector(u0, v, inv2, u2, v2, 1.0, &match, &mr).ok());
  EXPECT_GT(mr.matched, 0.8 * mr.candidates);
  ASSERT_TRUE(AverageDisparity({match, match}, {1.0, 2.0}, 2.0, &disparity).ok());
  double err = 0;
  long n = 0;
  for (int y = 2; y + 2 < cam.height; ++y)
    for (int x = 10; x < 58; ++x) {  // inside camera 2's view by 2 px
      const float d = disparity.at<float>(y, x);
      if (!std::isfinite(d)) continue;
      // camera 1 (b = 1) rescaled ×2 and camera "2" (the same match, b = 2) ×1: mean 1.5 × 7.5.
      err = std::max(err, std::abs(d - 1.5 * 7.5));
      ++n;
    }
  EXPECT_GT(n, 0.9 * 48 * (cam.height - 4));
  EXPECT_LT(err, 1e-3);
}

// The study on a crop of the §7 scene: the source's findings.
TEST(GrayCodeStudy, ReproducesTheSourcesFindings) {
  pipeline::GrayStudyOptions o;
  o.width = 320;
  o.height = 256;
  o.cameras = 3;
  o.contrast_reductions = {0, 30, 50};
  o.xis = {0, 0.4, 4, 1000};
  o.xi_contrast_reduction = 50;
  pipeline::GrayStudy study;
  ASSERT_TRUE(pipeline::RunGrayCodeStudy(o, &study).ok());
  std::map<std::pair<double, std::string>, pipeline::GrayStudyRow> at;
  for (const auto& r : study.rows) at[{r.contrast_reduction, r.method}] = r;
  auto row = [&](double k, const char* m) { return at[{k, std::string(m)}]; };
  ASSERT_EQ(at.size(), 12u);
  EXPECT_NEAR(study.rho, 1.0, 0.1);
  double previous_gap = 0;
  for (double k : {30.0, 50.0}) {
    const auto p = row(k, "P"), q = row(k, "Q"), m1 = row(k, "M1"), m2 = row(k, "M2");
    for (const auto* m : {&m1, &m2}) {
      for (const auto* b : {&p, &q}) {
        EXPECT_LT(m->code_error_px, b->code_error_px) << k << " " << m->method << " vs " << b->method;
        EXPECT_LT(m->disparity_error_px, b->disparity_error_px) << k << " " << m->method << " vs " << b->method;
        EXPECT_GT(m->recovered_pixels, b->recovered_pixels) << k << " " << m->method << " vs " << b->method;
      }
    }
    EXPECT_NEAR(m1.code_error_px, m2.code_error_px, 0.02 * m1.code_error_px);  // M1 ≈ M2
    const double gap = p.code_error_px - m1.code_error_px;
    EXPECT_GT(gap, previous_gap) << k;  // the gap grows with K
    previous_gap = gap;
  }
  // Q spreads codes across the depth edge into wrong matches: at low K its disparities are worse
  // than even P's.
  for (double k : {0.0, 30.0}) EXPECT_GT(row(k, "Q").disparity_error_px, row(k, "P").disparity_error_px) << k;
  // A clean capture: the codes are right to the stripe (≈ 0.38 px from the exact coordinate).
  EXPECT_LT(row(0, "M1").code_error_px, 0.45);
  std::map<std::pair<double, std::string>, double> xi;
  for (const auto& r : study.xi_rows) xi[{r.xi, r.method}] = r.code_error_px;
  auto X = [&](double v, const char* m) { return xi[{v, std::string(m)}]; };
  EXPECT_DOUBLE_EQ(X(0.4, "M1"), X(4, "M1"));  // M1 is flat in ξ
  EXPECT_DOUBLE_EQ(X(4, "M1"), X(1000, "M1"));
  EXPECT_DOUBLE_EQ(X(0, "M2"), row(50, "P").code_error_px);  // M2(ξ = 0) = P
  EXPECT_NEAR(X(1000, "M2"), X(1000, "M1"), 1e-3);            // M2(large ξ) = M1
  EXPECT_GT(X(0.4, "M2"), X(1000, "M2") - 1e-9);
}

TEST(GrayCodeStudy, TwoProjectorPixelsPerCameraPixel) {
  // ρ ≈ 0.5: the finest bit mixes two projector pixels in many camera pixels.
  auto sc = sim::PlanesGrayCamera(0, 0, cv::Size(240, 200), 0.5);
  ASSERT_TRUE(sc.ok());
  sc->render.noise_sigma = 3;
  sim::VirtualRig rig(sc->rig, sc->scene, sc->render);
  std::vector<cv::Mat> frames;
  ASSERT_TRUE(rig.RenderSequence(sc->sequence, &frames).ok());
  const sim::GroundTruth truth = rig.Truth();
  const std::vector<cv::Mat> x(frames.begin(), frames.begin() + 20);
  GrayCodeOptions o;
  o.labeling = GrayLabeling::kM1;
  o.refine_edges = false;
  GrayBits g;
  ASSERT_TRUE(DecodeGrayBits(x, 10, true, {}, {}, 1024, o, 255, &g).ok());
  EXPECT_TRUE(g.rho_estimated);
  EXPECT_NEAR(g.rho, 0.5, 0.05);
  EXPECT_EQ(g.required_bits, 8);  // T − log2(2) − ε
  cv::Mat raw, mrf;
  GrayLabelReport rep;
  ASSERT_TRUE(LabelGrayCode(g, o, &mrf, &rep).ok());
  o.labeling = GrayLabeling::kRaw;
  ASSERT_TRUE(LabelGrayCode(g, o, &raw, &rep).ok());
  double e_mrf = 0, e_lost = 0;
  long n = 0, lost = 0;
  for (int yy = 0; yy < raw.rows; ++yy)
    for (int xx = 0; xx < raw.cols; ++xx) {
      if (raw.at<int>(yy, xx) < 0 || mrf.at<int>(yy, xx) < 0 || !truth.mask.at<uint8_t>(yy, xx)) continue;
      const double e = std::abs(mrf.at<int>(yy, xx) - truth.projector.at<cv::Vec2f>(yy, xx)[0]);
      e_mrf += e;
      ++n;
      if (g.unknown.at<int>(yy, xx) & 1) e_lost += e, ++lost;  // the last bit is not there to read
    }
  ASSERT_GT(n, 0.8 * raw.total());
  // Many pixels have lost the last bit (an exact-code decode would drop them); the MRF keeps them
  // within a projector pixel, as it does every pixel.
  EXPECT_GT(lost, 0.1 * n) << lost << " of " << n;
  EXPECT_LT(e_mrf / n, 1.0);
  EXPECT_LT(e_lost / lost, 1.0);
}

}  // namespace
}  // namespace fringe::decode
