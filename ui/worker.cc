#include "ui/job_runner.h"

#include <QMetaObject>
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

JobRunner::JobRunner(QObject* parent) : QObject(parent) {
  show_timer_.setSingleShot(true);
  show_timer_.setInterval(150);
  connect(&show_timer_, &QTimer::timeout, this, [this] {
    if (busy_) emit busyChanged(true);
  });
}

JobRunner::~JobRunner() {
  cancel();
  join();
}

void JobRunner::join() {
  if (worker_.joinable()) worker_.join();
}

void JobRunner::cancel() {
  if (auto job = job_) job->RequestStop();
}

bool JobRunner::start(Work work, Done done) {
  if (busy_.exchange(true)) return false;
  join();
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
    }, Qt::QueuedConnection);
  });
  return true;
}

}  // namespace fringe::ui
