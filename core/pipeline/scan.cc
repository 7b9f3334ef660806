#include "core/pipeline/scan.h"

#include <chrono>
#include <cstdio>

#include "core/base/logging.h"

namespace fringe::pipeline {

using base::Status;
using Clock = std::chrono::steady_clock;

namespace {
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
}  // namespace

bool ScanOptions::Check(std::string* why) const {
  std::string w;
  if (!decode.Check(&w)) {
    if (why) *why = "decode." + w;
    return false;
  }
  if (!triangulation.Check(&w)) {
    if (why) *why = "triangulation." + w;
    return false;
  }
  if (filter_outliers && !outliers.Check(&w)) {
    if (why) *why = "outliers." + w;
    return false;
  }
  return true;
}

std::string ScanResult::BriefReport() const {
  const size_t px = static_cast<size_t>(cloud.width) * cloud.height;
  char buf[200];
  std::snprintf(buf, sizeof(buf), "%zu px, %zu points (%.2f%%), %zu faces, %.0f ms", px, points,
                px ? 100.0 * points / px : 0.0, mesh.faces.size(), timings.total_ms);
  return buf;
}

Status ProcessCaptures(const std::vector<cv::Mat>& frames, const patterns::PatternSequence& seq,
                       const geometry::RigCalibration& rig, const ScanOptions& opt,
                       base::JobContext* job, ScanResult* out,
                       std::shared_ptr<const reconstruct::Triangulator> tri) {
  std::string why;
  if (!opt.Check(&why)) return Status::InvalidArgument("scan options: " + why);
  const auto t0 = Clock::now();
  ScanResult r;
  if (job && !job->BeginStage("decode", 1)) return Status::Cancelled();
  FRINGE_RETURN_IF_ERROR(decode::DecodeSequence(seq, frames, opt.decode, &r.decoded));
  const auto t1 = Clock::now();
  if (job && !job->BeginStage("triangulate", 1)) return Status::Cancelled();
  if (!tri) {
    auto created = reconstruct::Triangulator::Create(rig, opt.triangulation);
    if (!created.ok()) return created.status();
    tri = *created;
  }
  FRINGE_RETURN_IF_ERROR(tri->Triangulate(r.decoded, &r.cloud, &r.depth));
  const auto t2 = Clock::now();
  if (opt.filter_outliers) {
    if (job && !job->BeginStage("filter", 1)) return Status::Cancelled();
    FRINGE_RETURN_IF_ERROR(mesh::RemoveStatisticalOutliers(opt.outliers, &r.cloud, &r.outliers_removed));
  }
  const auto t3 = Clock::now();
  r.points = r.cloud.CountValid();
  if (opt.make_mesh) {
    if (job && !job->BeginStage("mesh", 1)) return Status::Cancelled();
    mesh::OrganizedMeshOptions m = opt.meshing;
    if (!(m.focal_px > 0)) m.focal_px = 0.5 * (rig.camera.fx + rig.camera.fy);
    FRINGE_RETURN_IF_ERROR(mesh::MeshOrganized(r.cloud, m, &r.mesh));
  }
  const auto t4 = Clock::now();
  if (job && !job->Step()) return Status::Cancelled();
  r.timings.decode_ms = Ms(t0, t1);
  r.timings.triangulate_ms = Ms(t1, t2);
  r.timings.filter_ms = Ms(t2, t3);
  r.timings.mesh_ms = Ms(t3, t4);
  r.timings.total_ms = Ms(t0, t4);
  r.captures = frames;
  *out = std::move(r);
  return Status::Ok();
}

Status RunScan(devices::DeviceSet& dev, const patterns::PatternSequence& seq,
               const geometry::RigCalibration& rig, const ScanOptions& opt, base::JobContext* job,
               ScanResult* out) {
  if (!dev.camera || !dev.projector) return Status::InvalidArgument("scan: no camera or projector");
  const auto t0 = Clock::now();
  std::vector<cv::Mat> frames;
  const int n = seq.FrameCount();
  if (job && !job->BeginStage("capture", n)) return Status::Cancelled();
  for (int i = 0; i < n; ++i) {
    FRINGE_RETURN_IF_ERROR(dev.projector->Show(seq, i).WithContext("projector"));
    cv::Mat f;
    FRINGE_RETURN_IF_ERROR(dev.camera->Capture(&f).WithContext("camera"));
    frames.push_back(f);
    if (job && !job->Step("frame " + std::to_string(i + 1) + "/" + std::to_string(n)))
      return Status::Cancelled();
  }
  const double capture_ms = Ms(t0, Clock::now());
  ScanResult r;
  FRINGE_RETURN_IF_ERROR(ProcessCaptures(frames, seq, rig, opt, job, &r));
  r.timings.capture_ms = capture_ms;
  r.timings.total_ms += capture_ms;
  FRINGE_LOG(kInfo) << "scan: " << r.BriefReport();
  *out = std::move(r);
  return Status::Ok();
}

}  // namespace fringe::pipeline
