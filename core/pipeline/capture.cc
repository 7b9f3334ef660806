#include "core/pipeline/capture.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "core/base/logging.h"
#include "core/pipeline/maps_io.h"

namespace fringe::pipeline {

using base::Status;

bool FrameCheckOptions::Check(std::string* why) const {
  auto fail = [&](const char* w) { return (why ? *why = w : "", false); };
  if (!std::isfinite(retake_wait_ms) || retake_wait_ms < 0 || retake_wait_ms > 10000)
    return fail("retake_wait_ms: must be in [0, 10000] ms");
  if (!std::isfinite(min_change) || min_change <= 0 || min_change >= 1) return fail("min_change: must be in (0, 1)");
  if (max_retakes < 1 || max_retakes > 20) return fail("max_retakes: must be in [1, 20]");
  return true;
}

std::string CaptureReport::Describe() const {
  std::string s;
  if (sequence_retaken)
    s = "the first pass did not follow the projector (its first frame showed what was on before, or no frame "
        "changed: the projector presents later than the sync wait): the sequence was captured again with " +
        std::to_string(static_cast<int>(std::lround(added_wait_ms))) + " ms more per frame; measure the latency";
  if (!retaken.empty()) {
    std::string list;
    for (size_t i = 0; i < retaken.size(); ++i) list += (i ? ", " : "") + std::to_string(retaken[i] + 1);
    if (!s.empty()) s += "; ";
    s += (retaken.size() == 1 ? "frame " : "frames ") + list + (retaken.size() == 1 ? " shows" : " show") +
         " an earlier pattern and " + (retaken.size() == 1 ? "was" : "were") + " retaken";
  }
  return s;
}

cv::Mat FrameThumbnail(const cv::Mat& frame) {
  cv::Mat grey;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4) cv::cvtColor(frame, grey, cv::COLOR_BGRA2GRAY);
  else grey = frame;
  const double scale = grey.depth() == CV_16U ? 1.0 / 65535 : grey.depth() == CV_8U ? 1.0 / 255 : 1.0;
  cv::Mat f;
  grey.convertTo(f, CV_32F, scale);
  // ~160 px across: enough to see a fringe pattern change, cheap at any camera size.
  const int step = std::max(1, std::min(f.cols, f.rows) / 128);
  if (step == 1) return f;
  cv::Mat small;
  cv::resize(f, small, cv::Size(std::max(1, f.cols / step), std::max(1, f.rows / step)), 0, 0, cv::INTER_AREA);
  return small;
}

double FrameChange(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty() || a.size() != b.size()) return 0;
  cv::Mat d;
  cv::absdiff(a, b, d);
  return cv::mean(d)[0];
}

namespace {

void SleepMs(double ms) {
  if (ms > 0) std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(ms * 1000)));
}

// What each frame projects, sampled on a grid over the projector (0..1), and the mean
// |P_i − P_j| between two frames: how much the light changes from one to the other.
class PatternSamples {
 public:
  explicit PatternSamples(const patterns::PatternSequence& seq) {
    const int n = seq.FrameCount();
    values_.assign(n, std::vector<float>(kGx * kGy));
    for (int i = 0; i < n; ++i)
      for (int y = 0; y < kGy; ++y)
        for (int x = 0; x < kGx; ++x)
          values_[i][y * kGx + x] = static_cast<float>(
              seq.Evaluate(i, (x + 0.5) * seq.projector_width / kGx, (y + 0.5) * seq.projector_height / kGy));
  }
  double Change(int i, int j) const {
    double s = 0;
    for (int k = 0; k < kGx * kGy; ++k) s += std::abs(values_[i][k] - values_[j][k]);
    return s / (kGx * kGy);
  }

 private:
  static constexpr int kGx = 96, kGy = 72;
  std::vector<std::vector<float>> values_;
};

// Patterns closer than this (mean |ΔP| < 2 % of full scale) tell nothing apart.
constexpr double kDistinct = 0.02;

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = static_cast<size_t>(q * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

std::string CameraFolderName(int camera, int cameras) {
  if (cameras == 2) return camera == 0 ? "left" : "right";
  return "cam" + std::to_string(camera);
}

class Capturer {
 public:
  Capturer(const devices::DeviceSet& dev, const patterns::PatternSequence& seq, const CaptureOptions& o,
           base::JobContext* job)
      : dev_(dev), seq_(seq), o_(o), job_(job), n_(seq.FrameCount()) {
    named_ = seq;
    named_.NameFiles();
    for (int c = 0; c < o.cameras; ++c) cameras_.push_back(dev.CameraAt(c));
    if (!o.keep_dir.empty()) {
      for (int c = 0; c < o.cameras; ++c)
        keep_.push_back(o.cameras == 1 ? std::filesystem::path(o.keep_dir)
                                       : std::filesystem::path(o.keep_dir) / CameraFolderName(c, o.cameras));
    }
  }

  Status Prepare() {
    for (const auto& k : keep_) {
      std::error_code ec;
      std::filesystem::create_directories(k, ec);
      if (ec) return Status::IoError(o_.keep_dir + ": cannot create the capture folder: " + ec.message());
    }
    return Status::Ok();
  }

  // Shows frame i, waits `extra_ms`, captures it with every camera.
  Status Take(int i, double extra_ms, std::vector<cv::Mat>* shot) {
    const std::string at = At(i);
    FRINGE_RETURN_IF_ERROR(dev_.projector->Show(seq_, i).WithContext("projector, " + at + Kept()));
    SleepMs(extra_ms);
    const Status captured = cameras_.size() == 1 ? cameras_[0]->Capture(&(*shot = {cv::Mat()})[0])
                                                 : devices::CaptureTogether(cameras_, shot);
    FRINGE_RETURN_IF_ERROR(captured.WithContext("camera, " + at + Kept()));
    for (const auto& f : *shot)
      if (f.empty()) return Status::IoError("camera, " + at + Kept() + ": an empty frame");
    ++captures_;
    return Status::Ok();
  }

  int captures() const { return captures_; }

  Status Keep(int i, const std::vector<cv::Mat>& shot) {
    if (keep_.empty()) return Status::Ok();
    const auto ref = named_.Frame(i);
    const std::string& file = named_.groups[ref.group].files[ref.index];
    for (size_t c = 0; c < keep_.size(); ++c) FRINGE_RETURN_IF_ERROR(WriteImageAtomically((keep_[c] / file).string(), shot[c]));
    return Status::Ok();
  }

  // One pass over the sequence with `extra_ms` after each Show.
  Status Pass(double extra_ms, std::vector<std::vector<cv::Mat>>* frames) {
    frames->assign(cameras_.size(), {});
    kept_ = 0;
    for (int i = 0; i < n_; ++i) {
      std::vector<cv::Mat> shot;
      FRINGE_RETURN_IF_ERROR(Take(i, extra_ms, &shot));
      FRINGE_RETURN_IF_ERROR(Keep(i, shot));
      for (size_t c = 0; c < shot.size(); ++c) (*frames)[c].push_back(shot[c]);
      kept_ = i + 1;
      if (job_ && !job_->Step(At(i))) return Status::Cancelled();
    }
    return Status::Ok();
  }

  Status Finish() {
    for (const auto& k : keep_) FRINGE_RETURN_IF_ERROR(named_.Save((k / "sequence.json").string()));
    return Status::Ok();
  }

  // The frame check on a captured pass: confirms the first frame, retakes frames that changed too
  // little. `*late` is set when the first frame's retake differed (the whole pass was late).
  Status Verify(double extra_ms, std::vector<std::vector<cv::Mat>>* frames, CaptureReport* report, bool* late) {
    *late = false;
    const size_t nc = frames->size();
    std::vector<std::vector<cv::Mat>> thumbs(nc);
    for (size_t c = 0; c < nc; ++c)
      for (const auto& f : (*frames)[c]) thumbs[c].push_back(FrameThumbnail(f));
    if (!patterns_) patterns_ = std::make_unique<PatternSamples>(seq_);
    const PatternSamples& p = *patterns_;
    // The yardstick: each camera's frame change per unit of pattern change between neighbours,
    // the largest ratio: frames showing an older pattern only pull ratios down, and they may be
    // all but one of a short sequence (a ratio too high only makes retakes that confirm).
    std::vector<double> gain(nc, 0.0), neighbour_change;
    for (int i = 1; i < n_; ++i) neighbour_change.push_back(p.Change(i, i - 1));
    for (size_t c = 0; c < nc; ++c) {
      std::vector<double> r;
      for (int i = 1; i < n_; ++i)
        if (neighbour_change[i - 1] > kDistinct) r.push_back(FrameChange(thumbs[c][i], thumbs[c][i - 1]) / neighbour_change[i - 1]);
      gain[c] = r.empty() ? 0.0 : *std::max_element(r.begin(), r.end());
    }
    // The first frame, against its own retake after the long wait.
    {
      std::vector<cv::Mat> again;
      FRINGE_RETURN_IF_ERROR(Take(0, extra_ms + o_.check.retake_wait_ms, &again));
      const double usual_change = Quantile(neighbour_change, 0.5);
      for (size_t c = 0; c < nc; ++c) {
        // A camera that saw no change through the whole pass (every frame taken before anything
        // new was visible) has no yardstick: then 1 % of full scale, far above a retake's noise.
        const double typical = gain[c] * usual_change;
        const double limit = std::max((1 - o_.check.min_change) * typical, 0.01);
        if (FrameChange(thumbs[c][0], FrameThumbnail(again[c])) > limit) {
          *late = true;
          return Status::Ok();
        }
        // No change through the whole pass although the patterns change: every frame may show
        // the first (a projector that did not follow), or the camera barely sees the projector.
        // The first pass is taken again with the longer wait; a second such pass is accepted as
        // what the camera sees (too little contrast: the decode says so).
        if (extra_ms == 0 && usual_change > kDistinct && typical < 0.01) {
          *late = true;
          return Status::Ok();
        }
      }
    }
    // Frame i is suspect when it looks like an earlier frame j whose pattern differs: it shows
    // that older pattern (a stale frame looks like the one before it, or like the last frame
    // before a hold-up when several queued behind it). Returns the pattern change to j.
    auto suspect = [&](int i) -> double {
      for (int j = i - 1; j >= 0; --j) {
        const double e = p.Change(i, j);
        if (!(e > kDistinct)) continue;
        for (size_t c = 0; c < nc; ++c)
          if (gain[c] > 0 && FrameChange(thumbs[c][i], thumbs[c][j]) < o_.check.min_change * gain[c] * e) return e;
      }
      return 0;
    };
    for (int i = 1; i < n_; ++i) {
      int tries = 0;
      for (double e = suspect(i); e > 0; e = suspect(i)) {
        if (tries == o_.check.max_retakes)
          return Status::IoError(At(i) + ": still shows an earlier pattern after " + std::to_string(tries) +
                                 " retakes " + std::to_string(static_cast<int>(o_.check.retake_wait_ms)) +
                                 " ms later; the projector presents later than that (measure the latency: fringe "
                                 "latency, or the studio's Devices > Measure latency)");
        ++tries;
        std::vector<cv::Mat> again;
        FRINGE_RETURN_IF_ERROR(Take(i, extra_ms + o_.check.retake_wait_ms, &again));
        bool differs = false;
        std::vector<cv::Mat> again_thumbs;
        for (size_t c = 0; c < nc; ++c) {
          again_thumbs.push_back(FrameThumbnail(again[c]));
          if (FrameChange(thumbs[c][i], again_thumbs[c]) > (1 - o_.check.min_change) * gain[c] * e) differs = true;
        }
        if (!differs) {  // the frame was right: the patterns differ little where the cameras look
          ++report->false_alarms;
          break;
        }
        for (size_t c = 0; c < nc; ++c) {
          (*frames)[c][i] = again[c];
          thumbs[c][i] = again_thumbs[c];
        }
        FRINGE_RETURN_IF_ERROR(Keep(i, again));
        if (report->retaken.empty() || report->retaken.back() != i) report->retaken.push_back(i);
      }
    }
    return Status::Ok();
  }

 private:
  std::string At(int i) const { return "frame " + std::to_string(i + 1) + "/" + std::to_string(n_); }
  std::string Kept() const {
    return o_.keep_dir.empty() ? "" : " (" + std::to_string(kept_) + " frames captured so far are in " + o_.keep_dir + ")";
  }

  const devices::DeviceSet& dev_;
  const patterns::PatternSequence& seq_;
  const CaptureOptions& o_;
  base::JobContext* job_;
  const int n_;
  patterns::PatternSequence named_;
  std::vector<devices::Camera*> cameras_;
  std::vector<std::filesystem::path> keep_;
  std::unique_ptr<PatternSamples> patterns_;
  int kept_ = 0;
  int captures_ = 0;
};

}  // namespace

Status CaptureSequence(const devices::DeviceSet& dev, const patterns::PatternSequence& sequence,
                       const CaptureOptions& options, std::vector<std::vector<cv::Mat>>* frames, base::JobContext* job,
                       CaptureReport* report) {
  frames->clear();
  CaptureReport local;
  CaptureReport& rep = report ? *report : local;
  rep = CaptureReport{};
  if (!dev.projector) return Status::InvalidArgument("capture: no projector");
  if (options.cameras < 1) return Status::InvalidArgument("capture: no camera asked for");
  if (dev.CameraCount() < static_cast<size_t>(options.cameras))
    return Status::InvalidArgument("capture: " + std::to_string(options.cameras) + " cameras asked for, " +
                                   std::to_string(dev.CameraCount()) + " open");
  std::string why;
  if (options.check.enabled && !options.check.Check(&why)) return Status::InvalidArgument("frame check: " + why);
  Capturer capturer(dev, sequence, options, job);
  FRINGE_RETURN_IF_ERROR(capturer.Prepare());
  double extra_ms = 0;
  FRINGE_RETURN_IF_ERROR(capturer.Pass(extra_ms, frames));
  rep.checked = options.check.enabled && !dev.projector->Immediate() && sequence.FrameCount() > 1;
  if (rep.checked) {
    bool late = false;
    FRINGE_RETURN_IF_ERROR(capturer.Verify(extra_ms, frames, &rep, &late));
    if (late) {
      rep.sequence_retaken = true;
      extra_ms = options.check.retake_wait_ms;
      rep.added_wait_ms = extra_ms;
      FRINGE_LOG(kWarning) << "capture: the first frame showed the pattern before; capturing again with "
                           << extra_ms << " ms more per frame";
      if (job && !job->BeginStage("capture again", sequence.FrameCount())) return Status::Cancelled();
      FRINGE_RETURN_IF_ERROR(capturer.Pass(extra_ms, frames));
      FRINGE_RETURN_IF_ERROR(capturer.Verify(extra_ms, frames, &rep, &late));
      if (late)
        return Status::IoError("capture: the first frame still changes " +
                               std::to_string(static_cast<int>(2 * options.check.retake_wait_ms)) +
                               " ms after it was shown: the scene moves, or the projector presents later than that "
                               "(measure the latency: fringe latency, or the studio's Devices > Measure latency)");
    }
    if (!rep.retaken.empty() || rep.sequence_retaken) FRINGE_LOG(kWarning) << "capture: " << rep.Describe();
  }
  rep.captures = capturer.captures();
  return capturer.Finish();
}

}  // namespace fringe::pipeline
