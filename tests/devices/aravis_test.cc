// A real GenICam camera end to end: Aravis's GigE Vision fake camera on the loopback network,
// fed with the virtual scanner's renderings. ctest runs this inside `unshare -n` with only `lo`
// up (tests/devices/in_netns.sh), so discovery stays local.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>
#include <unistd.h>

#include "core/devices/aravis_camera.h"
#include "core/devices/aravis_fake.h"
#include "core/devices/factory.h"
#include "core/devices/sync.h"
#include "core/devices/virtual_devices.h"
#include "core/pipeline/evaluate.h"
#include "core/pipeline/scan.h"
#include "tests/support/small_scenario.h"

namespace fringe::devices {
namespace {
using testing_support::SmallScenario;

// The fake camera, its feed and an opened Aravis camera on it.
struct FakeRig {
  sim::Scenario sc = SmallScenario("plane500");
  std::shared_ptr<ShownTimeline> timeline;
  std::unique_ptr<VirtualSceneFeed> feed;
  std::unique_ptr<FakeGigECamera> fake;
  std::shared_ptr<AravisCamera> camera;

  explicit FakeRig(int delay_ms, const std::string& serial = "FT01") {
    timeline = std::make_shared<ShownTimeline>(std::chrono::milliseconds(delay_ms));
    feed = std::make_unique<VirtualSceneFeed>(sc, timeline);
    feed->Prime(sc.sequence);
    auto f = FakeGigECamera::Start(serial, feed->width(), feed->height(), feed->Source());
    EXPECT_TRUE(f.ok()) << f.status().ToString();
    if (!f.ok()) return;
    fake = std::move(f).value();
    auto c = AravisCamera::Open(fake->id());
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    if (!c.ok()) return;
    camera = std::shared_ptr<AravisCamera>(std::move(c).value());
    EXPECT_TRUE(camera->SetRegion(0, 0, feed->width(), feed->height()).ok());
  }
  ~FakeRig() {
    camera.reset();  // before the fake it talks to
    fake.reset();
  }
  DeviceSet Devices(SyncOptions sync) {
    DeviceSet d;
    d.camera = camera;
    d.projector = MakeSyncedProjector(
        std::make_shared<TimelineProjector>(sc.rig.projector.width, sc.rig.projector.height, timeline), sync);
    return d;
  }
};

double RmsToTruth(const sim::Scenario& sc, const pipeline::ScanResult& r) {
  sim::VirtualRig rig(sc.rig, sc.scene, sc.render);
  auto ev = pipeline::EvaluateAgainstTruth(r.cloud, rig.Truth(), sc.rig.camera, {});
  EXPECT_TRUE(ev.ok()) << ev.status().ToString();
  return ev.ok() ? ev->rms_mm : 1e9;
}

class Aravis : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!AravisAvailable()) GTEST_SKIP() << "this build has no Aravis";
  }
};

TEST_F(Aravis, FakeCameraIsDiscoveredAndReportsItsControls) {
  FakeRig rig(0);
  ASSERT_TRUE(rig.camera);
  bool listed = false;
  for (const auto& c : ListAravisCameras()) listed |= c.id == rig.fake->id();
  EXPECT_TRUE(listed);
  const auto c = rig.camera->Controls();
  EXPECT_TRUE(c.exposure_available);
  EXPECT_GT(c.exposure_max_us, c.exposure_min_us);
  EXPECT_NE(std::find(c.pixel_formats.begin(), c.pixel_formats.end(), "Mono16"), c.pixel_formats.end());
  EXPECT_NE(std::find(c.triggers.begin(), c.triggers.end(), "software"), c.triggers.end());
  EXPECT_EQ(rig.camera->Info().width, 320);
}

TEST_F(Aravis, ScanThroughTheFakeCameraMatchesTheVirtualDevice) {
  FakeRig rig(0);
  ASSERT_TRUE(rig.camera);
  std::vector<std::string> notes;
  ASSERT_TRUE(rig.camera->Configure({std::nullopt, std::nullopt, std::nullopt, std::string("software")}, &notes).ok());
  auto devs = rig.Devices({});
  pipeline::ScanResult via_aravis;
  ASSERT_TRUE(pipeline::RunScan(devs, rig.sc.sequence, rig.sc.rig, {}, nullptr, &via_aravis).ok());
  auto virt = MakeVirtualDevices(rig.sc);
  pipeline::ScanResult direct;
  ASSERT_TRUE(pipeline::RunScan(virt, rig.sc.sequence, rig.sc.rig, {}, nullptr, &direct).ok());
  const double rms_aravis = RmsToTruth(rig.sc, via_aravis), rms_virtual = RmsToTruth(rig.sc, direct);
  EXPECT_LE(std::abs(rms_aravis - rms_virtual), 0.1 * rms_virtual)
      << "aravis " << rms_aravis << " mm, virtual " << rms_virtual << " mm";
  EXPECT_NEAR(double(via_aravis.points), double(direct.points), 0.01 * direct.points);
}

TEST_F(Aravis, SoftwareTriggerGivesOneFrameOfEachPatternDespiteALateProjector) {
  FakeRig rig(30);
  ASSERT_TRUE(rig.camera);
  std::vector<std::string> notes;
  ASSERT_TRUE(rig.camera->Configure({std::nullopt, std::nullopt, std::nullopt, std::string("software")}, &notes).ok());
  const int n = rig.sc.sequence.FrameCount();
  std::vector<int> expected(n);
  for (int i = 0; i < n; ++i) expected[i] = i;

  // Without waiting for the projector and without the frame check, frames show the previous
  // pattern: the check below can fail.
  {
    auto devs = rig.Devices({});
    rig.feed->ClearLog();
    pipeline::ScanResult r;
    pipeline::ScanOptions unchecked;
    unchecked.frame_check.enabled = false;
    (void)pipeline::RunScan(devs, rig.sc.sequence, rig.sc.rig, unchecked, nullptr, &r);
    EXPECT_NE(rig.feed->Log(), expected) << "a 30 ms late projector must be visible without sync";
  }
  // Without the wait but with the frame check (pipeline/capture.h): the late frames are found and
  // taken again, and the scan is the synced one's (below).
  size_t unsynced_points = 0;
  {
    auto devs = rig.Devices({});
    pipeline::ScanResult r;
    ASSERT_TRUE(pipeline::RunScan(devs, rig.sc.sequence, rig.sc.rig, {}, nullptr, &r).ok());
    EXPECT_TRUE(r.capture.checked);
    EXPECT_TRUE(r.capture.sequence_retaken || !r.capture.retaken.empty()) << "nothing was found late";
    unsynced_points = r.points;
  }
  // Measured latency, then the scan waits for it: exactly one frame per pattern, each the right one.
  auto devs = rig.Devices({});
  LatencyOptions lo;
  lo.max_ms = 200;
  auto latency = MeasureLatency(*devs.projector, *rig.camera, lo, nullptr);
  ASSERT_TRUE(latency.ok()) << latency.status().ToString();
  EXPECT_GE(latency->latency_ms, 26.0) << "the fake answers a trigger within about a millisecond";
  EXPECT_LE(latency->latency_ms, 30.0 + 4 * lo.step_ms);
  SyncOptions sync{latency->latency_ms, latency->RecommendedWaitMs(lo) - latency->latency_ms};
  // The frame check confirms the first frame with one retake: that frame comes last.
  expected.push_back(0);
  for (int run = 0; run < 3; ++run) {
    auto synced = rig.Devices(sync);
    rig.feed->ClearLog();
    const int sent_before = rig.fake->frames_sent();
    pipeline::ScanResult r;
    ASSERT_TRUE(pipeline::RunScan(synced, rig.sc.sequence, rig.sc.rig, {}, nullptr, &r).ok());
    // One triggered frame per capture the check counted; with the measured wait that is one per
    // pattern and the confirmation, unless the load delayed a frame (then it was retaken).
    EXPECT_EQ(rig.fake->frames_sent() - sent_before, r.capture.captures);
    if (r.capture.captures == n + 1) EXPECT_EQ(rig.feed->Log(), expected) << "run " << run;
    EXPECT_LE(r.capture.captures, n + 3) << r.capture.Describe();
    EXPECT_FALSE(r.capture.sequence_retaken) << r.capture.Describe();
    EXPECT_EQ(r.points, unsynced_points) << "the checked scan without sync took the same frames";
  }
}

TEST_F(Aravis, OutOfRangeExposureIsClampedAndReportedAndUnofferedFormatsRefused) {
  FakeRig rig(0);
  ASSERT_TRUE(rig.camera);
  const auto c = rig.camera->Controls();
  std::vector<std::string> notes;
  ASSERT_TRUE(rig.camera->Configure({1e12, std::nullopt, std::nullopt, std::nullopt}, &notes).ok());
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("above the maximum"), std::string::npos) << notes[0];
  EXPECT_DOUBLE_EQ(rig.camera->Controls().exposure_us, c.exposure_max_us);
  const auto refused = rig.camera->Configure({std::nullopt, std::nullopt, std::string("Mono12Packed"), std::nullopt}, &notes);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("Mono12Packed"), std::string::npos) << refused.message();
  EXPECT_NE(refused.message().find("Mono8"), std::string::npos) << "lists what is offered";
  ASSERT_TRUE(rig.camera->Configure({10000.0, std::nullopt, std::string("Mono16"), std::string("software")}, &notes).ok());
  cv::Mat f;
  ASSERT_TRUE(rig.camera->Capture(&f).ok());
  EXPECT_EQ(f.type(), CV_16UC1);
  EXPECT_EQ(rig.camera->Info().bit_depth, 16);
}

TEST_F(Aravis, ASecondOpenOfTheSameCameraIsRefusedClearly) {
  FakeRig rig(0);
  ASSERT_TRUE(rig.camera);
  auto second = AravisCamera::Open(rig.fake->id());  // a hang would hit the ctest timeout
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.status().message().find("in use"), std::string::npos) << second.status().message();
  auto missing = AravisCamera::Open("Nobody-0000");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find(rig.fake->id()), std::string::npos) << "lists the cameras found";
}

TEST_F(Aravis, CameraLostMidScanAbortsWithAMessageAndKeepsTheFramesCaptured) {
  FakeRig rig(0);
  ASSERT_TRUE(rig.camera);
  std::vector<std::string> notes;
  ASSERT_TRUE(rig.camera->Configure({std::nullopt, std::nullopt, std::nullopt, std::string("software")}, &notes).ok());
  rig.camera->set_timeout_ms(800);
  // A projector that unplugs the camera (stops the fake) when frame 3 is shown.
  class Unplugging : public Projector {
   public:
    Unplugging(std::shared_ptr<Projector> inner, FakeRig* rig) : inner_(std::move(inner)), rig_(rig) {}
    int Width() const override { return inner_->Width(); }
    int Height() const override { return inner_->Height(); }
    base::Status Show(const patterns::PatternSequence& s, int i) override {
      if (i == 3) rig_->fake.reset();
      return inner_->Show(s, i);
    }

   private:
    std::shared_ptr<Projector> inner_;
    FakeRig* rig_;
  };
  auto devs = rig.Devices({});
  devs.projector = std::make_shared<Unplugging>(devs.projector, &rig);
  const auto dir = std::filesystem::temp_directory_path() / ("fringe_lost_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  pipeline::ScanOptions o;
  o.keep_captures_dir = dir.string();
  pipeline::ScanResult r;
  const auto st = pipeline::RunScan(devs, rig.sc.sequence, rig.sc.rig, o, nullptr, &r);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), base::StatusCode::kIoError);
  EXPECT_NE(st.message().find("frame 4/"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("3 frames captured so far"), std::string::npos) << st.message();
  int kept = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) kept += e.path().extension() == ".png";
  EXPECT_EQ(kept, 3);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fringe::devices
