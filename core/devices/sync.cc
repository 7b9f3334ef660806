#include "core/devices/sync.h"

#include <cmath>
#include <cstdio>
#include <thread>

namespace fringe::devices {
using base::Status;

namespace {

void SleepMs(double ms) {
  if (ms > 0) std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(ms * 1000)));
}

class SyncedProjector : public Projector {
 public:
  SyncedProjector(std::shared_ptr<Projector> inner, SyncOptions o) : inner_(std::move(inner)), o_(o) {}
  int Width() const override { return inner_->Width(); }
  int Height() const override { return inner_->Height(); }
  Status Show(const patterns::PatternSequence& s, int i) override {
    FRINGE_RETURN_IF_ERROR(inner_->Show(s, i));
    SleepMs(o_.latency_ms + o_.settle_ms);
    return Status::Ok();
  }
  void Interrupt() override { inner_->Interrupt(); }
  bool Immediate() const override { return inner_->Immediate(); }

 private:
  std::shared_ptr<Projector> inner_;
  SyncOptions o_;
};

// Mean level of a frame as a fraction of full scale.
double MeanLevel(const cv::Mat& frame) {
  cv::Mat grey = frame;
  const cv::Scalar m = cv::mean(grey);
  double v = 0;
  for (int c = 0; c < grey.channels(); ++c) v += m[c];
  v /= std::max(1, grey.channels());
  return v / (grey.depth() == CV_16U ? 65535.0 : 255.0);
}

}  // namespace

bool SyncOptions::Check(std::string* why) const {
  auto bad = [](double v) { return !std::isfinite(v) || v < 0 || v > 10000; };
  if (bad(latency_ms)) return (why ? *why = "latency_ms: must be in [0, 10000] ms" : "", false);
  if (bad(settle_ms)) return (why ? *why = "settle_ms: must be in [0, 10000] ms" : "", false);
  return true;
}

std::shared_ptr<Projector> MakeSyncedProjector(std::shared_ptr<Projector> inner, SyncOptions options) {
  if (options.latency_ms + options.settle_ms <= 0) return inner;
  return std::make_shared<SyncedProjector>(std::move(inner), options);
}

double WholeRefreshExposureUs(double exposure_us, double refresh_hz) {
  if (!(refresh_hz > 0) || !(exposure_us > 0)) return exposure_us;
  const double period_us = 1e6 / refresh_hz;
  const double periods = std::ceil(exposure_us / period_us - 1e-6);
  return std::max(1.0, periods) * period_us;
}

void RoundExposureToRefresh(double refresh_hz, CameraSettings* settings, std::vector<std::string>* notes) {
  if (!settings->exposure_us || !(refresh_hz > 0)) return;
  const double wanted = *settings->exposure_us;
  const double rounded = WholeRefreshExposureUs(wanted, refresh_hz);
  if (rounded == wanted) return;
  settings->exposure_us = rounded;
  if (notes) {
    char text[200];
    const double periods = std::round(rounded * refresh_hz / 1e6);
    std::snprintf(text, sizeof text, "exposure_us: %g rounded up to %.0f refresh period%s of the %g Hz projector: %.0f",
                  wanted, periods, periods == 1 ? "" : "s", refresh_hz, rounded);
    notes->push_back(text);
  }
}

bool LatencyOptions::Check(std::string* why) const {
  if (!(step_ms >= 0.1 && step_ms <= 100)) return (why ? *why = "step_ms: must be in [0.1, 100] ms" : "", false);
  if (!(max_ms >= step_ms && max_ms <= 5000)) return (why ? *why = "max_ms: must be in [step_ms, 5000] ms" : "", false);
  if (transitions < 2 || transitions > 1000) return (why ? *why = "transitions: must be in [2, 1000]" : "", false);
  return true;
}

base::StatusOr<LatencyResult> MeasureLatency(Projector& projector, Camera& camera,
                                             const LatencyOptions& o, base::JobContext* job) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidArgument("latency: " + why);
  patterns::PatternSequence flash;
  flash.projector_width = projector.Width();
  flash.projector_height = projector.Height();
  flash.groups.resize(2);
  flash.groups[0].type = patterns::GroupType::kBlack;
  flash.groups[1].type = patterns::GroupType::kWhite;
  constexpr int kBlack = 0, kWhite = 1;

  LatencyResult r;
  auto capture_level = [&](double* level) -> Status {
    cv::Mat f;
    FRINGE_RETURN_IF_ERROR(camera.Capture(&f).WithContext("camera"));
    ++r.captures;
    *level = MeanLevel(f);
    return Status::Ok();
  };
  // Reference levels, each after the longest wait.
  FRINGE_RETURN_IF_ERROR(projector.Show(flash, kBlack).WithContext("projector"));
  SleepMs(o.max_ms);
  FRINGE_RETURN_IF_ERROR(capture_level(&r.dark_level));
  FRINGE_RETURN_IF_ERROR(projector.Show(flash, kWhite).WithContext("projector"));
  SleepMs(o.max_ms);
  FRINGE_RETURN_IF_ERROR(capture_level(&r.bright_level));
  if (r.bright_level - r.dark_level < 0.08)
    return Status::NoSignal("latency: the camera does not see the projector (black " +
                            std::to_string(r.dark_level) + ", white " + std::to_string(r.bright_level) +
                            " of full scale); point it at the projected area and open the aperture");
  const double threshold = 0.5 * (r.dark_level + r.bright_level);

  int shown = kWhite;
  auto steady_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  int64_t shown_at = steady_ns();  // when the last Show() returned
  auto show = [&](int level) -> Status {
    FRINGE_RETURN_IF_ERROR(projector.Show(flash, level).WithContext("projector"));
    shown_at = steady_ns();
    shown = level;
    return Status::Ok();
  };
  auto is_level = [&](double level, int expected) { return (level > threshold) == (expected == kWhite); };

  // An upper bound first. With only two levels, a frame taken before the previous change became
  // visible shows the level of two changes ago — the same as the new one — and would pass. So
  // every change starts from a level the camera has been seen to show: change, then capture
  // until the new level appears; the time until that capture returned bounds the latency.
  double bound_ms = 0;
  for (int level : {kBlack, kWhite}) {
    FRINGE_RETURN_IF_ERROR(show(level));
    for (;;) {
      double seen = 0;
      FRINGE_RETURN_IF_ERROR(capture_level(&seen));
      const double elapsed_ms = (steady_ns() - shown_at) * 1e-6;
      if (is_level(seen, level)) {
        bound_ms = std::max(bound_ms, elapsed_ms);
        break;
      }
      if (elapsed_ms > o.max_ms)
        return Status::NoSignal("latency: frames still show the previous pattern after " + std::to_string(o.max_ms) +
                                " ms (is the camera triggered by something else?)");
      if (job && job->Cancelled()) return Status::Cancelled();
    }
  }
  r.bound_ms = bound_ms;
  // Each change below waits until the previous one is at least that old (plus jitter), so the
  // level before it is the one the camera sees when the new one is not yet visible.
  const double hold_ms = bound_ms + 2 * o.step_ms;

  // Frames that still showed the previous level, latest exposure after its Show (cameras that
  // time-stamp their exposures): the latency is at least that, whatever the trigger delay was.
  double latest_old_ms = -1;
  // True when every one of `transitions` changes is seen after waiting `wait_ms`.
  auto all_in_time = [&](double wait_ms, bool* in_time) -> Status {
    *in_time = true;
    for (int t = 0; t < o.transitions; ++t) {
      SleepMs(hold_ms - (steady_ns() - shown_at) * 1e-6);
      const int next = shown == kWhite ? kBlack : kWhite;
      FRINGE_RETURN_IF_ERROR(show(next));
      const int64_t changed_at = shown_at;
      SleepMs(wait_ms);
      double level = 0;
      FRINGE_RETURN_IF_ERROR(capture_level(&level));
      if (!is_level(level, next)) {
        const int64_t exposed = camera.LastFrameInfo().exposure_steady_ns;
        if (exposed > changed_at) latest_old_ms = std::max(latest_old_ms, (exposed - changed_at) * 1e-6);
        *in_time = false;
        return Status::Ok();
      }
    }
    return Status::Ok();
  };

  const int max_steps = static_cast<int>(std::floor(o.max_ms / o.step_ms));
  if (job && !job->BeginStage("latency", 2 * static_cast<int>(std::log2(max_steps + 1)) + 2))
    return Status::Cancelled();
  auto step = [&](double d) { return !job || job->Step("waiting " + std::to_string(static_cast<int>(d)) + " ms"); };
  // The bound passes (grow it if trigger jitter says otherwise), then bisect below it.
  int lo = -1;  // fails (−1: none tried)
  int hi = std::min(max_steps, static_cast<int>(std::ceil(bound_ms / o.step_ms)));  // passes
  for (;;) {
    bool ok = false;
    FRINGE_RETURN_IF_ERROR(all_in_time(hi * o.step_ms, &ok));
    if (!step(hi * o.step_ms)) return Status::Cancelled();
    if (ok) break;
    lo = hi;
    if (hi >= max_steps)
      return Status::NoSignal("latency: frames still show the previous pattern after " +
                              std::to_string(o.max_ms) + " ms (is the camera triggered by something else?)");
    hi = std::min(max_steps, std::max(1, 2 * hi));
  }
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    bool ok = false;
    FRINGE_RETURN_IF_ERROR(all_in_time(mid * o.step_ms, &ok));
    if (!step(mid * o.step_ms)) return Status::Cancelled();
    (ok ? hi : lo) = mid;
  }
  // Confirm the answer once more: a lucky run of transitions must not decide it.
  for (;;) {
    bool ok = false;
    FRINGE_RETURN_IF_ERROR(all_in_time(hi * o.step_ms, &ok));
    if (ok) break;
    if (++hi > max_steps) return Status::NoSignal("latency: no stable delay up to " + std::to_string(o.max_ms) + " ms");
  }
  r.latency_ms = hi * o.step_ms;
  // A camera that answered triggers late during the measurement hides part of the latency; its
  // time stamps show it (an old frame exposed N ms after Show means the latency exceeds N ms).
  if (latest_old_ms > r.latency_ms) r.latency_ms = std::ceil(latest_old_ms / o.step_ms) * o.step_ms;
  return r;
}

void ShownTimeline::Record(std::shared_ptr<const patterns::PatternSequence> sequence, int index) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.push_back({Clock::now(), std::move(sequence), index});
  while (entries_.size() > 64) entries_.pop_front();
}

ShownTimeline::Entry ShownTimeline::VisibleAt(Clock::time_point t) const {
  std::lock_guard<std::mutex> lock(mutex_);
  Entry visible;
  for (const auto& e : entries_) {
    if (e.at + delay_ <= t) visible = e;
  }
  return visible;
}

void ShownTimeline::set_delay(std::chrono::microseconds d) {
  std::lock_guard<std::mutex> lock(mutex_);
  delay_ = d;
}

Status TimelineProjector::Show(const patterns::PatternSequence& sequence, int index) {
  if (sequence.projector_width != width_ || sequence.projector_height != height_)
    return Status::BadInput("pattern is " + std::to_string(sequence.projector_width) + "x" +
                            std::to_string(sequence.projector_height) + " but the projector is " +
                            std::to_string(width_) + "x" + std::to_string(height_));
  if (index < 0 || index >= sequence.FrameCount()) return Status::InvalidArgument("frame index out of range");
  // A copy per Show: the caller may reuse its sequence object for another pattern.
  timeline_->Record(std::make_shared<const patterns::PatternSequence>(sequence), index);
  return Status::Ok();
}

}  // namespace fringe::devices
