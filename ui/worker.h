#pragma once
// The one way the studio runs long work other than scans (saving and opening projects, the
// calibration wizard's rendering, detection and solving): a worker std::thread per job with a
// base::JobContext, progress throttled to ~10 Hz and delivered queued, `busyChanged(true)` only
// once a job has run ~150 ms (so quick jobs never flash a progress bar), cancel, and join on
// destruction. Modelled on ScanController. The work never touches widgets; `done` runs on the GUI
// thread with the job's status.
//
//   runner->start([](base::JobContext* job) { return pipeline::SaveProject(dir, scans, &p, job); },
//                 [](const base::Status& s) { ... });

#include <QObject>
#include <QTimer>

#include <atomic>
#include <functional>
#include <memory>
#include <thread>

#include "core/base/job.h"

namespace fringe::ui {

/// A JobContext whose progress reports reach `receiver`'s thread queued, throttled to ~10 Hz (the
/// final report, fraction 1, always gets through). Shared by JobRunner and ScanController.
std::shared_ptr<base::JobContext> MakeThrottledJob(QObject* receiver,
                                                   std::function<void(double fraction, const QString& stage)> report);

class JobRunner : public QObject {
  Q_OBJECT
 public:
  using Work = std::function<base::Status(base::JobContext*)>;
  using Done = std::function<void(const base::Status&)>;

  explicit JobRunner(QObject* parent = nullptr);
  ~JobRunner() override;

  /// Starts `work` on a worker thread; false (and nothing started) while a job runs.
  bool start(Work work, Done done);
  /// Asks the running job to stop at its next poll (its status becomes kCancelled).
  void cancel();
  bool busy() const { return busy_.load(); }
  /// Blocks until the worker has finished (queued `done` calls still arrive later, or never
  /// once the runner is gone).
  void join();

 signals:
  void progress(double fraction, const QString& stage);
  void busyChanged(bool shown);  ///< true ~150 ms after a job started, false when it ends

 private:
  std::thread worker_;
  std::atomic<bool> busy_{false};
  std::shared_ptr<base::JobContext> job_;
  QTimer show_timer_;
};

}  // namespace fringe::ui
