#include "ui/worker.h"

#include <chrono>

namespace fringe::ui {

std::shared_ptr<base::JobContext> MakeThrottledJob(QObject* receiver,
                                                   std::function<void(double, const QString&)> report) {
  auto last = std::make_shared<std::chrono::steady_clock::time_point>();
  return std::make_shared<base::JobContext>([receiver, last, report](const base::Progress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (now - *last > std::chrono::milliseconds(100) || p.fraction >= 1.0) {
      *last = now;
      const double f = p.fraction;
      const QString stage = QString::fromStdString(p.stage);
      QMetaObject::invokeMethod(receiver, [report, f, stage] { report(f, stage); }, Qt::QueuedConnection);
    }
    return true;
  });
}

Worker::Worker(QObject* parent) : QObject(parent) {
  show_timer_.setSingleShot(true);
  show_timer_.setInterval(150);
  connect(&show_timer_, &QTimer::timeout, this, [this] {
    if (busy_) emit busyChanged(true);
  });
}

Worker::~Worker() {
  cancel();
  join();
}

void Worker::join() {
  if (worker_.joinable()) worker_.join();
}

void Worker::onCancel(std::function<void()> f) {
  std::lock_guard<std::mutex> lock(cancel_mutex_);
  on_cancel_.push_back(std::move(f));
}

void Worker::cancel() {
  pending_.reset();
  if (auto job = job_) job->RequestStop();
  std::vector<std::function<void()>> calls;
  {
    std::lock_guard<std::mutex> lock(cancel_mutex_);
    calls = on_cancel_;
  }
  for (auto& f : calls) f();
}

void Worker::restart(Work work, Done done) {
  if (!busy_) {
    start(std::move(work), std::move(done));
    return;
  }
  cancel();
  pending_ = Pending{std::move(work), std::move(done)};
}

bool Worker::start(Work work, Done done) {
  if (busy_.exchange(true)) return false;
  join();
  {
    std::lock_guard<std::mutex> lock(cancel_mutex_);
    on_cancel_.clear();
  }
  job_ = MakeThrottledJob(this, [this](double f, const QString& stage) { emit progress(f, stage); });
  show_timer_.start();
  auto job = job_;
  worker_ = std::thread([this, job, work = std::move(work), done = std::move(done)]() mutable {
    base::Status s;
    try {
      s = work(job.get());
    } catch (const std::exception& e) {
      s = base::Status(base::StatusCode::kUnsupported, std::string("internal error: ") + e.what());
    }
    if (job->Cancelled() && s.ok()) s = base::Status::Cancelled();
    QMetaObject::invokeMethod(this, [this, s, done = std::move(done)] {
      busy_ = false;
      show_timer_.stop();
      emit busyChanged(false);
      if (done) done(s);
      if (pending_) {  // a restart waited for this job to end
        Pending next = std::move(*pending_);
        pending_.reset();
        start(std::move(next.work), std::move(next.done));
      }
    }, Qt::QueuedConnection);
  });
  return true;
}

}  // namespace fringe::ui
