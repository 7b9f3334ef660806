#pragma once
// Aravis's GigE Vision fake camera, fed with pictures of our choosing: a real GenICam camera on
// the loopback network (discovery, control channel, GVSP stream, software trigger) whose sensor
// sees what a callback says. With VirtualSceneFeed it sees the virtual scanner's scene lit by
// what a TimelineProjector showed, optionally late by an injected delay — so a scan through
// Aravis can be checked against the ground truth like the virtual device.
//
// Run it where discovery stays local: `unshare -n` with only `lo` up (tests do this).
//
//   auto timeline = std::make_shared<ShownTimeline>(30ms);               // projector lag
//   VirtualSceneFeed feed(scenario, timeline);
//   auto fake = FakeGigECamera::Start("FS01", w, h, feed.Source());
//   auto cam = AravisCamera::Open(fake.value()->id());

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/devices/device.h"
#include "core/devices/sync.h"
#include "core/sim/presets.h"

namespace fringe::devices {

class FakeGigECamera {
 public:
  /// What the sensor sees at `t` (steady clock), CV_8UC1 or CV_16UC1 of the fake's size.
  using Source = std::function<cv::Mat(std::chrono::steady_clock::time_point t)>;
  /// Starts the fake camera on 127.0.0.1 with serial `serial` (at most 15 characters) and a
  /// `width`×`height` sensor. Fails when Aravis is missing or the GVCP port is taken.
  static base::StatusOr<std::unique_ptr<FakeGigECamera>> Start(const std::string& serial, int width, int height,
                                                               Source source);
  ~FakeGigECamera();  ///< stops answering: an open camera loses its control channel
  std::string id() const { return "Aravis-Fake-" + serial_; }
  int frames_sent() const;

  struct Impl;

 private:
  FakeGigECamera() = default;
  std::string serial_;
  std::unique_ptr<Impl> impl_;
};

/// The virtual scanner as a camera sensor: renders `scenario` under the pattern `timeline` says
/// is visible (black before anything is shown). Renderings are cached per frame; each rendered
/// frame's index is logged for tests ("which pattern did frame k show?").
class VirtualSceneFeed {
 public:
  VirtualSceneFeed(const sim::Scenario& scenario, std::shared_ptr<ShownTimeline> timeline);
  FakeGigECamera::Source Source();
  /// Renders every frame of `sequence` now, so the feed answers a trigger without delay.
  void Prime(const patterns::PatternSequence& sequence);
  /// The pattern index seen by each frame since the last ClearLog (−1: nothing shown yet).
  std::vector<int> Log() const;
  void ClearLog();
  int width() const;
  int height() const;

 private:
  cv::Mat Render(const ShownTimeline::Entry& e);
  std::shared_ptr<const sim::VirtualRig> rig_;
  std::shared_ptr<ShownTimeline> timeline_;
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, cv::Mat> cache_;
  std::vector<int> log_;
};

}  // namespace fringe::devices
