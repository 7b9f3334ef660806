// Colour single shot (phase_shifting.md §10): the crosstalk matrix measured from four flats,
// the periodic phase error its compensation removes, and the bad inputs of the calibration.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "core/devices/folder_camera.h"
#include "core/pipeline/colour_calibration.h"
#include "core/pipeline/evaluate.h"
#include "core/pipeline/scan.h"
#include "core/sim/renderer.h"
#include "tests/support/small_scenario.h"

namespace fringe::pipeline {
namespace {
using base::Status;

struct ColourSet {
  patterns::PatternSequence sequence;
  std::vector<cv::Mat> frames;
  sim::Scenario scenario;
};

// The calibration set of plane500-rgb, with the small camera.
ColourSet Render() {
  ColourSet c;
  c.scenario = testing_support::SmallScenario("plane500-rgb");
  auto set = RenderVirtualColourCalibration(c.scenario);  // fringe calibrate colour --device virtual's
  EXPECT_TRUE(set.ok()) << set.status().ToString();
  if (!set.ok()) return c;
  c.sequence = set->sequence;
  c.frames = set->frames;
  return c;
}

TEST(Colour, CrosstalkIsMeasuredAndItsCompensationRemovesThePeriodicError) {
  const ColourSet c = Render();
  auto r = CalibrateColour(c.sequence, c.frames);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // The simulated camera's matrix, scaled to its largest diagonal entry (green, 1.0). The
  // response is averaged over ~80 000 pixels of σ = 1 DN noise, so 0.005 is generous.
  const cv::Matx33d truth = c.scenario.render.colour_mixing;
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(r->compensation.mixing.val[i], truth.val[i], 0.005) << i;
  EXPECT_GT(r->periodic_phase_error_before_rad, 0.05);
  EXPECT_LE(r->periodic_phase_error_after_rad * 3, r->periodic_phase_error_before_rad);
  // Round trip through the YAML that --colour-calib reads.
  const std::string path = (std::filesystem::temp_directory_path() / ("colour_" + std::to_string(::getpid()) + ".yaml")).string();
  ASSERT_TRUE(WriteColourCalibration(path, *r).ok());
  auto back = ReadColourCalibration(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_NEAR(back->mixing(1, 0), r->compensation.mixing(1, 0), 1e-12);
  std::filesystem::remove(path);
}

// The reverse: colour captures for a mono (not rgb_packed) set are converted to grey, the
// documented fallback, and decode as the grey ones do.
TEST(Colour, ColourCapturesOfAMonoSetDecodeAsGrey) {
  sim::Scenario sc = testing_support::SmallScenario("plane500");
  sim::VirtualRig rig(sc.rig, sc.scene, sc.render);
  std::vector<cv::Mat> grey, colour;
  ASSERT_TRUE(rig.RenderSequence(sc.sequence, &grey).ok());
  for (const auto& g : grey) {
    cv::Mat c;
    cv::cvtColor(g, c, cv::COLOR_GRAY2BGR);
    colour.push_back(c);
  }
  decode::DecodeResult a, b;
  ASSERT_TRUE(decode::DecodeSequence(sc.sequence, grey, {}, &a).ok());
  ASSERT_TRUE(decode::DecodeSequence(sc.sequence, colour, {}, &b).ok());
  EXPECT_EQ(cv::countNonZero(a.mask != b.mask), 0);
  cv::Mat ua = a.vertical.coordinate.clone(), ub = b.vertical.coordinate.clone();
  ua.setTo(0, a.mask == 0);
  ub.setTo(0, b.mask == 0);
  EXPECT_LT(cv::norm(ua, ub, cv::NORM_INF), 1e-4);
}

TEST(Colour, MonoCapturesMissingFlatsAndSingularMatricesAreNamed) {
  ColourSet c = Render();
  // A mono camera's captures: no crosstalk to measure.
  std::vector<cv::Mat> grey = c.frames;
  cv::cvtColor(grey[1], grey[1], cv::COLOR_BGR2GRAY);
  auto r = CalibrateColour(c.sequence, grey);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not a colour image"), std::string::npos) << r.status().message();
  // No blue flat.
  patterns::PatternSequence no_blue = c.sequence;
  no_blue.groups.erase(no_blue.groups.begin() + 3);
  std::vector<cv::Mat> frames = c.frames;
  frames.erase(frames.begin() + 3);
  r = CalibrateColour(no_blue, frames);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no full blue frame"), std::string::npos) << r.status().message();
  // A projector that is off: nothing lit.
  std::vector<cv::Mat> dark = c.frames;
  for (auto& f : dark) f = cv::Mat(f.size(), f.type(), cv::Scalar::all(12));
  r = CalibrateColour(c.sequence, dark);
  EXPECT_EQ(r.status().code(), base::StatusCode::kNoSignal);
  // A compensation that cannot separate the channels is refused by the decoder.
  decode::ColourCompensation bad;
  bad.mixing = cv::Matx33d(1, 1, 1, 1, 1, 1, 0, 0, 1);
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("singular"), std::string::npos);
}

// A grey image where the colour shot belongs, and a mono camera's three channel-sequential
// captures in the projector's own order.
TEST(Colour, ColourShotNeedsAColourImageAndSequentialChannelsFollowTheirOrder) {
  sim::Scenario sc = testing_support::SmallScenario("plane500-rgb");
  sim::VirtualRig rig(sc.rig, sc.scene, sc.render);
  cv::Mat shot = rig.RenderRgbPacked(sc.sequence, 0), grey;
  cv::cvtColor(shot, grey, cv::COLOR_BGR2GRAY);
  decode::DecodeResult d;
  Status s = decode::DecodeSequence(sc.sequence, {grey}, {}, &d);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("needs a colour image"), std::string::npos) << s.message();
  // Mono camera, projector showing G, B, R in turn.
  sim::Scenario mono = sc;
  mono.render.colour_camera = false;
  mono.sequence.groups[0].files = {"a.png", "b.png", "c.png"};
  sim::VirtualRig mono_rig(mono.rig, mono.scene, mono.render);
  std::vector<cv::Mat> steps;
  for (int k = 0; k < 3; ++k) steps.push_back(mono_rig.RenderFrame(mono.sequence, k));  // I1 (R), I2 (G), I3 (B)
  patterns::PatternSequence gbr = mono.sequence;
  gbr.groups[0].channel_order = "gbr";
  decode::DecodeResult in_order, reordered;
  ASSERT_TRUE(decode::DecodeSequence(mono.sequence, steps, {}, &in_order).ok());
  ASSERT_TRUE(decode::DecodeSequence(gbr, {steps[1], steps[2], steps[0]}, {}, &reordered).ok());
  // The same maps: compare the coordinates where valid (NaN elsewhere).
  EXPECT_EQ(cv::countNonZero(in_order.mask != reordered.mask), 0);
  cv::Mat a = in_order.vertical.coordinate.clone(), b = reordered.vertical.coordinate.clone();
  a.setTo(0, in_order.mask == 0);
  b.setTo(0, reordered.mask == 0);
  EXPECT_LT(cv::norm(a, b, cv::NORM_INF), 1e-4);
  gbr.groups[0].channel_order = "rrg";
  std::string why;
  EXPECT_FALSE(gbr.Check(&why));
  EXPECT_NE(why.find("channel_order"), std::string::npos) << why;
}

}  // namespace
}  // namespace fringe::pipeline

namespace fringe::pipeline {
namespace {

// A moving object (phase_shifting.md §10): three sequential exposures see the sphere at three
// places 2 mm apart, one colour shot sees it once. With the crosstalk compensated, the colour
// shot is the more accurate scan (full size measured: 1.32 mm vs 0.145 mm RMS).
TEST(Colour, OnAMovingSphereTheColourShotBeatsSequentialExposures) {
  const std::string root = (std::filesystem::temp_directory_path() / ("moving_" + std::to_string(::getpid()))).string();
  double rms[2] = {0, 0};
  // The compensation, from the colour camera these presets share (plane500-rgb's).
  ColourSet c = Render();
  auto cal = CalibrateColour(c.sequence, c.frames);
  ASSERT_TRUE(cal.ok()) << cal.status().ToString();
  for (int colour = 0; colour < 2; ++colour) {
    const sim::Scenario sc = testing_support::SmallScenario(colour ? "sphere-moving-rgb" : "sphere-moving");
    const std::string dir = root + (colour ? "/rgb" : "/bw");
    ASSERT_TRUE(sim::WriteScenario(sc, dir).ok());
    auto folder = devices::OpenCaptureFolder(dir);
    ASSERT_TRUE(folder.ok());
    std::vector<cv::Mat> frames;
    ASSERT_TRUE(devices::LoadCaptures(*folder, &frames).ok());
    EXPECT_EQ(frames.size(), colour ? 1u : 3u);
    ScanOptions opt;
    opt.make_mesh = false;
    if (colour) opt.decode.colour = cal->compensation;
    ScanResult r;
    Status s = ProcessCaptures(frames, folder->sequence, sc.rig, opt, nullptr, &r);
    ASSERT_TRUE(s.ok()) << s.ToString();
    auto truth = sim::ReadGroundTruth(dir + "/truth");
    ASSERT_TRUE(truth.ok());
    auto ev = EvaluateAgainstTruth(r.cloud, *truth, sc.rig.camera, {});
    ASSERT_TRUE(ev.ok()) << ev.status().ToString();
    rms[colour] = ev->rms_mm;
  }
  std::filesystem::remove_all(root);
  EXPECT_LT(rms[1], rms[0]) << "colour " << rms[1] << " mm, sequential " << rms[0] << " mm";
  EXPECT_LT(2 * rms[1], rms[0]);
}

}  // namespace
}  // namespace fringe::pipeline
