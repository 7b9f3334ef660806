#include <gtest/gtest.h>

#include <tuple>

#include <cmath>

#include "core/patterns/design.h"
#include "core/patterns/sequence.h"

namespace fringe::patterns {
namespace {

TEST(PatternSequence, RendersTheDocumentedFringeFormula) {
  auto s = PatternSequence::MultiFrequency(1024, 768, Direction::kVertical, {64, 1024}, 3);
  ASSERT_EQ(s.FrameCount(), 6);
  for (int k = 0; k < 3; ++k) {
    const cv::Mat img = s.Render(k, 8);
    ASSERT_EQ(img.type(), CV_8UC1);
    for (int u : {0, 17, 500, 1023}) {
      const double delta = 2 * M_PI * (k - 1) / 3.0;
      const double expected = 255.0 * (0.5 + 0.5 * std::cos(2 * M_PI * u / 64.0 + delta));
      EXPECT_NEAR(img.at<uint8_t>(300, u), expected, 0.5) << "k=" << k << " u=" << u;
      EXPECT_EQ(img.at<uint8_t>(0, u), img.at<uint8_t>(767, u));  // vertical fringes
    }
  }
  const cv::Mat img16 = s.Render(4, 16);
  EXPECT_EQ(img16.type(), CV_16UC1);
  EXPECT_NEAR(img16.at<uint16_t>(0, 256), 65535.0 * (0.5 + 0.5 * std::cos(2 * M_PI * 256 / 1024.0)), 0.5);
}

TEST(PatternSequence, HorizontalFringesVaryAlongRows) {
  PatternSequence s;
  s.AddPhaseShift(Direction::kHorizontal, 48, 4);
  const cv::Mat img = s.Render(0);
  EXPECT_EQ(img.at<uint8_t>(100, 0), img.at<uint8_t>(100, 1000));
  EXPECT_NE(img.at<uint8_t>(100, 0), img.at<uint8_t>(112, 0));
  EXPECT_NEAR(s.groups[0].Shift(0), -3 * M_PI / 4, 1e-12);
}

TEST(PatternSequence, GrayCodeWithInversesEncodesStripes) {
  PatternSequence s;
  s.AddGrayCodeForPitch(Direction::kVertical, 64);
  const PatternGroup& g = s.groups[0];
  EXPECT_EQ(g.bits, 5);  // 32 stripes of 32 px cover 1024 px
  EXPECT_EQ(g.FrameCount(), 10);
  for (int u : {0, 31, 32, 95, 511, 1023}) {
    unsigned gray = 0;
    for (int b = 0; b < g.bits; ++b) {
      const cv::Mat pos = s.Render(2 * b), neg = s.Render(2 * b + 1);
      EXPECT_EQ(pos.at<uint8_t>(0, u) + neg.at<uint8_t>(0, u), 255);
      gray = (gray << 1) | (pos.at<uint8_t>(0, u) > 127 ? 1u : 0u);
    }
    unsigned bin = gray;
    for (unsigned t = gray >> 1; t; t >>= 1) bin ^= t;
    EXPECT_EQ(static_cast<int>(bin), u / 32) << "u=" << u;
  }
}

TEST(PatternSequence, RgbPackedPutsStepsInChannels) {
  PatternSequence s;
  s.AddPhaseShift(Direction::kVertical, 32, 3);
  s.groups[0].rgb_packed = true;
  const cv::Mat rgb = s.RenderRgbPacked(0);
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.at<cv::Vec3b>(5, 9)[2], s.Render(0).at<uint8_t>(5, 9));  // R = I1
  EXPECT_EQ(rgb.at<cv::Vec3b>(5, 9)[1], s.Render(1).at<uint8_t>(5, 9));  // G = I2
  EXPECT_EQ(rgb.at<cv::Vec3b>(5, 9)[0], s.Render(2).at<uint8_t>(5, 9));  // B = I3
}

TEST(PatternSequence, VisibilityModulationKeepsTheMaximumAndEncodesTheRow) {
  PatternSequence s;
  s.AddPhaseShift(Direction::kVertical, 64, 3);
  PatternGroup& g = s.groups[0];
  g.visibility_period_px = 96;
  g.visibility_depth = 0.5;
  ASSERT_TRUE(s.Check(nullptr));
  EXPECT_FALSE(g.OneDimensional());
  for (double v : {0.0, 12.0, 24.0, 48.0, 60.0, 95.0}) {
    // Three steps: I' and I'' from the closed form, against the documented model.
    double i[3];
    for (int k = 0; k < 3; ++k) i[k] = s.Evaluate(k, 37.0, v);
    const double mean = (i[0] + i[1] + i[2]) / 3;
    const double mod = std::sqrt(3 * (i[0] - i[2]) * (i[0] - i[2]) + (2 * i[1] - i[0] - i[2]) * (2 * i[1] - i[0] - i[2])) / 3;
    const double tri = 1 - std::abs(2 * (v / 96 - std::floor(v / 96)) - 1);
    const double dip = 0.5 * tri * s.amplitude;
    EXPECT_NEAR(mean, s.offset + dip, 1e-12) << v;
    EXPECT_NEAR(mod, s.amplitude - dip, 1e-12) << v;
    EXPECT_NEAR(mean + mod, s.offset + s.amplitude, 1e-12) << v;  // the maximum stays constant
  }
  // Each γ = I''/I' value appears twice per period (rising and falling): a strip narrower than half
  // a period names the row.
  auto gamma = [&](double v) { return (s.amplitude - 0.5 * s.amplitude * (1 - std::abs(2 * (v / 96 - std::floor(v / 96)) - 1))) /
                                      (s.offset + 0.5 * s.amplitude * (1 - std::abs(2 * (v / 96 - std::floor(v / 96)) - 1))); };
  EXPECT_NEAR(gamma(24), gamma(72), 1e-12);
  EXPECT_GT(gamma(10), gamma(20));
  // The colour variant: the three steps, modulated alike, in R, G, B of one image.
  PatternSequence packed = s;
  packed.groups[0].rgb_packed = true;
  const cv::Mat rgb = packed.RenderRgbPacked(0);
  for (int row : {0, 24, 48}) {
    EXPECT_EQ(rgb.at<cv::Vec3b>(row, 37)[2], s.Render(0).at<uint8_t>(row, 37)) << row;
    EXPECT_EQ(rgb.at<cv::Vec3b>(row, 37)[1], s.Render(1).at<uint8_t>(row, 37)) << row;
    EXPECT_EQ(rgb.at<cv::Vec3b>(row, 37)[0], s.Render(2).at<uint8_t>(row, 37)) << row;
  }
  EXPECT_NE(s.Render(0).at<uint8_t>(0, 37), s.Render(0).at<uint8_t>(48, 37));  // the rows differ
  auto back = PatternSequence::FromJson(s.ToJson());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->groups[0].visibility_period_px, 96);
  EXPECT_EQ(back->groups[0].visibility_depth, 0.5);
  g.visibility_depth = 1.2;
  std::string why;
  EXPECT_FALSE(s.Check(&why));
  EXPECT_NE(why.find("visibility_depth"), std::string::npos) << why;
  g.visibility_depth = 0.5;
  g.visibility_period_px = 3;
  EXPECT_FALSE(s.Check(&why));
  EXPECT_NE(why.find("visibility_period_px"), std::string::npos) << why;
}

TEST(PatternSequence, JsonRoundTrip) {
  auto s = PatternSequence::MultiFrequency(1024, 768, Direction::kVertical, {64, 1024}, 3);
  s.AddGrayCodeForPitch(Direction::kHorizontal, 48);
  s.groups[0].shifts_rad = {-2.0, 0.0, 2.0};
  s.NameFiles("img_");
  auto back = PatternSequence::FromJson(s.ToJson());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->ToJson(), s.ToJson());
  EXPECT_EQ(back->groups[2].files.back(), "img_015.png");  // 6 fringe frames + 2 x 5 Gray bits
}

TEST(PatternSequence, JsonAcceptsPeriodsInsteadOfPitch) {
  auto s = PatternSequence::FromJson(R"({"projector":{"width":1920,"height":1080},
    "groups":[{"type":"phase_shift","direction":"vertical","periods":30,"steps":4,
               "files":["a.png","b.png","c.png","d.png"]}]})");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_DOUBLE_EQ(s->groups[0].pitch_px, 64.0);
}

TEST(PatternSequence, JsonErrorsNameTheField) {
  struct Case {
    const char* json;
    const char* expect;
  } cases[] = {
      {"{", "not valid JSON"},
      {R"({"groups":[]})", "projector"},
      {R"({"projector":{"width":10,"height":10},"groups":[{"type":"phase_shift","direction":"vertical","pitch_px":8}]})",
       "groups[0].steps"},
      {R"({"projector":{"width":10,"height":10},"groups":[{"type":"phase_shift","direction":"up","pitch_px":8,"steps":3}]})",
       "groups[0].direction"},
      {R"({"projector":{"width":10,"height":10},"groups":[{"type":"phase_shift","direction":"vertical","pitch_px":8,"steps":2}]})",
       "groups[0].steps: must be >= 3"},
      {R"({"projector":{"width":10,"height":10},"groups":[{"type":"phase_shift","direction":"vertical","pitch_px":8,"steps":3,"files":["a"]}]})",
       "groups[0].files"},
      {R"({"projector":{"width":10,"height":10},"groups":[{"type":"laser"}]})", "unknown type"},
      {R"({"projector":{"width":"wide","height":10},"groups":[]})", "projector.width"},
      // Periods of a denormal: an infinite pitch is named as such, not found "without contrast".
      {R"({"projector":{"width":1024,"height":768},"groups":[{"type":"phase_shift","direction":"vertical","periods":1e-320,"steps":3}]})",
       "pitch_px: must be more than 2 and at most 1e6 projector pixels, got inf"},
  };
  for (const auto& c : cases) {
    auto r = PatternSequence::FromJson(c.json);
    ASSERT_FALSE(r.ok()) << c.json;
    EXPECT_NE(r.status().message().find(c.expect), std::string::npos)
        << c.json << " -> " << r.status().message();
  }
}

}  // namespace
}  // namespace fringe::patterns

namespace fringe::patterns {
namespace {

TEST(PatternDesign, TextAndJsonFormsRoundTripAndBuildTheSequence) {
  auto d = PatternDesign::Parse("gray:steps=4:periods=32:dirs=vh");
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->cue, UnwrapCue::kGrayCode);
  EXPECT_EQ(d->ToString(), "gray:steps=4:periods=32:dirs=vh");
  EXPECT_EQ(*PatternDesign::Parse(d->ToString()), *d);
  EXPECT_EQ(*PatternDesign::Parse(d->ToJson()), *d);
  const PatternSequence s = d->MakeSequence(1024, 768);
  ASSERT_EQ(s.groups.size(), 4u);  // fringes + Gray code, per direction
  EXPECT_EQ(s.groups[0].steps, 4);
  EXPECT_DOUBLE_EQ(s.groups[0].pitch_px, 32.0);
  EXPECT_DOUBLE_EQ(s.groups[2].pitch_px, 768.0 / 32);
  EXPECT_EQ(s.groups[3].direction, Direction::kHorizontal);
  std::string why;
  EXPECT_TRUE(s.Check(&why)) << why;
  // Defaults: the studio's initial panel, what the presets use.
  auto plain = PatternDesign::Parse("cue");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->ToString(), "cue:steps=3:periods=16:dirs=v");
  const PatternSequence c = plain->MakeSequence(1024, 768);
  ASSERT_EQ(c.groups.size(), 2u);
  EXPECT_DOUBLE_EQ(c.groups[1].pitch_px, 1024.0);
  const PatternSequence t = PatternDesign::Parse("three:periods=25")->MakeSequence(1024, 768);
  ASSERT_EQ(t.groups.size(), 3u);
  EXPECT_DOUBLE_EQ(t.groups[1].pitch_px, 1024.0 / 5);
}

TEST(PatternDesign, BadDesignsNameTheField) {
  const std::pair<const char*, const char*> cases[] = {
      {"", "empty"},          {"grey", "kind"},          {"cue:steps=2", "steps"}, {"cue:steps=3x", "steps"},
      {"cue:periods=500", "periods"}, {"cue:dirs=", "dirs"}, {"cue:size=3", "unknown field"}, {"cue:steps", "key=value"},
      {"{\"kind\":\"gray\",\"steps\":[1]}", "steps"}, {"{\"kind\":", "JSON"},
  };
  for (const auto& [text, field] : cases) {
    auto d = PatternDesign::Parse(text);
    ASSERT_FALSE(d.ok()) << text;
    EXPECT_NE(d.status().message().find(field), std::string::npos) << text << ": " << d.status().message();
  }
  EXPECT_FALSE(PatternDesign::Parse("cue:dirs=v")->ToString().empty());
}

}  // namespace
}  // namespace fringe::patterns

namespace fringe::patterns {
namespace {

// The one-set designs build valid sequences for any projector and period count: their reference
// lines have distinct phases and their markers lie on the projector.
TEST(PatternDesign, OneSetDesignsCarryTheirReferences) {
  for (const char* kind : {"single", "markers", "jump", "lines"}) {
    for (int periods : {8, 16, 25, 64}) {
      for (auto [w, h] : {std::pair{1024, 768}, std::pair{1920, 1080}, std::pair{800, 600}}) {
        auto d = PatternDesign::Parse(std::string(kind) + ":periods=" + std::to_string(periods) + ":dirs=vh");
        ASSERT_TRUE(d.ok()) << d.status().ToString();
        const PatternSequence s = d->MakeSequence(w, h);
        std::string why;
        EXPECT_TRUE(s.Check(&why)) << kind << " " << periods << " " << w << ": " << why;
        const std::string k = kind;
        EXPECT_EQ(s.FrameCount(), k == "lines" ? 8 : 6) << kind;
        EXPECT_EQ(s.groups[0].HasMarkers(), k == "markers");
        EXPECT_EQ(s.groups[0].HasJumps(), k == "jump");
        if (k == "jump") {
          EXPECT_EQ(s.groups[0].jump_positions_px.size(), 3u);
        }
      }
    }
  }
  // Gray code alone: 1-pixel stripes with inverses, as many bits as each direction needs.
  for (auto [w, h, frames] : {std::tuple{1024, 768, 40}, std::tuple{1920, 1080, 44}, std::tuple{800, 600, 40}}) {
    auto g = PatternDesign::Parse("graycode:dirs=vh");
    ASSERT_TRUE(g.ok()) << g.status().ToString();
    const PatternSequence s = g->MakeSequence(w, h);
    std::string why;
    EXPECT_TRUE(s.Check(&why)) << why;
    EXPECT_EQ(s.FrameCount(), frames) << w;
    ASSERT_EQ(s.groups.size(), 2u);
    for (const auto& grp : s.groups) {
      EXPECT_EQ(grp.type, GroupType::kGrayCode);
      EXPECT_TRUE(grp.inverse);
      EXPECT_EQ(grp.stripe_px, 1.0);
    }
  }
  // A marker leaves the fringe's maximum and lowers its contrast (the texture hides it).
  auto d = PatternDesign::Parse("markers");
  const PatternSequence s = d->MakeSequence(1024, 768);
  const Marker& m = s.groups[0].markers[0];
  double lo = 1, hi = 0;
  for (int k = 0; k < 3; ++k) {
    const double v = s.Evaluate(k, m.u, m.v);
    lo = std::min(lo, v), hi = std::max(hi, v);
  }
  EXPECT_GE(lo, s.offset - s.amplitude + 2 * s.groups[0].marker_delta - 1e-9);
  EXPECT_EQ(s.Render(0).at<uint8_t>(static_cast<int>(m.v), static_cast<int>(m.u)),
            static_cast<uint8_t>(std::lround(255 * s.Evaluate(0, m.u, m.v))));
}

}  // namespace
}  // namespace fringe::patterns
