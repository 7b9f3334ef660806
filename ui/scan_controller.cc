#include "ui/scan_controller.h"

#include <QMetaObject>
#include <chrono>
#include <cmath>
#include <vtkPolyData.h>

#include "core/mesh/organized_mesh.h"
#include "ui/job_runner.h"
#include "ui/viz/scene_view.h"

namespace fringe::ui {

namespace {

// What the 3D view shows: the scan itself up to 400k triangles; denser organized scans are shown
// on every n-th row and column of the camera grid, n chosen to stay under that (software OpenGL
// needs ~1 s for the first frame of 2.6 M triangles, ~40 ms for 300k; exports use the full mesh).
geometry::TriangleMesh DisplayMesh(const pipeline::ScanResult& r, const pipeline::ScanOptions& options) {
  constexpr size_t kMaxFaces = 400000;
  if (r.mesh.faces.empty()) return geometry::TriangleMesh{r.cloud, {}, {}};
  if (r.mesh.faces.size() <= kMaxFaces || !r.cloud.organized()) return r.mesh;
  const int stride = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(r.mesh.faces.size()) / kMaxFaces)));
  geometry::PointCloud sub;
  sub.width = (r.cloud.width + stride - 1) / stride;
  sub.height = (r.cloud.height + stride - 1) / stride;
  const bool normals = !r.cloud.normals.empty(), colors = !r.cloud.colors.empty(), quality = !r.cloud.quality.empty();
  // Each display vertex is the first valid point of its stride x stride block, so single-pixel holes
  // (outliers the filter removed) do not punch stride-sized holes into the display mesh.
  const int w = r.cloud.width, h = r.cloud.height;
  auto pick = [&](int x0, int y0) {
    for (int y = y0; y < std::min(y0 + stride, h); ++y)
      for (int x = x0; x < std::min(x0 + stride, w); ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        if (geometry::PointCloud::IsValid(r.cloud.points[i])) return i;
      }
    return static_cast<size_t>(y0) * w + x0;
  };
  for (int y = 0; y < h; y += stride) {
    for (int x = 0; x < w; x += stride) {
      const size_t i = pick(x, y);
      sub.points.push_back(r.cloud.points[i]);
      if (normals) sub.normals.push_back(r.cloud.normals[i]);
      if (colors) sub.colors.push_back(r.cloud.colors[i]);
      if (quality) sub.quality.push_back(r.cloud.quality[i]);
    }
  }
  mesh::OrganizedMeshOptions m = options.meshing;
  const geometry::PinholeCamera* camera = r.setup.sensor.cameras.empty() ? nullptr : r.setup.sensor.cameras[0].Pinhole();
  if (!(m.focal_px > 0) && camera) m.focal_px = 0.5 * (camera->fx + camera->fy);
  m.focal_px /= stride;  // the subsampled grid's pixel footprint is `stride` times larger
  geometry::TriangleMesh out;
  if (!mesh::MeshOrganized(sub, m, &out).ok()) return r.mesh;
  return out;
}

}  // namespace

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
      snap->poly = viz::ToPolyData(DisplayMesh(*result, result->setup.options));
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
