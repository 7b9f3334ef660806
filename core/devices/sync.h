#pragma once
// Keeping projector and camera in step.
//
// A projector's Show() returns when the frame was handed to the display (the studio's projector
// window counts presented frame swaps). Light reaches the camera later: the display pipeline,
// the projector's own processing and the camera's trigger delay add up to a latency that
// MeasureLatency finds with a flashing pattern. SyncedProjector waits that latency plus a settle
// time after each Show, so that a Capture that follows only ever sees the new pattern.
//
//   auto m = MeasureLatency(*devs.projector, *devs.camera, {}, job);      // e.g. 31 ms
//   devs.projector = MakeSyncedProjector(devs.projector, {m->latency_ms, 5.0});

#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>

#include "core/base/job.h"
#include "core/devices/device.h"

namespace fringe::devices {

struct SyncOptions {
  double latency_ms = 0;  ///< measured projector→camera delay (MeasureLatency)
  double settle_ms = 0;   ///< extra wait after the latency (the projector's own fade)
  bool Check(std::string* why) const;
};

/// A projector whose Show() returns `latency_ms + settle_ms` after `inner` presented the frame.
std::shared_ptr<Projector> MakeSyncedProjector(std::shared_ptr<Projector> inner, SyncOptions options);

/// The exposure rounded up to whole refresh periods of a `refresh_hz` display (an exposure that
/// covers part of a period sees a varying share of a DLP's bit planes or an LCD's update). 0 Hz
/// leaves it as is.
double WholeRefreshExposureUs(double exposure_us, double refresh_hz);
/// Rounds `settings->exposure_us` (when set) with WholeRefreshExposureUs and notes the change
/// ("exposure_us: 20000 rounded up to 2 refresh periods of the 60 Hz projector: 33333").
void RoundExposureToRefresh(double refresh_hz, CameraSettings* settings, std::vector<std::string>* notes);

struct LatencyOptions {
  double step_ms = 2;     ///< the delay grows in these steps
  double max_ms = 500;    ///< give up above this
  int transitions = 8;    ///< dark→bright and bright→dark changes that must all be seen in time
  bool Check(std::string* why) const;
};

struct LatencyResult {
  double latency_ms = 0;  ///< smallest wait after Show() at which every frame showed the new level
  double bound_ms = 0;    ///< upper bound: a change to the first frame showing it, from a settled level
  double dark_level = 0, bright_level = 0;  ///< mean camera level of the black and white frames
  int captures = 0;
  /// The settle time to use: the latency plus a margin of two steps (trigger jitter).
  double RecommendedWaitMs(const LatencyOptions& o) const { return latency_ms + 2 * o.step_ms; }
  /// The waits a scan uses from this measurement, the one meaning of SyncOptions every writer of a
  /// project keeps: `latency_ms` the measured delay, `settle_ms` the margin (RecommendedWaitMs −
  /// latency), so a scan waits RecommendedWaitMs after each pattern.
  SyncOptions Sync(const LatencyOptions& o) const { return {latency_ms, RecommendedWaitMs(o) - latency_ms}; }
};

/// Flashes black and white on `projector` and captures after a wait until every one of
/// `transitions` changes is seen in time; the result is the smallest such wait (a multiple of
/// step_ms). First it bounds the latency: from a level the camera has been seen to show, it
/// changes the level and captures until the new one appears. Every later change waits until the
/// previous one is older than that bound, so a frame taken too early shows the previous level —
/// with only two levels, a frame of the change before that would show the new level and pass.
/// The wait is then bisected below the bound and confirmed by one more run. With a camera that
/// time-stamps its exposures (FrameInfo::exposure_steady_ns) the result is also at least the
/// latest exposure after Show() that still saw the previous level, so trigger delays during the
/// measurement cannot make it too short. Fails with kNoSignal when the camera does not see the
/// projector (bright and dark differ by less than 8 % of full scale) and when no delay up to
/// max_ms works.
base::StatusOr<LatencyResult> MeasureLatency(Projector& projector, Camera& camera,
                                             const LatencyOptions& options, base::JobContext* job);

/// What a projector showed when: a history of Show() calls on the steady clock. A simulated
/// camera reads it to see the pattern that was visible at a given moment with a given delay
/// (the fake GigE camera in tests, fed by the virtual scanner).
class ShownTimeline {
 public:
  using Clock = std::chrono::steady_clock;
  struct Entry {
    Clock::time_point at;
    std::shared_ptr<const patterns::PatternSequence> sequence;
    int index = -1;
  };
  explicit ShownTimeline(std::chrono::microseconds delay = {}) : delay_(delay) {}
  void Record(std::shared_ptr<const patterns::PatternSequence> sequence, int index);
  /// What is visible at `t`: the last entry shown at or before t − delay (index −1 if none).
  Entry VisibleAt(Clock::time_point t) const;
  void set_delay(std::chrono::microseconds d);

 private:
  mutable std::mutex mutex_;
  std::chrono::microseconds delay_;
  std::deque<Entry> entries_;
};

/// A projector that only records what it shows on a timeline (and checks sizes like a screen).
class TimelineProjector : public Projector {
 public:
  TimelineProjector(int width, int height, std::shared_ptr<ShownTimeline> timeline)
      : width_(width), height_(height), timeline_(std::move(timeline)) {}
  int Width() const override { return width_; }
  int Height() const override { return height_; }
  base::Status Show(const patterns::PatternSequence& sequence, int index) override;

 private:
  int width_, height_;
  std::shared_ptr<ShownTimeline> timeline_;
};


}  // namespace fringe::devices
