#include "ui/scan_controller.h"

#include <QMetaObject>
#include <chrono>
#include <cmath>
#include <vtkPolyData.h>

#include "ui/worker.h"
#include "ui/viz/scene_view.h"

namespace fringe::ui {


ScanController::ScanController(QObject* parent) : QObject(parent), worker_(new Worker(this)) {
  connect(worker_, &Worker::progress, this, &ScanController::progress);
}

ScanController::~ScanController() {
  cancel();
  join();
}

void ScanController::join() { worker_->join(); }
void ScanController::cancel() { worker_->cancel(); }
bool ScanController::busy() const { return worker_->busy(); }

bool ScanController::start(ScanRequest request) {
  auto snap = std::make_shared<std::shared_ptr<ScanSnapshot>>();
  auto work = [snap, request = std::move(request)](base::JobContext* job) mutable -> base::Status {
    job->SetPlan({{"capture", 6}, {"decode", 1}, {"triangulate", 1}, {"filter", 1}, {"mesh", 1}});
    // The settle time is the core's (devices/sync.h), applied by PrepareScan.
    if (request.settle_ms > 0) request.plan.sync.settle_ms = request.settle_ms;
    auto prepared = pipeline::PrepareScan(request.plan);
    if (!prepared.ok()) return prepared.status();
    devices::DeviceSet& dev = prepared->devices;
    if (request.wrap_projector) dev.projector = request.wrap_projector(dev.projector);
    auto result = std::make_shared<pipeline::ScanResult>();
    const base::Status scanned = pipeline::RunPreparedScan(*prepared, job, result.get());
    if (job->Cancelled()) return base::Status::Cancelled();  // whatever the interrupted stage said
    FRINGE_RETURN_IF_ERROR(scanned);
    auto s = std::make_shared<ScanSnapshot>();
    s->name = request.name;
    s->poly = viz::ToPolyData(pipeline::DisplayMesh(*result));
    s->result = result;
    s->color_mode = request.color_mode;
    s->colored = viz::Colorize(s->poly, static_cast<viz::ColorMode>(request.color_mode));
    *snap = s;
    return base::Status::Ok();
  };
  return worker_->start(std::move(work), [this, snap](const base::Status& s) {
    if (s.ok() && *snap) emit finished(*snap);
    else if (s.code() == base::StatusCode::kCancelled) emit cancelled();
    else emit failed(QString::fromStdString(s.ToString()));
  });
}

}  // namespace fringe::ui
