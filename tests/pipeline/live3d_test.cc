// Live 3D (phase_shifting.md §7): three threads, whole pattern cycles only, drops counted.
// Speed is for `fringe stream` and `fringe bench` to report; these tests check what happens,
// not how fast.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>

#include "core/patterns/design.h"
#include "core/pipeline/live3d.h"
#include "tests/support/small_scenario.h"

namespace fringe::pipeline {
namespace {
using base::Status;

// Each displayed frame is the cycle it says it is: the moving sphere's points sit where that
// cycle put the sphere (a frame mixed from two cycles would not decode, or sit in between).
TEST(Live3d, FramesAreWholeCyclesAndDropsAreCounted) {
  sim::Scenario sc = testing_support::SmallScenario("sphere-moving");
  sc.motion_mm_per_frame = Eigen::Vector3d(1.0, 0, 0);  // 3 mm per cycle: cycles 12 mm apart at most
  const int cycles = 6;
  auto source = MakeVirtualLiveSource(sc, cycles);
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  LiveOptions opt;
  opt.seconds = 1.5;
  opt.rate_3d_hz = 2000;  // far more than two cores decode: most cycles must be dropped
  opt.scan.triangulation.compute_normals = false;
  std::mutex m;
  std::map<long, double> centre_x;  // cycle index -> mean x of the sphere's points
  LiveStats st;
  Status s = RunLive(**source, sc.sequence, sc.rig, opt, [&](const LiveFrame& f) {
    double sum = 0;
    long n = 0;
    for (const auto& p : f.cloud->points)
      if (std::isfinite(p.z())) sum += p.x(), ++n;
    std::lock_guard<std::mutex> l(m);
    if (n > 0) centre_x[f.index] = sum / n;
  }, nullptr, &st);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_GT(st.frames, 3);
  EXPECT_GT(st.dropped, st.frames);  // 2000 cycles/s cannot all be taken
  EXPECT_EQ(st.failed, 0) << st.last_error;
  EXPECT_LE(st.latency_ms_median, st.latency_ms_p95);
  // Where the source put the sphere for each cycle (the middle of its captures). The lit, visible
  // cap's centroid follows it linearly (slope < 1, offset: the cap is lit from the projector's side).
  std::vector<std::pair<double, double>> xy;
  for (const auto& [index, x] : centre_x) xy.push_back({LiveCycleCentre(index, cycles, 3) * 1.0, x});
  ASSERT_GE(xy.size(), 3u);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (auto [x, y] : xy) sx += x, sy += y, sxx += x * x, sxy += x * y;
  const double n = static_cast<double>(xy.size());
  const double var = sxx - sx * sx / n;
  ASSERT_GT(var, 1.0) << "frames from too few positions";
  const double slope = (sxy - sx * sy / n) / var, offset = (sy - slope * sx) / n;
  EXPECT_GT(slope, 0.6);
  EXPECT_LT(slope, 1.2);
  for (auto [x, y] : xy) EXPECT_NEAR(y, slope * x + offset, 0.5) << "sphere at " << x << " mm";
}

TEST(Live3d, BadOptionsAndUndecodableSourcesAreRefused) {
  sim::Scenario sc = testing_support::SmallScenario("sphere-moving");
  auto source = MakeVirtualLiveSource(sc, 1);
  ASSERT_TRUE(source.ok());
  LiveOptions opt;
  opt.rate_3d_hz = 0;
  LiveStats st;
  EXPECT_EQ(RunLive(**source, sc.sequence, sc.rig, opt, nullptr, nullptr, &st).code(),
            base::StatusCode::kInvalidArgument);
  // A sequence that does not describe the captures (6 images expected, 3 delivered).
  opt = LiveOptions{};
  opt.seconds = 0.2;
  auto six = sim::MakePreset("sphere");
  Status s = RunLive(**source, six->sequence, sc.rig, opt, nullptr, nullptr, &st);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("needs 6 images"), std::string::npos) << s.message();
  // One fringe set without a reference: refused unless the offset is accepted.
  sim::Scenario plain = sc;
  plain.sequence.groups[0].jump_positions_px.clear();
  auto plain_source = MakeVirtualLiveSource(plain, 1);
  ASSERT_TRUE(plain_source.ok());
  s = RunLive(**plain_source, plain.sequence, plain.rig, opt, nullptr, nullptr, &st);
  EXPECT_EQ(s.code(), base::StatusCode::kUnsupported);
  EXPECT_NE(s.message().find("--absolute none"), std::string::npos);
  opt.scan.decode.absolute = decode::AbsoluteMethod::kNone;
  ASSERT_TRUE(RunLive(**plain_source, plain.sequence, plain.rig, opt, nullptr, nullptr, &st).ok());
  EXPECT_GT(st.frames, 0);
}

TEST(Live3d, ResizedCameraKeepsTheViewCentred) {
  const sim::Scenario sc = *sim::MakePreset("sphere");
  const sim::Scenario small = ResizeCamera(sc, 640, 480);
  EXPECT_EQ(small.rig.camera.width, 640);
  EXPECT_EQ(small.rig.camera.height, 480);
  EXPECT_NEAR(small.rig.camera.fx, 1000, 1e-9);
  // The optical axis stays at the same place relative to the image centre.
  EXPECT_NEAR(small.rig.camera.cx - 319.5, 0.5 * (sc.rig.camera.cx - 639.5), 1e-9);
  EXPECT_NEAR(small.rig.camera.cy - 239.5, 0.5 * (sc.rig.camera.cy - 511.5), 1e-9);
}

// One set-up for the studio's Live 3D and fringe stream: the session at the size asked for, its
// options a cloud per cycle, a relative shape for one fringe set, an absolute method kept.
TEST(Live3d, SessionSetUpIsSharedByTheStudioAndStream) {
  auto session = MakeVirtualLiveSession("sphere-moving", 160, 128, 2);
  ASSERT_TRUE(session.ok()) << session.status().ToString();
  EXPECT_EQ(session->size, "160x128");
  EXPECT_EQ(session->rig.camera.width, 160);
  std::vector<cv::Mat> frames;
  ASSERT_TRUE(session->source->Capture(0, &frames).ok());
  ASSERT_EQ(static_cast<int>(frames.size()), session->sequence.FrameCount());
  EXPECT_EQ(frames[0].cols, 160);
  EXPECT_FALSE(MakeVirtualLiveSession("sphere-moving", 160, 0, 2).ok());
  EXPECT_FALSE(MakeVirtualLiveSession("no-such-preset", 0, 0, 2).ok());
  EXPECT_FALSE(MakeFolderLiveSession("/nonexistent/folder", "").ok());

  ScanOptions scan;
  LiveOptions o = LiveSessionOptions(scan, session->sequence, 30, 5, true);
  EXPECT_FALSE(o.scan.make_mesh || o.scan.filter_outliers || o.scan.triangulation.compute_normals);
  EXPECT_EQ(o.rate_3d_hz, 30);
  EXPECT_EQ(o.seconds, 5);
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  const bool referenced = decode::HasAbsoluteReference(session->sequence);
  EXPECT_EQ(o.scan.decode.absolute, referenced ? decode::AbsoluteMethod::kAuto : decode::AbsoluteMethod::kNone);
  auto single = patterns::PatternDesign::Parse("single:steps=4:periods=16");
  ASSERT_TRUE(single.ok()) << single.status().ToString();
  const patterns::PatternSequence one_set = single->MakeSequence(1024, 768);
  ASSERT_FALSE(decode::HasAbsoluteReference(one_set));
  EXPECT_EQ(LiveSessionOptions(scan, one_set, 30, 5, true).scan.decode.absolute, decode::AbsoluteMethod::kNone);
  EXPECT_EQ(LiveSessionOptions(scan, one_set, 30, 5, false).scan.decode.absolute, decode::AbsoluteMethod::kAuto);
  scan.decode.absolute = decode::AbsoluteMethod::kPhaseJump;
  EXPECT_EQ(LiveSessionOptions(scan, one_set, 30, 5, true).scan.decode.absolute, decode::AbsoluteMethod::kPhaseJump);
}

}  // namespace
}  // namespace fringe::pipeline
