#pragma once
// The one way the studio runs work off the GUI thread: scans, the live preview, Live 3D, saving
// and opening projects, imports and exports, the camera list, the calibration wizard's
// rendering, detection and solving. A Worker runs one job at a time on its own std::thread with
// a base::JobContext: progress throttled to ~10 Hz and delivered queued, `busyChanged(true)`
// only once a job has run ~150 ms (so quick jobs never flash a progress bar), cancel, restart
// (the running job is cancelled and the new one starts when it has ended, without the GUI
// waiting), and join on destruction. The work never touches widgets; `done` runs on the GUI
// thread with the job's status. A stream of results (preview frames, 3D frames) goes through a
// LatestSlot: the newest replaces an unread one, so a slow GUI drops frames instead of queueing.
//
//   worker->start([](base::JobContext* job) { return pipeline::SaveProject(dir, scans, &p, job); },
//                 [](const base::Status& s) { ... });
//
//   LatestSlot<Frame> slot(this, [this] { emit frameReady(); });   // GUI object
//   slot.publish(frame);                                           // worker thread
//   if (auto f = slot.take()) show(*f);                            // GUI thread, on frameReady

#include <QMetaObject>
#include <QObject>
#include <QTimer>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "core/base/job.h"

namespace fringe::ui {

/// A JobContext whose progress reports reach `receiver`'s thread queued, throttled to ~10 Hz (the
/// final report, fraction 1, always gets through).
std::shared_ptr<base::JobContext> MakeThrottledJob(QObject* receiver,
                                                   std::function<void(double fraction, const QString& stage)> report);

class Worker : public QObject {
  Q_OBJECT
 public:
  using Work = std::function<base::Status(base::JobContext*)>;
  using Done = std::function<void(const base::Status&)>;

  explicit Worker(QObject* parent = nullptr);
  ~Worker() override;

  /// Starts `work` on the worker thread; false (and nothing started) while a job runs.
  bool start(Work work, Done done = {});
  /// Cancels a running job and runs `work` once it has ended (at once when idle); a restart
  /// waiting for its turn is replaced. The GUI thread never waits for the old job.
  void restart(Work work, Done done = {});
  /// Asks the running job to stop at its next poll (its status becomes kCancelled) and drops a
  /// waiting restart. `on_cancel` functions registered for the job run here too (a projector's
  /// Interrupt, for a Show waiting on the GUI thread that waits here).
  void cancel();
  /// Registers `f` to run when the current job is cancelled (cleared when a job starts). Any thread.
  void onCancel(std::function<void()> f);
  bool busy() const { return busy_.load(); }
  /// Blocks until the worker has finished (queued `done` calls still arrive later, or never
  /// once the worker is gone).
  void join();

 signals:
  void progress(double fraction, const QString& stage);
  void busyChanged(bool shown);  ///< true ~150 ms after a job started, false when it ends

 private:
  struct Pending {
    Work work;
    Done done;
  };
  std::thread worker_;
  std::atomic<bool> busy_{false};
  std::shared_ptr<base::JobContext> job_;
  std::mutex cancel_mutex_;
  std::vector<std::function<void()>> on_cancel_;
  std::optional<Pending> pending_;
  QTimer show_timer_;
};

/// The newest value a worker published, for the GUI thread (see the file comment).
template <typename T>
class LatestSlot {
 public:
  /// `ready` runs queued on `receiver`'s thread once per publish that finds the slot untaken.
  LatestSlot(QObject* receiver, std::function<void()> ready) : receiver_(receiver), ready_(std::move(ready)) {}
  /// Any thread: replaces an unread value (counted as dropped).
  void publish(T value) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (value_) ++dropped_;
      value_ = std::move(value);
      if (notified_) return;
      notified_ = true;
    }
    auto ready = ready_;
    QMetaObject::invokeMethod(receiver_, [ready] { ready(); }, Qt::QueuedConnection);
  }
  /// The newest unread value, or nothing.
  std::optional<T> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    notified_ = false;
    std::optional<T> out = std::move(value_);
    value_.reset();
    return out;
  }
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    value_.reset();
    dropped_ = 0;
  }
  long dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

 private:
  QObject* receiver_;
  std::function<void()> ready_;
  mutable std::mutex mutex_;
  std::optional<T> value_;
  bool notified_ = false;
  long dropped_ = 0;
};

}  // namespace fringe::ui
