#include "ui/scan_controller.h"

#include <QMetaObject>
#include <chrono>
#include <cmath>
#include <vtkPolyData.h>

#include "ui/job_runner.h"
#include "ui/viz/scene_view.h"

namespace fringe::ui {


ScanController::ScanController(QObject* parent) : QObject(parent) {}

ScanController::~ScanController() {
  cancel();
  join();
}

void ScanController::join() {
  if (worker_.joinable()) worker_.join();
}

void ScanController::cancel() {
  if (auto job = job_) job->RequestStop();
}

bool ScanController::start(ScanRequest request) {
  if (busy_.exchange(true)) return false;
  join();
  job_ = MakeThrottledJob(this, [this](double f, const QString& stage) { emit progress(f, stage); });
  job_->SetPlan({{"capture", 6}, {"decode", 1}, {"triangulate", 1}, {"filter", 1}, {"mesh", 1}});
  auto job = job_;
  worker_ = std::thread([this, job, request = std::move(request)]() mutable {
    // The settle time is the core's (devices/sync.h), applied by PrepareScan.
    if (request.settle_ms > 0) request.plan.sync.settle_ms = request.settle_ms;
    auto prepared = pipeline::PrepareScan(request.plan);
    if (!prepared.ok()) {
      const QString m = QString::fromStdString(prepared.status().ToString());
      QMetaObject::invokeMethod(this, [this, m] {
        busy_ = false;
        emit failed(m);
      }, Qt::QueuedConnection);
      return;
    }
    devices::DeviceSet& dev = prepared->devices;
    if (request.wrap_projector) dev.projector = request.wrap_projector(dev.projector);
    auto result = std::make_shared<pipeline::ScanResult>();
    base::Status s = pipeline::RunPreparedScan(*prepared, job.get(), result.get());
    std::shared_ptr<ScanSnapshot> snap;
    if (s.ok() && !job->Cancelled()) {
      snap = std::make_shared<ScanSnapshot>();
      snap->name = request.name;
      snap->poly = viz::ToPolyData(pipeline::DisplayMesh(*result));
      snap->result = result;
      snap->color_mode = request.color_mode;
      snap->colored = viz::Colorize(snap->poly, static_cast<viz::ColorMode>(request.color_mode));
    }
    const bool was_cancelled = s.code() == base::StatusCode::kCancelled || job->Cancelled();
    const QString message = QString::fromStdString(s.ToString());
    QMetaObject::invokeMethod(this, [this, snap, was_cancelled, message] {
      busy_ = false;
      if (snap) emit finished(snap);
      else if (was_cancelled) emit cancelled();
      else emit failed(message);
    }, Qt::QueuedConnection);
  });
  return true;
}

}  // namespace fringe::ui
