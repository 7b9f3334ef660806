#include "core/pipeline/scan.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <cstdio>

#include "core/base/logging.h"
#include "core/pipeline/maps_io.h"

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
  if (!stereo_phase.Check(&w)) {
    if (why) *why = "stereo_phase." + w;
    return false;
  }
  if (!stereo_visibility.Check(&w)) {
    if (why) *why = "stereo_visibility." + w;
    return false;
  }
  if (!frame_check.Check(&w)) {
    if (why) *why = "frame_check." + w;
    return false;
  }
  return true;
}

size_t ScanResult::MemoryBytes() const {
  auto mat = [](const cv::Mat& m) { return m.empty() ? size_t{0} : m.total() * m.elemSize(); };
  auto cloud_bytes = [](const geometry::PointCloud& c) {
    return c.points.capacity() * sizeof(c.points[0]) + c.normals.capacity() * sizeof(c.normals[0]) +
           c.colors.capacity() * sizeof(c.colors[0]) + c.quality.capacity() * sizeof(float) +
           c.projector.capacity() * sizeof(c.projector[0]);
  };
  size_t n = 0;
  for (const auto& camera : cameras) {
    for (const auto& f : camera.captures) n += mat(f);
    const decode::DecodeResult* dr = &camera.decoded;
    for (const auto* d : {&dr->vertical, &dr->horizontal}) {
      n += mat(d->absolute) + mat(d->coordinate);
      for (const auto& s : d->sets) n += mat(s.phase) + mat(s.bias) + mat(s.modulation) + mat(s.valid);
    }
    n += mat(dr->mask) + mat(dr->texture) + mat(dr->gamma) + mat(dr->quality);
  }
  n += mat(depth);
  n += cloud_bytes(cloud) + cloud_bytes(mesh.vertices) + mesh.faces.capacity() * sizeof(mesh.faces[0]);
  return n;
}

const std::vector<cv::Mat>& ScanResult::captures() const {
  static const std::vector<cv::Mat> kNone;
  return cameras.empty() ? kNone : cameras[0].captures;
}

const decode::DecodeResult& ScanResult::decoded() const {
  static const decode::DecodeResult kNone;
  return cameras.empty() ? kNone : cameras[0].decoded;
}

std::string ScanResult::BriefReport() const {
  const size_t px = static_cast<size_t>(cloud.width) * cloud.height;
  char buf[200];
  std::snprintf(buf, sizeof(buf), "%zu px, %zu points (%.2f%%), %zu faces, %.0f ms", px, points,
                px ? 100.0 * points / px : 0.0, mesh.faces.size(), timings.total_ms);
  return buf;
}

namespace {

void FillSummary(ScanResult* r) {
  auto& st = r->summary.statistics;
  r->summary.status = Status::Ok();
  st["points"] = static_cast<double>(r->points);
  st["faces"] = static_cast<double>(r->mesh.faces.size());
  st["valid_fraction"] = r->decoded().valid_fraction;
  if (r->capture.checked) st["frames_retaken"] = static_cast<double>(r->capture.retaken.size());
  st["outliers_removed"] = static_cast<double>(r->outliers_removed);
  st["capture_ms"] = r->timings.capture_ms;
  st["decode_ms"] = r->timings.decode_ms;
  st["triangulate_ms"] = r->timings.triangulate_ms;
  st["filter_ms"] = r->timings.filter_ms;
  st["mesh_ms"] = r->timings.mesh_ms;
  st["total_ms"] = r->timings.total_ms;
  if (r->setup.sensor.kind == geometry::SensorKind::kCameraRig) {
    st["stereo_candidates"] = static_cast<double>(r->stereo_report.candidates);
    st["stereo_matched"] = static_cast<double>(r->stereo_report.matched);
    st["stereo_inconsistent"] = static_cast<double>(r->stereo_report.inconsistent);
    st["epipolar_rms_px"] = r->stereo_report.epipolar_rms_px;
  }
}

// Filter + mesh of a triangulated cloud (both the one-camera and the two-camera paths), then the
// timings from t0 (decode start), t1 (triangulation start), t2 (triangulation end).
Status FinishCloud(const ScanOptions& opt, double focal_px, base::JobContext* job, ScanResult* r, Clock::time_point t0,
                   Clock::time_point t1, Clock::time_point t2) {
  r->outliers_removed = 0;
  if (opt.filter_outliers) {
    if (job && !job->BeginStage("filter", 1)) return Status::Cancelled();
    FRINGE_RETURN_IF_ERROR(mesh::RemoveStatisticalOutliers(opt.outliers, &r->cloud, &r->outliers_removed));
  }
  const auto t3 = Clock::now();
  r->points = r->cloud.CountValid();
  if (!opt.make_mesh) {  // clear, keeping capacity for the next scan
    r->mesh.faces.clear();
    r->mesh.vertices.points.clear();
    r->mesh.vertices.normals.clear();
    r->mesh.vertices.colors.clear();
    r->mesh.vertices.quality.clear();
    r->mesh.vertices.projector.clear();
  } else {
    if (job && !job->BeginStage("mesh", 1)) return Status::Cancelled();
    mesh::OrganizedMeshOptions m = opt.meshing;
    if (!(m.focal_px > 0)) m.focal_px = focal_px;
    FRINGE_RETURN_IF_ERROR(mesh::MeshOrganized(r->cloud, m, &r->mesh));
  }
  const auto t4 = Clock::now();
  if (job && !job->Step()) return Status::Cancelled();
  r->timings = ScanTimings{};
  r->timings.decode_ms = Ms(t0, t1);
  r->timings.triangulate_ms = Ms(t1, t2);
  r->timings.filter_ms = Ms(t2, t3);
  r->timings.mesh_ms = Ms(t3, t4);
  r->timings.total_ms = Ms(t0, t4);
  return Status::Ok();
}

// Z of the organized cloud on its grid (NaN where no point), as the one-camera triangulator gives it.
void DepthFromCloud(ScanResult* r) {
  r->depth.create(r->cloud.height, r->cloud.width, CV_32F);
  for (int y = 0; y < r->cloud.height; ++y) {
    float* d = r->depth.ptr<float>(y);
    for (int x = 0; x < r->cloud.width; ++x) {
      const auto& p = r->cloud.points[static_cast<size_t>(y) * r->cloud.width + x];
      d[x] = geometry::PointCloud::IsValid(p) ? p.z() : std::numeric_limits<float>::quiet_NaN();
    }
  }
}

// Spatially unwrapped fringes without an absolute reference are refused unless accepted.
Status RequireAbsolute(const decode::DecodeResult& decoded, const ScanOptions& opt) {
  for (const auto* d : {&decoded.vertical, &decoded.horizontal}) {
    if (d->present && d->relative && opt.decode.absolute != decode::AbsoluteMethod::kNone) {
      return Status::Unsupported(
          std::string("the ") + patterns::DirectionName(d == &decoded.vertical ? patterns::Direction::kVertical
                                                                                : patterns::Direction::kHorizontal) +
          " fringes were unwrapped spatially (" + decode::UnwrapMethodName(d->unwrap) +
          ") and nothing gives their absolute phase (no cue, markers, reference lines or phase jumps in "
          "sequence.json): each region is known only up to whole fringes, so the points would be off by "
          "10 mm or more. Scan with a reference, or pass --absolute none to accept the unknown offset");
    }
  }
  return Status::Ok();
}

// A camera of any lens + the projector: each pixel's unit ray meets the projector's plane
// (reconstruct::TriangulateRays), the cloud on the camera's grid as the pinhole path gives it.
Status ProcessRaysInto(const std::vector<cv::Mat>& frames, const patterns::PatternSequence& seq,
                       const geometry::SensorCalibration& sensor, const ScanOptions& opt, base::JobContext* job,
                       ScanResult* r) {
  const auto t0 = Clock::now();
  if (job && !job->BeginStage("decode", 1)) return Status::Cancelled();
  // Markers are searched along the pinhole rig's epipolar curves: another lens has none to give.
  r->cameras.resize(1);
  decode::DecodeResult& decoded = r->cameras[0].decoded;
  FRINGE_RETURN_IF_ERROR(decode::DecodeSequence(seq, frames, opt.decode, &decoded));
  FRINGE_RETURN_IF_ERROR(RequireAbsolute(decoded, opt));
  const auto t1 = Clock::now();
  if (job && !job->BeginStage("triangulate", 1)) return Status::Cancelled();
  const std::unique_ptr<geometry::CameraModel> model = sensor.cameras.at(0).Model();
  reconstruct::RayTriangulationOptions ro;
  ro.min_range_mm = opt.triangulation.min_depth_mm;
  ro.max_range_mm = opt.triangulation.max_depth_mm;
  ro.compute_normals = opt.triangulation.compute_normals;
  ro.normal_max_gap = opt.triangulation.normal_max_gap;
  ro.iterations = opt.triangulation.iterations;
  FRINGE_RETURN_IF_ERROR(reconstruct::TriangulateRays(geometry::RayMapOf(*model), sensor.projector,
                                                      sensor.projector_from_reference, decoded, ro, &r->cloud));
  DepthFromCloud(r);
  const auto t2 = Clock::now();
  // The lens's pixels per radian at the image centre stand for the focal length of the footprints.
  const cv::Size size = model->ImageSize();
  Eigen::Vector3d a, b;
  double focal = 0;
  const Eigen::Vector2d c(0.5 * (size.width - 1), 0.5 * (size.height - 1));
  if (model->PixelToRay(c, &a) && model->PixelToRay(c + Eigen::Vector2d(1, 0), &b))
    focal = 1.0 / std::max(1e-9, std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
  return FinishCloud(opt, focal, job, r, t0, t1, t2);
}

Status ProcessInto(const std::vector<cv::Mat>& frames, const patterns::PatternSequence& seq,
                   const geometry::RigCalibration& rig, const ScanOptions& opt, base::JobContext* job,
                   ScanResult* r, std::shared_ptr<const reconstruct::Triangulator> tri) {
  const auto t0 = Clock::now();
  if (job && !job->BeginStage("decode", 1)) return Status::Cancelled();
  const decode::DecodeOptions* dopt = &opt.decode;
  decode::DecodeOptions with_rig;
  if (!opt.decode.rig) {  // markers are searched along epipolar curves of this rig
    with_rig = opt.decode;
    with_rig.rig = rig;
    dopt = &with_rig;
  }
  r->cameras.resize(1);
  decode::DecodeResult& decoded = r->cameras[0].decoded;
  FRINGE_RETURN_IF_ERROR(decode::DecodeSequence(seq, frames, *dopt, &decoded));
  FRINGE_RETURN_IF_ERROR(RequireAbsolute(decoded, opt));
  const auto t1 = Clock::now();
  if (job && !job->BeginStage("triangulate", 1)) return Status::Cancelled();
  if (!tri) {
    auto created = reconstruct::Triangulator::Create(rig, opt.triangulation);
    if (!created.ok()) return created.status();
    tri = *created;
  }
  FRINGE_RETURN_IF_ERROR(tri->Triangulate(decoded, &r->cloud, &r->depth));
  const auto t2 = Clock::now();
  return FinishCloud(opt, 0.5 * (rig.camera.fx + rig.camera.fy), job, r, t0, t1, t2);
}

bool VisibilityModulated(const patterns::PatternSequence& seq) {
  for (const auto& g : seq.groups)
    if (g.VisibilityModulated()) return true;
  return false;
}

Status ProcessStereoInto(const std::vector<cv::Mat>& left, const std::vector<cv::Mat>& right,
                         const patterns::PatternSequence& seq, const geometry::StereoPair& stereo,
                         const ScanOptions& opt, base::JobContext* job, ScanResult* r,
                         const reconstruct::StereoRays* rays) {
  if (left.size() != right.size())
    return Status::BadInput("two cameras: " + std::to_string(left.size()) + " left frames but " +
                            std::to_string(right.size()) + " right frames");
  const auto t0 = Clock::now();
  if (job && !job->BeginStage("decode", 2)) return Status::Cancelled();
  decode::DecodeOptions dopt = opt.decode;
  dopt.rig.reset();  // markers need the projector's calibration, which two cameras do without
  r->cameras.resize(2);
  const decode::DecodeResult& left_decoded = r->cameras[0].decoded;
  const decode::DecodeResult& right_decoded = r->cameras[1].decoded;
  FRINGE_RETURN_IF_ERROR(decode::DecodeSequence(seq, left, dopt, &r->cameras[0].decoded).WithContext("left camera"));
  if (job && !job->Step("left camera")) return Status::Cancelled();
  FRINGE_RETURN_IF_ERROR(decode::DecodeSequence(seq, right, dopt, &r->cameras[1].decoded).WithContext("right camera"));
  if (job && !job->Step("right camera")) return Status::Cancelled();
  const auto t1 = Clock::now();
  if (job && !job->BeginStage("match", 1)) return Status::Cancelled();
  r->stereo_report = {};
  if (VisibilityModulated(seq)) {
    FRINGE_RETURN_IF_ERROR(reconstruct::TriangulateStereoVisibility(left_decoded, right_decoded, stereo, opt.stereo_visibility,
                                                                    &r->cloud, &r->stereo_report, rays));
  } else {
    FRINGE_RETURN_IF_ERROR(reconstruct::TriangulateStereoPhase(left_decoded, right_decoded, stereo,
                                                               cv::Size(seq.projector_width, seq.projector_height),
                                                               opt.stereo_phase, &r->cloud, &r->stereo_report, rays));
  }
  DepthFromCloud(r);  // on the left camera's grid
  const auto t2 = Clock::now();
  return FinishCloud(opt, 0.5 * (stereo.left.fx + stereo.left.fy), job, r, t0, t1, t2);
}

// What a processed result records of how it was made (its sequence with file names, the rig, the
// options), and its summary.
void KeepSetup(const patterns::PatternSequence& seq, geometry::SensorCalibration sensor, const ScanOptions& opt,
               ScanResult* out) {
  out->setup.sequence = seq;
  if (out->setup.sequence.groups.empty() || out->setup.sequence.groups.front().files.empty())
    out->setup.sequence.NameFiles();
  out->setup.sensor = std::move(sensor);
  out->setup.options = opt;
  FillSummary(out);
}

}  // namespace

Status ProcessCaptures(const std::vector<cv::Mat>& frames, const patterns::PatternSequence& seq,
                       const geometry::RigCalibration& rig, const ScanOptions& opt,
                       base::JobContext* job, ScanResult* out,
                       std::shared_ptr<const reconstruct::Triangulator> tri) {
  std::string why;
  Status s = opt.Check(&why) ? ProcessInto(frames, seq, rig, opt, job, out, std::move(tri))
                             : Status::InvalidArgument("scan options: " + why);
  if (s.ok() && out->points == 0)
    s = Status::NoSignal("no valid points: decoded pixels do not triangulate to anything in front of the camera "
                         "(is the calibration the rig's, in millimetres?)");
  if (!s.ok()) {
    *out = ScanResult{};  // never a partial result
    return s;
  }
  out->cameras[0].captures = frames;
  KeepSetup(seq, geometry::SensorCalibration::FromRig(rig), opt, out);
  return Status::Ok();
}

Status ProcessCaptures(const std::vector<cv::Mat>& frames, const patterns::PatternSequence& seq,
                       const geometry::SensorCalibration& sensor, const ScanOptions& opt, base::JobContext* job,
                       ScanResult* out) {
  if (sensor.kind != geometry::SensorKind::kCameraProjector || sensor.cameras.size() != 1 || !sensor.has_projector)
    return Status::InvalidArgument("a " + sensor.Describe() + " is not a camera + projector");
  if (const geometry::PinholeCamera* pin = sensor.cameras[0].Pinhole())
    return ProcessCaptures(frames, seq, geometry::RigCalibration{*pin, sensor.projector, sensor.projector_from_reference},
                           opt, job, out);
  std::string why;
  Status s = opt.Check(&why) ? ProcessRaysInto(frames, seq, sensor, opt, job, out)
                             : Status::InvalidArgument("scan options: " + why);
  if (s.ok() && out->points == 0)
    s = Status::NoSignal("no valid points: decoded pixels do not triangulate to anything in front of the camera");
  if (!s.ok()) {
    *out = ScanResult{};
    return s;
  }
  out->cameras[0].captures = frames;
  KeepSetup(seq, sensor, opt, out);
  return Status::Ok();
}

std::string StereoMethodName(const patterns::PatternSequence& sequence) {
  return VisibilityModulated(sequence) ? "stereo-visibility" : "stereo-phase";
}

Status ProcessStereoCaptures(const std::vector<cv::Mat>& left, const std::vector<cv::Mat>& right,
                             const patterns::PatternSequence& seq, const geometry::SensorCalibration& stereo,
                             const ScanOptions& opt, base::JobContext* job, ScanResult* out,
                             const reconstruct::StereoRays* rays) {
  std::string why;
  auto pair = stereo.Stereo(0, 1);
  Status s = !pair.ok()        ? pair.status()
             : opt.Check(&why) ? ProcessStereoInto(left, right, seq, *pair, opt, job, out, rays)
                               : Status::InvalidArgument("scan options: " + why);
  if (s.ok() && out->points == 0)
    s = Status::NoSignal("two cameras: no point survived the filter (the matches were isolated specks)");
  if (!s.ok()) {
    *out = ScanResult{};
    return s;
  }
  out->cameras[0].captures = left;
  out->cameras[1].captures = right;
  KeepSetup(seq, stereo, opt, out);
  return Status::Ok();
}

Status RunScan(devices::DeviceSet& dev, const patterns::PatternSequence& seq,
               const geometry::SensorCalibration& sensor, const ScanOptions& opt, base::JobContext* job,
               ScanResult* out) {
  if (!dev.camera || !dev.projector) return Status::InvalidArgument("scan: no camera or projector");
  auto kind = SensorScanFor(sensor.kind);
  if (!kind.ok()) return kind.status();
  if (dev.CameraCount() < static_cast<size_t>((*kind)->cameras))
    return Status::InvalidArgument("scan: a " + std::to_string((*kind)->cameras) + "-camera scan needs " +
                                   std::to_string((*kind)->cameras) + " cameras, " + std::to_string(dev.CameraCount()) +
                                   " are open (a stereo preset, a stereo folder, or a second camera id)");
  *out = ScanResult{};
  const auto t0 = Clock::now();
  std::vector<std::vector<cv::Mat>> frames;
  if (job && !job->BeginStage("capture", seq.FrameCount())) return Status::Cancelled();
  CaptureOptions capture;
  capture.cameras = (*kind)->cameras;
  capture.keep_dir = opt.keep_captures_dir;
  capture.check = opt.frame_check;
  CaptureReport report;
  FRINGE_RETURN_IF_ERROR(CaptureSequence(dev, seq, capture, &frames, job, &report));
  const double capture_ms = Ms(t0, Clock::now());
  FRINGE_RETURN_IF_ERROR((*kind)->process(frames, seq, sensor, opt, job, out));
  out->capture = report;
  out->timings.capture_ms = capture_ms;
  out->timings.total_ms += capture_ms;
  FillSummary(out);
  FRINGE_LOG(kInfo) << "scan: " << out->BriefReport();
  return Status::Ok();
}

Status RunScan(devices::DeviceSet& dev, const patterns::PatternSequence& seq, const geometry::RigCalibration& rig,
               const ScanOptions& opt, base::JobContext* job, ScanResult* out) {
  return RunScan(dev, seq, geometry::SensorCalibration::FromRig(rig), opt, job, out);
}

namespace {

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }
std::string SizeText(cv::Size s) { return SizeText(s.width, s.height); }

Status CheckCameraProjector(const geometry::SensorCalibration& sensor, const devices::DeviceSet& dev,
                            const patterns::PatternSequence& seq, const std::string& label) {
  if (sensor.cameras.size() != 1 || !sensor.has_projector)
    return Status::InvalidArgument(label + ": a " + sensor.Describe() + " is not a camera + projector");
  const cv::Size camera = geometry::LensSize(sensor.cameras[0].lens);
  const auto info = dev.camera->Info();
  if (info.width && (info.width != camera.width || info.height != camera.height))
    return Status::BadInput(label + ": calibration is for a " + SizeText(camera) + " camera, the camera gives " +
                            SizeText(info.width, info.height));
  const geometry::PinholeCamera& p = sensor.projector;
  if (p.width != seq.projector_width || p.height != seq.projector_height)
    return Status::BadInput(label + ": calibration is for a " + SizeText(p.width, p.height) +
                            " projector, the patterns are " + SizeText(seq.projector_width, seq.projector_height));
  return Status::Ok();
}

Status CheckStereo(const geometry::SensorCalibration& sensor, const devices::DeviceSet& dev,
                   const patterns::PatternSequence&, const std::string& label) {
  auto pair = sensor.Stereo(0, 1);
  if (!pair.ok()) return pair.status().WithContext(label);
  if (sensor.cameras.size() != 2)
    return Status::InvalidArgument(label + ": a " + sensor.Describe() +
                                   ": a two-camera scan matches exactly two cameras");
  const auto info = dev.camera->Info();
  if (info.width && (info.width != pair->left.width || info.height != pair->left.height))
    return Status::BadInput(label + ": calibration is for a " + SizeText(pair->left.width, pair->left.height) +
                            " left camera, the left camera gives " + SizeText(info.width, info.height));
  if (dev.CameraCount() < 2) return Status::InvalidArgument(label + ": the second camera is not open");
  const auto right = dev.CameraAt(1)->Info();
  if (right.width && (right.width != pair->right.width || right.height != pair->right.height))
    return Status::BadInput(label + ": calibration is for a " + SizeText(pair->right.width, pair->right.height) +
                            " right camera, the right camera gives " + SizeText(right.width, right.height));
  return Status::Ok();
}

}  // namespace

const std::vector<SensorScan>& SensorScans() {
  static const std::vector<SensorScan> table = {
      {geometry::SensorKind::kCameraProjector, 1, CheckCameraProjector,
       [](const std::vector<std::vector<cv::Mat>>& frames, const patterns::PatternSequence& seq,
          const geometry::SensorCalibration& sensor, const ScanOptions& opt, base::JobContext* job, ScanResult* out) {
         if (frames.size() != 1) return Status::InvalidArgument("a camera + projector scan has one camera's frames");
         return ProcessCaptures(frames[0], seq, sensor, opt, job, out);
       }},
      {geometry::SensorKind::kCameraRig, 2, CheckStereo,
       [](const std::vector<std::vector<cv::Mat>>& frames, const patterns::PatternSequence& seq,
          const geometry::SensorCalibration& sensor, const ScanOptions& opt, base::JobContext* job, ScanResult* out) {
         if (frames.size() != 2) return Status::InvalidArgument("a two-camera scan has two cameras' frames");
         return ProcessStereoCaptures(frames[0], frames[1], seq, sensor, opt, job, out);
       }},
  };
  return table;
}

base::StatusOr<const SensorScan*> SensorScanFor(geometry::SensorKind kind) {
  std::string known;
  for (const auto& k : SensorScans()) {
    if (k.kind == kind) return &k;
    known += (known.empty() ? "" : ", ") + std::string(geometry::SensorKindName(k.kind));
  }
  return Status::Unsupported(std::string("a ") + geometry::SensorKindName(kind) + " sensor does not scan fringes (" +
                             known + " do)");
}

patterns::PatternDesign DesignForMethod(patterns::PatternDesign design, reconstruct::Method method,
                                        geometry::SensorKind sensor) {
  const bool stereo = sensor == geometry::SensorKind::kCameraRig;
  if (stereo) design.vertical = true;
  if (stereo || reconstruct::MethodInfoFor(method).needs_both_directions) design.horizontal = true;
  return design;
}

base::StatusOr<PreparedScan> PrepareScan(const ScanPlan& plan) {
  std::string why;
  if (!plan.options.Check(&why)) return Status::InvalidArgument("scan options: " + why);
  if (!plan.sync.Check(&why)) return Status::InvalidArgument("sync: " + why);
  // The calibration first: a real camera's projector takes its size from it.
  auto described = devices::DescribeDevice(plan.device);
  if (!described.ok()) return described.status();
  PreparedScan p;
  ScanSetup& s = p.setup;
  const std::string device_name = plan.device.backend + ":" + plan.device.source;
  const char* kNoSecondCamera =
      ": one camera; a two-camera scan needs a second one (a stereo preset such as virtual:stereo-plane, a stereo "
      "folder with left/ and right/, or a second camera id)";
  if (plan.sensor == geometry::SensorKind::kCameraRig && !described->two_cameras)
    return Status::InvalidArgument(device_name + kNoSecondCamera);
  // The sensor: the calibration given (its kind, which must be the one asked for), else the
  // device's own of the kind asked for.
  if (plan.calibration) {
    s.sensor = *plan.calibration;
    s.calibration = plan.calibration_label.empty() ? "studio calibration" : plan.calibration_label;
  } else if (!plan.calibration_file.empty()) {
    auto read = plan.sensor ? geometry::ReadSensorCalibration(plan.calibration_file, *plan.sensor)
                            : geometry::ReadSensorCalibration(plan.calibration_file);
    if (!read.ok()) return read.status();
    s.sensor = *read;
    s.calibration = plan.calibration_file;
  } else {
    const geometry::SensorKind kind = plan.sensor.value_or(geometry::SensorKind::kCameraProjector);
    auto own = described->OwnCalibration(kind, &s.calibration);
    if (own) {
      s.sensor = *own;
    } else if (kind == geometry::SensorKind::kCameraRig) {
      return Status::BadInput(device_name +
                              ": no two-camera calibration: the device brings none; calibrate the pair (fringe calibrate "
                              "stereo) and give it (fringe scan --calib stereo.yaml, or the studio's Calibrate > Load "
                              "calibration…)");
    } else {
      return Status::BadInput(device_name +
                              ": no calibration: the device brings none (a folder without calibration.yaml, a real "
                              "camera); choose a rig calibration (fringe scan --calib FILE, or Calibrate > Load "
                              "calibration… in the studio)");
    }
  }
  if (plan.sensor && s.sensor.kind != *plan.sensor)
    return Status::InvalidArgument(s.calibration + ": is a " + s.sensor.Describe() + "; this scan needs a " +
                                   geometry::SensorKindName(*plan.sensor) + " calibration");
  auto kind = SensorScanFor(s.sensor.kind);
  if (!kind.ok()) return kind.status();
  const bool stereo = (*kind)->cameras == 2;
  if (stereo && !described->two_cameras) return Status::InvalidArgument(device_name + kNoSecondCamera);
  devices::DeviceOptions device = plan.device;
  if (device.projector_width == 0 && s.sensor.has_projector) {
    device.projector_width = s.sensor.projector.width;
    device.projector_height = s.sensor.projector.height;
  } else if (device.projector_width == 0 && described->rig) {  // two cameras: the projector is uncalibrated
    device.projector_width = described->rig->projector.width;
    device.projector_height = described->rig->projector.height;
  }
  base::StatusOr<devices::OpenedDevices> opened = devices::OpenedDevices{};
  if (plan.camera) {
    static_cast<devices::DeviceDescription&>(*opened) = *described;
    opened->devices.camera = plan.camera;
    opened->devices.more_cameras = plan.more_cameras;
    opened->devices.description = described->description;
  } else {
    opened = devices::OpenDevices(device);
  }
  if (!opened.ok()) return opened.status();
  for (const auto& note : opened->notes) FRINGE_LOG(kWarning) << plan.device.backend << " camera: " << note;
  p.devices = opened->devices;
  if (plan.projector) p.devices.projector = plan.projector;
  if (!p.devices.projector)
    return Status::InvalidArgument("projector: the " + plan.device.backend +
                                   " camera needs a projector: scan in the studio (it projects full screen), or use "
                                   "an external projector that triggers the camera (--projector external)");
  p.devices.projector = devices::MakeSyncedProjector(p.devices.projector, plan.sync);
  s.camera_notes = opened->notes;
  s.sync = plan.sync;
  s.device = plan.device.backend;
  s.source = plan.device.source;
  s.options = plan.options;
  if (opened->native_sequence) {
    if (!plan.pattern.empty())
      return Status::InvalidArgument("pattern: the " + plan.device.backend + " device replays its own recorded sequence (" +
                                     plan.device.source + "/sequence.json); a pattern design applies to devices that project");
    s.sequence = *opened->native_sequence;
  } else if (!plan.pattern.empty()) {
    auto design = patterns::PatternDesign::Parse(plan.pattern);
    if (!design.ok()) return design.status();
    const patterns::PatternDesign d = DesignForMethod(*design, plan.options.triangulation.method, s.sensor.kind);
    s.sequence = d.MakeSequence(p.devices.projector->Width(), p.devices.projector->Height());
    s.pattern = d.ToString();
  } else if (opened->scenario) {
    s.sequence = opened->scenario->sequence;
  } else {
    return Status::InvalidArgument("pattern: the " + plan.device.backend + " camera needs a pattern design (--pattern " +
                                   patterns::PatternDesign::Syntax() + ")");
  }
  if (!plan.gamma_lut.empty()) s.sequence.precompensation = plan.gamma_lut;
  FRINGE_RETURN_IF_ERROR((*kind)->check(s.sensor, p.devices, s.sequence, s.calibration));
  return p;
}

Status RunPreparedScan(PreparedScan& p, base::JobContext* job, ScanResult* result) {
  FRINGE_RETURN_IF_ERROR(RunScan(p.devices, p.setup.sequence, p.setup.sensor, p.setup.options, job, result));
  ScanSetup setup = p.setup;
  setup.sequence = result->setup.sequence;
  result->setup = std::move(setup);
  return Status::Ok();
}

mesh::Texture ScanTexture(const ScanResult& r) {
  mesh::Texture t;
  const decode::DecodeResult& decoded = r.decoded();
  if (decoded.texture.empty()) return t;
  if (!decoded.colour_texture.empty())
    decoded.colour_texture.convertTo(t.image, CV_8UC3, 255.0 / decoded.full_scale);  // BGR, saturates
  else
    decoded.texture.convertTo(t.image, CV_8U, 255.0 / decoded.full_scale);
  const geometry::PinholeCamera* camera = r.setup.sensor.cameras.empty() ? nullptr : r.setup.sensor.cameras[0].Pinhole();
  if (!camera) return mesh::Texture{};  // UVs from a pinhole camera only
  t.uv = mesh::CameraUvs(r.mesh, *camera);
  return t;
}

geometry::TriangleMesh DisplayMesh(const ScanResult& r, size_t max_faces) {
  const ScanOptions& options = r.setup.options;
  if (r.mesh.faces.empty()) return geometry::TriangleMesh{r.cloud, {}, {}};
  if (r.mesh.faces.size() <= max_faces || !r.cloud.organized()) return r.mesh;
  const int stride = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(r.mesh.faces.size()) / max_faces)));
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


}  // namespace fringe::pipeline
