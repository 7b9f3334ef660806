// Absolute phase from one fringe set: markers on the γ map along epipolar curves, reference
// lines, phase-jump lines, and the choice of method from sequence.json (phase_shifting.md §3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/decode/absolute_phase.h"
#include "core/decode/decoder.h"
#include "core/sim/presets.h"
#include "core/sim/renderer.h"

namespace fringe::decode {
namespace {

using base::Status;

struct Rendered {
  sim::Scenario scenario;
  std::vector<cv::Mat> frames;
  sim::GroundTruth truth;
};

// Renders once per preset (the tests share the full-size captures).
const Rendered& Render(const std::string& preset) {
  static std::map<std::string, Rendered> cache;
  if (auto it = cache.find(preset); it != cache.end()) return it->second;
  Rendered& r = cache[preset];
  auto sc = sim::MakePreset(preset);
  EXPECT_TRUE(sc.ok()) << sc.status().ToString();
  r.scenario = *sc;
  sim::VirtualRig rig(sc->rig, sc->scene, sc->render);
  EXPECT_TRUE(rig.RenderSequence(sc->sequence, &r.frames).ok());
  r.truth = rig.Truth();
  return r;
}

// Fraction of truth pixels whose decoded u is within `tol` projector pixels, and of those decoded,
// the fraction more than half a fringe off (a wrong fringe order).
struct Accuracy {
  int truth = 0, decoded = 0, close = 0, wrong_order = 0;
};

Accuracy Check(const DecodeResult& d, const sim::GroundTruth& t, double pitch, double tol = 0.5) {
  Accuracy a;
  for (int y = 0; y < t.mask.rows; ++y)
    for (int x = 0; x < t.mask.cols; ++x) {
      if (!t.mask.at<uint8_t>(y, x)) continue;
      ++a.truth;
      const float u = d.vertical.coordinate.at<float>(y, x);
      if (!d.mask.at<uint8_t>(y, x) || !std::isfinite(u)) continue;
      ++a.decoded;
      const double e = std::abs(u - t.projector.at<cv::Vec2f>(y, x)[0]);
      a.close += e <= tol;
      a.wrong_order += e > 0.5 * pitch;
    }
  return a;
}

TEST(AbsolutePhase, MarkersAreFoundWhereTheProjectorPutThem) {
  const Rendered& r = Render("step-markers");
  DecodeOptions opt;
  opt.rig = r.scenario.rig;
  DecodeResult d;
  ASSERT_TRUE(DecodeSequence(r.scenario.sequence, r.frames, opt, &d).ok());
  EXPECT_EQ(d.vertical.unwrap, UnwrapMethod::kQualityGuided);
  EXPECT_EQ(d.vertical.absolute_method, AbsoluteMethod::kMarkers);
  const auto& markers = r.scenario.sequence.groups[0].markers;
  ASSERT_EQ(d.vertical.report.references.size(), markers.size());
  int found = 0;
  for (size_t i = 0; i < markers.size(); ++i) {
    const ReferenceHit& h = d.vertical.report.references[i];
    if (!h.found) continue;
    ++found;
    // The truth at the found pixel: the projector pixel the camera sees there.
    const cv::Vec2f uv = r.truth.projector.at<cv::Vec2f>(cvRound(h.pixel.y), cvRound(h.pixel.x));
    EXPECT_NEAR(uv[0], markers[i].u, 1.5) << h.what;
    EXPECT_NEAR(uv[1], markers[i].v, 1.5) << h.what;
  }
  EXPECT_GE(found, 12);  // the 20 cover the projector; the camera sees most of it
  // The texture I' + I'' hides them (the maximum of the fringe is unchanged), γ does not.
  for (const auto& h : d.vertical.report.references) {
    if (!h.found) continue;
    const cv::Point c(cvRound(h.pixel.x), cvRound(h.pixel.y)), off = c + cv::Point(0, 30);
    EXPECT_NEAR(d.texture.at<float>(c), d.texture.at<float>(off), 4.0) << h.what;  // σ ≈ 1 DN each
    EXPECT_LT(d.gamma.at<float>(c), 0.8 * d.gamma.at<float>(off)) << h.what;
  }
  const Accuracy a = Check(d, r.truth, 64);
  EXPECT_EQ(a.wrong_order, 0);
  EXPECT_GE(a.close, 0.99 * a.truth);
}

// The stripe markers (short 1 x 20, long 5 x 60) are found like the crosshairs.
TEST(AbsolutePhase, ShortAndLongMarkersAreFoundToo) {
  auto sc = sim::MakePreset("step-markers");
  ASSERT_TRUE(sc.ok());
  auto& markers = sc->sequence.groups[0].markers;
  for (size_t i = 0; i < markers.size(); ++i)
    markers[i].shape = i % 2 ? patterns::MarkerShape::kLong : patterns::MarkerShape::kShort;
  sim::VirtualRig rig(sc->rig, sc->scene, sc->render);
  std::vector<cv::Mat> frames;
  ASSERT_TRUE(rig.RenderSequence(sc->sequence, &frames).ok());
  const sim::GroundTruth truth = rig.Truth();
  DecodeOptions opt;
  opt.rig = sc->rig;
  DecodeResult d;
  ASSERT_TRUE(DecodeSequence(sc->sequence, frames, opt, &d).ok());
  int found[2] = {0, 0};
  for (size_t i = 0; i < markers.size(); ++i) {
    const ReferenceHit& h = d.vertical.report.references[i];
    if (!h.found) continue;
    ++found[i % 2];
    const cv::Vec2f uv = truth.projector.at<cv::Vec2f>(cvRound(h.pixel.y), cvRound(h.pixel.x));
    EXPECT_NEAR(uv[0], markers[i].u, 1.5) << h.what;
    EXPECT_NEAR(uv[1], markers[i].v, 1.5) << h.what;
  }
  EXPECT_GE(found[0], 5);  // short ones (10 in the projector, most in view)
  EXPECT_GE(found[1], 5);  // long ones
  EXPECT_EQ(Check(d, truth, 64).wrong_order, 0);
}

TEST(AbsolutePhase, ReferenceLinesAndPhaseJumpsGiveEachRegionItsOrder) {
  for (const char* preset : {"step-centerline", "step-phase-jump"}) {
    SCOPED_TRACE(preset);
    const Rendered& r = Render(preset);
    DecodeResult d;
    ASSERT_TRUE(DecodeSequence(r.scenario.sequence, r.frames, {}, &d).ok());
    EXPECT_EQ(d.vertical.absolute_method,
              std::string(preset) == "step-centerline" ? AbsoluteMethod::kCenterline : AbsoluteMethod::kPhaseJump);
    // The step's shadow splits the view in two regions; each holds a line.
    EXPECT_GE(d.vertical.report.resolved_regions, 2);
    for (const auto& h : d.vertical.report.references) EXPECT_TRUE(h.found) << h.what << ": " << h.why;
    const Accuracy a = Check(d, r.truth, 64);
    EXPECT_EQ(a.wrong_order, 0);
    EXPECT_GE(a.close, 0.99 * a.truth);
  }
}

// The pixels the lens and the projector's pixels blend: those straddling a jump line (their
// phase lies inside the 30° jump) take their neighbours' phase across it, and those next to the
// step's depth edge, eroded as possibly mixed, come back where they continue their surface.
// Each group is checked against the true projector column: none a fringe off.
// The scene: the left camera of stereo-relief-vm (the relief's box and bumps, 3 images with jump
// lines, 2×2 samples per pixel: its edge pixels are blends).
TEST(AbsolutePhase, PixelsAtJumpLinesAndNearDepthEdgesComeBackTrue) {
  auto stereo = sim::MakeStereoPreset("stereo-relief-vm");
  ASSERT_TRUE(stereo.ok());
  Rendered r;
  r.scenario = stereo->left;
  sim::VirtualRig rig(r.scenario.rig, r.scenario.scene, r.scenario.render);
  ASSERT_TRUE(rig.RenderSequence(r.scenario.sequence, &r.frames).ok());
  r.truth = rig.Truth();
  DecodeResult d;
  ASSERT_TRUE(DecodeSequence(r.scenario.sequence, r.frames, {}, &d).ok());
  const patterns::PatternGroup* fine = nullptr;
  for (const auto& g : r.scenario.sequence.groups)
    if (g.HasJumps()) fine = &g;
  ASSERT_NE(fine, nullptr);
  const cv::Mat& depth = r.truth.depth;
  struct Group {
    long truth = 0, decoded = 0, wrong = 0;
    std::vector<double> errors;
    double Median() {
      if (errors.empty()) return NAN;
      std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
      return errors[errors.size() / 2];
    }
  } at_jump, near_edge, elsewhere;
  // A pixel at a depth edge: a neighbour (of 8) whose true depth differs by > 3 mm, or has none.
  // Its phase is a blend; the ring around such pixels is what the erosion leaves out.
  cv::Mat at_edge(depth.size(), CV_8U, cv::Scalar(1));
  for (int y = 1; y + 1 < depth.rows; ++y)
    for (int x = 1; x + 1 < depth.cols; ++x) {
      bool e = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const float z = depth.at<float>(y, x), w = depth.at<float>(y + dy, x + dx);
          e |= !std::isfinite(z) || !std::isfinite(w) || std::abs(w - z) > 3;
        }
      at_edge.at<uint8_t>(y, x) = e;
    }
  for (int y = 2; y + 2 < depth.rows; ++y)
    for (int x = 2; x + 2 < depth.cols; ++x) {
      if (!r.truth.mask.at<uint8_t>(y, x) || at_edge.at<uint8_t>(y, x)) continue;
      const double u = r.truth.projector.at<cv::Vec2f>(y, x)[0];
      const bool near = at_edge.at<uint8_t>(y - 1, x) || at_edge.at<uint8_t>(y + 1, x) || at_edge.at<uint8_t>(y, x - 1) ||
                        at_edge.at<uint8_t>(y, x + 1);
      bool jump = false;
      for (double uj : fine->jump_positions_px) jump |= std::abs(u - uj) < 1.0;
      Group* g = jump && !near ? &at_jump : near && !jump ? &near_edge : !jump && !near ? &elsewhere : nullptr;
      if (!g) continue;
      ++g->truth;
      const float du = d.vertical.coordinate.at<float>(y, x);
      if (!d.mask.at<uint8_t>(y, x) || !std::isfinite(du)) continue;
      ++g->decoded;
      g->errors.push_back(std::abs(du - u));
      g->wrong += std::abs(du - u) > 0.5 * fine->pitch_px;
    }
  const double m_jump = at_jump.Median(), m_edge = near_edge.Median(), m_else = elsewhere.Median();
  std::printf("straddling a jump line: %ld px, %.1f%% decoded, median error %.3f projector px; next to a depth edge: %ld px, "
              "%.1f%% decoded, %.3f px; elsewhere %.1f%% decoded, %.3f px\n",
              at_jump.truth, 100.0 * at_jump.decoded / at_jump.truth, m_jump, near_edge.truth,
              100.0 * near_edge.decoded / near_edge.truth, m_edge, 100.0 * elsewhere.decoded / elsewhere.truth, m_else);
  EXPECT_GT(at_jump.truth, 2000);
  EXPECT_GT(near_edge.truth, 2000);
  EXPECT_GT(at_jump.decoded, 0.95 * at_jump.truth);    // 58 % before they were filled
  EXPECT_GT(near_edge.decoded, 0.9 * near_edge.truth);  // 34 % before they were restored
  EXPECT_LT(m_jump, 1.5 * m_else);
  EXPECT_LT(m_edge, 1.5 * m_else);
  EXPECT_EQ(at_jump.wrong + near_edge.wrong + elsewhere.wrong, 0);
}

TEST(AbsolutePhase, OneFringeSetWithoutReferenceStaysRelativeAndSaysSo) {
  const Rendered& r = Render("step-1freq");
  DecodeResult d;
  ASSERT_TRUE(DecodeSequence(r.scenario.sequence, r.frames, {}, &d).ok());
  EXPECT_TRUE(d.vertical.relative);
  EXPECT_EQ(d.vertical.absolute_method, AbsoluteMethod::kNone);
  EXPECT_GE(d.vertical.region_count, 2);
  DecodeOptions temporal;
  temporal.unwrap = UnwrapMethod::kTemporal;
  Status s = DecodeSequence(r.scenario.sequence, r.frames, temporal, &d);
  EXPECT_EQ(s.code(), base::StatusCode::kUnsupported);
  EXPECT_NE(s.message().find("no 1-period cue"), std::string::npos) << s.message();
  DecodeOptions markers;
  markers.absolute = AbsoluteMethod::kMarkers;
  s = DecodeSequence(r.scenario.sequence, r.frames, markers, &d);
  EXPECT_NE(s.message().find("describes no markers"), std::string::npos) << s.message();
}

// The comparison on step-1freq, whose 3 images are the fine set of `step`: raster
// unwrapping carries the shadow's noise along its rows (> 1 % of the lit pixels a turn off);
// quality-guided agrees with the temporal decode of the 6 images up to one turn per region.
TEST(AbsolutePhase, QualityGuidedAgreesWithTemporalWhereRasterFails) {
  const Rendered& one = Render("step-1freq");
  const Rendered& six = Render("step");
  DecodeResult temporal;
  ASSERT_TRUE(DecodeSequence(six.scenario.sequence, six.frames, {}, &temporal).ok());
  for (int i = 0; i < 3; ++i) ASSERT_EQ(cv::norm(one.frames[i], six.frames[i], cv::NORM_INF), 0);
  DecodeOptions opt;
  opt.absolute = AbsoluteMethod::kNone;
  opt.unwrap = UnwrapMethod::kRaster;
  DecodeResult raster, quality;
  ASSERT_TRUE(DecodeSequence(one.scenario.sequence, one.frames, opt, &raster).ok());
  opt.unwrap = UnwrapMethod::kQualityGuided;
  ASSERT_TRUE(DecodeSequence(one.scenario.sequence, one.frames, opt, &quality).ok());
  const cv::Mat lit = one.truth.mask;
  const TurnAgreement r = CompareUpToTurns(raster.vertical.absolute, temporal.vertical.absolute, {}, lit);
  const TurnAgreement q =
      CompareUpToTurns(quality.vertical.absolute, temporal.vertical.absolute, quality.vertical.regions, lit);
  EXPECT_GT(r.compared, 1200000);
  EXPECT_GT(1 - r.Fraction(), 0.01) << "raster should fail at the step";
  EXPECT_GT(q.compared, 1200000);
  EXPECT_LE(1 - q.Fraction(), 0.001);
  std::printf("lit pixels a turn off: raster %d of %d, quality-guided %d of %d\n", r.compared - r.agreeing, r.compared,
              q.compared - q.agreeing, q.compared);
}

TEST(AbsolutePhase, MarkersWithoutARigOrOutOfSightAreNamed) {
  const Rendered& r = Render("step-markers");
  DecodeResult d;
  // No rig: auto falls back to a relative phase and says why; asked for explicitly, it fails.
  ASSERT_TRUE(DecodeSequence(r.scenario.sequence, r.frames, {}, &d).ok());
  EXPECT_TRUE(d.vertical.relative);
  ASSERT_FALSE(d.vertical.report.notes.empty());
  EXPECT_NE(d.vertical.report.notes[0].find("without a calibration"), std::string::npos);
  DecodeOptions opt;
  opt.absolute = AbsoluteMethod::kMarkers;
  Status s = DecodeSequence(r.scenario.sequence, r.frames, opt, &d);
  EXPECT_EQ(s.code(), base::StatusCode::kUnsupported);
  EXPECT_NE(s.message().find("calibration"), std::string::npos) << s.message();
  // A search window over a marker-free patch: nothing found, and the message says what was searched.
  opt.rig = r.scenario.rig;
  opt.references.search_window = cv::Rect(560, 20, 60, 40);
  s = DecodeSequence(r.scenario.sequence, r.frames, opt, &d);
  EXPECT_EQ(s.code(), base::StatusCode::kNoSignal);
  EXPECT_NE(s.message().find("markers"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("search window"), std::string::npos) << s.message();
}

TEST(AbsolutePhase, MarkersOnTheReliefSceneAreTrue) {
  const Rendered& r = Render("relief-markers");
  DecodeOptions opt;
  opt.rig = r.scenario.rig;
  DecodeResult d;
  Status s = DecodeSequence(r.scenario.sequence, r.frames, opt, &d);
  ASSERT_TRUE(s.ok()) << s.ToString();
  const auto& markers = r.scenario.sequence.groups[0].markers;
  for (size_t i = 0; i < markers.size(); ++i) {
    const ReferenceHit& h = d.vertical.report.references[i];
    if (!h.found) continue;
    const cv::Vec2f uv = r.truth.projector.at<cv::Vec2f>(cvRound(h.pixel.y), cvRound(h.pixel.x));
    EXPECT_NEAR(uv[0], markers[i].u, 1.5) << h.what << " at " << h.pixel;
    EXPECT_NEAR(uv[1], markers[i].v, 1.5) << h.what << " at " << h.pixel;
  }
  // The relief's top and bottom edges stand one fringe (to 0.07 rad) in front of the wall over
  // ~300 px, so the phase is continuous there and the flood joins relief and wall in one region;
  // the markers on the two disagree, which is seen, and the region is cut into parts of one
  // order along its weakest edges — across the stretch with no evidence too (the seeded flood
  // that came before left 2.2 % of the pixels a fringe off there).
  bool cut = false;
  for (const auto& n : d.vertical.report.notes) cut |= n.find("markers disagree") != std::string::npos;
  EXPECT_TRUE(cut);
  const Accuracy a = Check(d, r.truth, 64);
  EXPECT_LE(a.wrong_order, 0.001 * a.decoded) << a.wrong_order << " of " << a.decoded;
  EXPECT_GE(a.close, 0.95 * a.truth);
}

// A continuous relative map over two surfaces whose true orders differ by one turn inside a
// rectangle: its outline shows in the cost on three sides and along part of the fourth; a 60-pixel
// stretch of the top shows nothing. The cut follows the outline and crosses the stretch straight.
TEST(AbsolutePhase, TurnCutFollowsTheEdgeAndBridgesItsGaps) {
  const int w = 320, h = 240;
  const cv::Rect inner(80, 60, 160, 120);
  cv::Mat relative(h, w, CV_32F), area(h, w, CV_8U, cv::Scalar(255)), cost(h, w, CV_32F);
  cv::RNG rng(7);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      relative.at<float>(y, x) = 0.05f * x;
      cost.at<float>(y, x) = static_cast<float>(rng.uniform(0.15, 0.45));
    }
  // Edge evidence on the outline rows/columns just inside the rectangle (cost ≈ 4× the noise).
  for (int x = inner.x; x < inner.br().x; ++x) {
    if (x < 110 || x >= 170) cost.at<float>(inner.y, x) = 1.2f;  // the gap: x in [110, 170)
    cost.at<float>(inner.br().y - 1, x) = 1.2f;
  }
  for (int y = inner.y; y < inner.br().y; ++y) cost.at<float>(y, inner.x) = cost.at<float>(y, inner.br().x - 1) = 1.2f;
  // Votes: three inside (turn 1), five outside (turn 0); a vote carries reference − relative.
  std::vector<TurnVote> votes;
  const auto vote = [&](int x, int y, int k) {
    votes.push_back({cv::Point(x, y), relative.at<float>(y, x) + 2 * M_PI * k, relative.at<float>(y, x)});
  };
  vote(120, 100, 1), vote(200, 150, 1), vote(160, 120, 1);
  vote(20, 20, 0), vote(300, 20, 0), vote(20, 220, 0), vote(300, 220, 0), vote(160, 25, 0);
  cv::Mat turns;
  int labels = 0;
  CutTurnLabels(relative, area, cost, votes, 8, &turns, &labels);
  EXPECT_EQ(labels, 2);
  int wrong = 0, wrong_far = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int truth = inner.contains({x, y}) ? 1 : 0;
      if (turns.at<int>(y, x) == truth) continue;
      ++wrong;
      // Off by more than a pixel from the outline.
      const cv::Rect grown(inner.x - 2, inner.y - 2, inner.width + 4, inner.height + 4);
      const cv::Rect shrunk(inner.x + 2, inner.y + 2, inner.width - 4, inner.height - 4);
      wrong_far += grown.contains({x, y}) && !shrunk.contains({x, y}) ? 0 : 1;
    }
  EXPECT_EQ(wrong_far, 0);
  EXPECT_LE(wrong, 2 * (inner.width + inner.height));  // at most the outline's own pixels
  // One turn voted: everything takes it.
  std::vector<TurnVote> one(votes.begin() + 3, votes.end());
  CutTurnLabels(relative, area, cost, one, 8, &turns, &labels);
  EXPECT_EQ(labels, 1);
  EXPECT_EQ(cv::countNonZero(turns != 0), 0);
  // Outside the area: no turn.
  area(cv::Rect(0, 0, 10, 10)).setTo(0);
  CutTurnLabels(relative, area, cost, votes, 8, &turns, &labels);
  EXPECT_EQ(turns.at<int>(5, 5), kNoTurn);
  // A tiny area with two turns voted inside one block: seeds in conflict, nothing to cut along;
  // every pixel still gets one of the voted turns.
  cv::Mat tiny(h, w, CV_8U, cv::Scalar(0));
  tiny(cv::Rect(17, 17, 5, 5)).setTo(255);
  const std::vector<TurnVote> two = {{cv::Point(18, 18), relative.at<float>(18, 18) + 2 * M_PI, relative.at<float>(18, 18)},
                                     {cv::Point(20, 20), relative.at<float>(20, 20) - 2 * M_PI, relative.at<float>(20, 20)}};
  CutTurnLabels(relative, tiny, cost, two, 1, &turns, &labels);
  EXPECT_EQ(labels, 2);
  for (int y = 17; y < 22; ++y)
    for (int x = 17; x < 22; ++x) EXPECT_TRUE(turns.at<int>(y, x) == 1 || turns.at<int>(y, x) == -1);
  // A single pixel with a vote of each turn on it.
  cv::Mat one_px(h, w, CV_8U, cv::Scalar(0));
  one_px.at<uint8_t>(30, 30) = 255;
  const std::vector<TurnVote> both = {{cv::Point(30, 30), relative.at<float>(30, 30) + 2 * M_PI, relative.at<float>(30, 30)},
                                      {cv::Point(30, 30), relative.at<float>(30, 30), relative.at<float>(30, 30)}};
  CutTurnLabels(relative, one_px, cost, both, 4, &turns, &labels);
  EXPECT_TRUE(turns.at<int>(30, 30) == 0 || turns.at<int>(30, 30) == 1);
}

TEST(AbsolutePhase, SequenceDescribesReferencesAndRefusesAmbiguousLines) {
  auto sc = sim::MakePreset("step-phase-jump");
  ASSERT_TRUE(sc.ok());
  auto back = patterns::PatternSequence::FromJson(sc->sequence.ToJson());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->groups[0].jump_positions_px, sc->sequence.groups[0].jump_positions_px);
  EXPECT_NEAR(back->groups[0].jump_rad, M_PI / 6, 1e-12);
  auto markers = sim::MakePreset("step-markers");
  back = patterns::PatternSequence::FromJson(markers->sequence.ToJson());
  ASSERT_TRUE(back.ok());
  ASSERT_EQ(back->groups[0].markers.size(), 20u);
  EXPECT_EQ(back->groups[0].markers[5].v, markers->sequence.groups[0].markers[5].v);
  // Two jump lines whose fringe phase is the same (the second one period minus its 30° on) could
  // not be told apart.
  patterns::PatternSequence bad = sc->sequence;
  bad.groups[0].jump_positions_px = {200, 200 + 64 * (1 - 1.0 / 12)};
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("cannot be told apart"), std::string::npos) << why;
  auto lines = sim::MakePreset("step-centerline");
  bad = lines->sequence;
  bad.groups[1].positions_px = {100, 164};
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("positions_px"), std::string::npos) << why;
  // A marker field with a wrong type names the field.
  std::string text = markers->sequence.ToJson();
  text.replace(text.find("\"shape\": \"cross\""), 16, "\"shape\": \"star\"");
  auto parsed = patterns::PatternSequence::FromJson(text);
  ASSERT_FALSE(parsed.ok());
  EXPECT_NE(parsed.status().message().find("markers[0].shape"), std::string::npos) << parsed.status().message();
}

}  // namespace
}  // namespace fringe::decode

namespace fringe::decode {
namespace {

TEST(AbsolutePhase, SequencesSayWhetherTheyCanBeMadeAbsolute) {
  for (const char* p : {"step", "plane500-gray", "plane500-3freq", "plane500-xy", "step-markers", "step-phase-jump",
                        "step-centerline", "plane500-rgb"})
    EXPECT_TRUE(HasAbsoluteReference(sim::MakePreset(p)->sequence)) << p;
  EXPECT_FALSE(HasAbsoluteReference(sim::MakePreset("step-1freq")->sequence));
  // A horizontal set without a cue beside a vertical one with a cue: not for both directions.
  patterns::PatternSequence mixed = sim::MakePreset("step")->sequence;
  mixed.AddPhaseShift(patterns::Direction::kHorizontal, 48, 3);
  EXPECT_FALSE(HasAbsoluteReference(mixed));
}

}  // namespace
}  // namespace fringe::decode
