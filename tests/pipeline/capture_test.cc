// The capture's frame check (pipeline/capture.h): a projector that presents late under load
// leaves frames showing the pattern before; each is found and retaken, and a projector late on
// every frame gets the sequence captured again with a longer wait.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "core/devices/aravis_fake.h"
#include "core/devices/sync.h"
#include "core/devices/virtual_devices.h"
#include "core/pipeline/capture.h"
#include "core/pipeline/scan.h"
#include "tests/support/small_scenario.h"

namespace fringe::pipeline {
namespace {

using namespace std::chrono_literals;
using devices::ShownTimeline;
using devices::VirtualSceneFeed;

// Every core busy while it lives: the artificial load under which the studio's projector
// window presents late.
class CpuLoad {
 public:
  CpuLoad() {
    const unsigned n = std::max(2u, std::thread::hardware_concurrency());
    for (unsigned i = 0; i < n; ++i)
      threads_.emplace_back([this] {
        volatile double x = 1;
        while (!stop_.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
      });
  }
  ~CpuLoad() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

// A projector like a window on a busy GUI thread: Show() hands the frame to a display thread and
// returns at once, claiming it presented; the display thread shows frames in order, and the first
// showing of each frame in `hiccups` comes `hiccup` late (the GUI thread was busy).
class BusyWindowProjector : public devices::Projector {
 public:
  BusyWindowProjector(int w, int h, std::shared_ptr<ShownTimeline> timeline, std::set<int> hiccups,
                      std::chrono::milliseconds hiccup)
      : w_(w), h_(h), timeline_(std::move(timeline)), hiccups_(std::move(hiccups)), hiccup_(hiccup) {
    display_ = std::thread([this] { Display(); });
  }
  ~BusyWindowProjector() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    display_.join();
  }
  int Width() const override { return w_; }
  int Height() const override { return h_; }
  base::Status Show(const patterns::PatternSequence& s, int i) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!sequence_ || sequence_->ToJson() != s.ToJson()) sequence_ = std::make_shared<const patterns::PatternSequence>(s);
    const bool late = hiccups_.erase(i) > 0;
    queue_.push_back({i, late});
    cv_.notify_all();
    return base::Status::Ok();
  }

 private:
  void Display() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      auto [index, late] = queue_.front();
      queue_.pop_front();
      auto seq = sequence_;
      lock.unlock();
      if (late) std::this_thread::sleep_for(hiccup_);
      timeline_->Record(seq, index);
      lock.lock();
    }
  }

  int w_, h_;
  std::shared_ptr<ShownTimeline> timeline_;
  std::set<int> hiccups_;
  std::chrono::milliseconds hiccup_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::pair<int, bool>> queue_;
  std::shared_ptr<const patterns::PatternSequence> sequence_;
  bool stop_ = false;
  std::thread display_;
};

// A camera of the virtual scene that remembers which pattern each of its frames showed (frames
// of one pattern share the feed's cached image).
class WitnessCamera : public devices::Camera {
 public:
  WitnessCamera(VirtualSceneFeed* feed, int w, int h) : feed_(feed), source_(feed->Source()), w_(w), h_(h) {}
  devices::CameraInfo Info() const override { return {"witness", w_, h_, 8}; }
  base::Status Capture(cv::Mat* frame) override {
    *frame = source_(std::chrono::steady_clock::now());
    std::lock_guard<std::mutex> lock(mutex_);
    shown_[frame->data] = feed_->Log().back();
    return base::Status::Ok();
  }
  int Showed(const cv::Mat& frame) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = shown_.find(frame.data);
    return it == shown_.end() ? -2 : it->second;
  }

 private:
  VirtualSceneFeed* feed_;
  devices::FakeGigECamera::Source source_;
  int w_, h_;
  mutable std::mutex mutex_;
  std::map<const uchar*, int> shown_;
};

struct LateRig {
  sim::Scenario scenario = testing_support::SmallScenario("plane500");
  std::shared_ptr<ShownTimeline> timeline;
  std::unique_ptr<VirtualSceneFeed> feed;
  std::shared_ptr<WitnessCamera> camera;
  devices::DeviceSet devices;

  LateRig(std::chrono::milliseconds delay, std::set<int> hiccups, double sync_wait_ms) {
    timeline = std::make_shared<ShownTimeline>(delay);
    feed = std::make_unique<VirtualSceneFeed>(scenario, timeline);
    feed->Prime(scenario.sequence);
    camera = std::make_shared<WitnessCamera>(feed.get(), scenario.rig.camera.width, scenario.rig.camera.height);
    devices.camera = camera;
    devices.projector = devices::MakeSyncedProjector(
        std::make_shared<BusyWindowProjector>(scenario.rig.projector.width, scenario.rig.projector.height, timeline,
                                              std::move(hiccups), 120ms),
        {sync_wait_ms, 0});
  }
  std::vector<int> Wrong(const std::vector<cv::Mat>& frames) const {
    std::vector<int> wrong;
    for (size_t i = 0; i < frames.size(); ++i)
      if (camera->Showed(frames[i]) != static_cast<int>(i)) wrong.push_back(static_cast<int>(i));
    return wrong;
  }
};

// Frame 3 of 6 presented 120 ms late, and the frames queued behind it with it, while every core
// is busy: without the check they show the pattern before; with it every frame shows its own.
TEST(FrameCheck, FramesPresentedLateUnderCpuLoadAreFoundAndRetaken) {
  CpuLoad load;
  {
    LateRig rig(0ms, {3}, 5);
    CaptureOptions o;
    o.check.enabled = false;
    std::vector<std::vector<cv::Mat>> frames;
    ASSERT_TRUE(CaptureSequence(rig.devices, rig.scenario.sequence, o, &frames).ok());
    const auto wrong = rig.Wrong(frames[0]);
    EXPECT_TRUE(std::count(wrong.begin(), wrong.end(), 3)) << "the fault this test is about did not happen";
  }
  LateRig rig(0ms, {3}, 5);
  std::vector<std::vector<cv::Mat>> frames;
  CaptureReport report;
  ASSERT_TRUE(CaptureSequence(rig.devices, rig.scenario.sequence, CaptureOptions{}, &frames, nullptr, &report).ok());
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_EQ(static_cast<int>(frames[0].size()), rig.scenario.sequence.FrameCount());
  EXPECT_TRUE(rig.Wrong(frames[0]).empty()) << rig.Wrong(frames[0]).size() << " frames still show another pattern";
  EXPECT_TRUE(report.checked);
  // Found: frame 4 (index 3) retaken, or — when the load also delayed the first frame — the
  // whole sequence taken again with the longer wait. Either way every frame is right (above).
  const bool frame_retaken = std::count(report.retaken.begin(), report.retaken.end(), 3) > 0;
  EXPECT_TRUE(frame_retaken || report.sequence_retaken) << report.Describe();
  if (!report.sequence_retaken) {
    EXPECT_NE(report.Describe().find("4"), std::string::npos) << report.Describe();  // 1-based: frame 4
    EXPECT_NE(report.Describe().find("retaken"), std::string::npos) << report.Describe();
  }
  // Every capture is counted: the pass, the first frame's confirmation, at least one per retake.
  EXPECT_GE(report.captures, rig.scenario.sequence.FrameCount() + 1 + static_cast<int>(report.retaken.size()));
}

// A latency never measured (40 ms, no sync wait): every frame of the first pass shows an older
// pattern; the first frame's retake gives it away and the sequence is taken again, correctly.
TEST(FrameCheck, AProjectorLateOnEveryFrameGetsTheSequenceRetakenWithALongerWait) {
  CpuLoad load;
  LateRig rig(40ms, {}, 0);
  std::vector<std::vector<cv::Mat>> frames;
  CaptureReport report;
  ASSERT_TRUE(CaptureSequence(rig.devices, rig.scenario.sequence, CaptureOptions{}, &frames, nullptr, &report).ok());
  EXPECT_TRUE(report.sequence_retaken);
  EXPECT_GE(report.added_wait_ms, 40);
  EXPECT_TRUE(rig.Wrong(frames[0]).empty()) << rig.Wrong(frames[0]).size() << " frames show another pattern";
  EXPECT_NE(report.Describe().find("measure the latency"), std::string::npos) << report.Describe();
}

// A scan through the late projector: the frames it retook are in the result and its summary,
// and its points are those of the same scan on the immediate virtual scanner.
TEST(FrameCheck, AScanThroughALateProjectorGivesThePointsOfAnOnTimeOne) {
  LateRig rig(0ms, {5}, 2);
  const geometry::SensorCalibration sensor = geometry::SensorCalibration::FromRig(rig.scenario.rig);
  ScanResult late;
  ASSERT_TRUE(RunScan(rig.devices, rig.scenario.sequence, sensor, {}, nullptr, &late).ok());
  // Frame 6 retaken, or the whole sequence when the machine's load delayed the first frame too.
  EXPECT_TRUE(std::count(late.capture.retaken.begin(), late.capture.retaken.end(), 5) || late.capture.sequence_retaken)
      << late.capture.Describe();
  if (!late.capture.sequence_retaken) EXPECT_GE(late.summary.statistics.at("frames_retaken"), 1.0);
  EXPECT_TRUE(rig.Wrong(late.captures()).empty());
  // The same frames on time: each pattern recorded as visible, then captured (the feed's cache).
  std::vector<cv::Mat> direct;
  auto seq = std::make_shared<const patterns::PatternSequence>(rig.scenario.sequence);
  for (int i = 0; i < seq->FrameCount(); ++i) {
    rig.timeline->Record(seq, i);
    cv::Mat f;
    ASSERT_TRUE(rig.camera->Capture(&f).ok());
    ASSERT_EQ(rig.camera->Showed(f), i);
    direct.push_back(f);
  }
  ScanResult reference;
  ASSERT_TRUE(ProcessCaptures(direct, rig.scenario.sequence, sensor, {}, nullptr, &reference).ok());
  EXPECT_EQ(late.points, reference.points);
  EXPECT_FALSE(reference.capture.checked);  // frames given, not captured
}

// The check costs nothing where nothing can be late: the virtual scanner's projector is
// immediate, so no frame is retaken and nothing waits.
TEST(FrameCheck, AnImmediateProjectorIsNotChecked) {
  const sim::Scenario sc = testing_support::SmallScenario("plane500");
  devices::DeviceSet dev = devices::MakeVirtualDevices(sc);
  std::vector<std::vector<cv::Mat>> frames;
  CaptureReport report;
  ASSERT_TRUE(CaptureSequence(dev, sc.sequence, CaptureOptions{}, &frames, nullptr, &report).ok());
  EXPECT_FALSE(report.checked);
  EXPECT_TRUE(report.retaken.empty());
  EXPECT_EQ(report.captures, sc.sequence.FrameCount());  // one per frame, nothing confirmed
  // Bad options are refused naming the field.
  CaptureOptions bad;
  bad.check.min_change = 1.5;
  base::Status s = CaptureSequence(dev, sc.sequence, bad, &frames);
  EXPECT_NE(s.message().find("min_change"), std::string::npos) << s.ToString();
  bad = CaptureOptions{};
  bad.cameras = 2;
  s = CaptureSequence(dev, sc.sequence, bad, &frames);
  EXPECT_NE(s.message().find("2 cameras asked for, 1 open"), std::string::npos) << s.ToString();
}

}  // namespace
}  // namespace fringe::pipeline
