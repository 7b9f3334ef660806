#pragma once
// Long work as a Job: progress reporting and cancellation, independent of threads.
// A Job runs synchronously in tests and the CLI; the GUI runs the same call on a worker thread
// and forwards progress (throttled) to the UI.
//
//   base::JobContext job([](const base::Progress& p) { std::cout << p.fraction; return true; });
//   job.SetStage("decode", 3);      // three steps in this stage
//   for (...) { if (!job.Step()) return Status::Cancelled(); }

#include <atomic>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/base/status.h"

namespace fringe::base {

struct Progress {
  double fraction = 0.0;  ///< overall, 0..1
  std::string stage;      ///< e.g. "capture", "decode", "mesh"
  std::string message;    ///< optional detail
};

/// Returns false to cancel.
using ProgressCallback = std::function<bool(const Progress&)>;

/// Progress + cancellation for one job. Stages are weighted equally unless weights are given.
/// Thread-safe: RequestStop() and Cancelled() may be called from any thread.
class JobContext {
 public:
  JobContext() = default;
  explicit JobContext(ProgressCallback callback) : callback_(std::move(callback)) {}

  /// Declares the stages of the job with relative weights (e.g. {"capture",1},{"decode",2}).
  void SetPlan(std::initializer_list<std::pair<const char*, double>> stages);
  /// Starts a stage with `steps` steps. Stages not in the plan get no weight.
  bool BeginStage(const std::string& stage, int steps, const std::string& message = "");
  /// Completes one step of the current stage; returns false when the job should stop.
  bool Step(const std::string& message = "");
  /// Asks the job to stop at its next poll (e.g. from a Cancel button).
  void RequestStop() { stop_ = true; }
  /// True after RequestStop() or once a progress callback returned false.
  bool Cancelled() const { return stop_.load(); }
  double fraction() const { return fraction_; }

 private:
  bool Report(const std::string& message);

  ProgressCallback callback_;
  std::atomic<bool> stop_{false};
  std::vector<std::pair<std::string, double>> plan_;
  double stage_start_ = 0.0, stage_weight_ = 0.0, fraction_ = 0.0;
  int steps_ = 1, step_ = 0;
  std::string stage_;
};

}  // namespace fringe::base
