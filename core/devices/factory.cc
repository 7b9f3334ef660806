#include "core/devices/factory.h"

#include <filesystem>

#include "core/devices/folder_camera.h"
#include "core/devices/virtual_devices.h"

namespace fringe::devices {
using base::Status;

const std::vector<BackendInfo>& Backends() {
  static const std::vector<BackendInfo> table = {
      {"virtual", "Virtual scanner", "a scenario preset (fringe simulate --list)"},
      {"folder", "Image folder…", "a capture folder with sequence.json"},
  };
  return table;
}

std::vector<std::string> BackendNames() {
  std::vector<std::string> names;
  for (const auto& b : Backends()) names.emplace_back(b.name);
  return names;
}

bool DeviceOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  bool known = false;
  for (const auto& b : Backends()) known |= backend == b.name;
  if (!known) return fail("device: unknown '" + backend + "' (virtual, folder)");
  if (backend == "folder" && source.empty()) return fail("source: the folder device needs a capture folder");
  if (noise_sigma > 50) return fail("noise_sigma: must be in [0, 50] DN");
  if (projector_gamma == 0 || projector_gamma > 5) return fail("projector_gamma: must be in (0, 5]");
  if (ambient > 1) return fail("ambient: must be in [0, 1]");
  if (supersampling < 0 || supersampling > 8) return fail("supersampling: must be in [1, 8] (0 = the preset's)");
  if (std::abs(object_yaw_deg) > 90 || std::abs(object_pitch_deg) > 90) return fail("object yaw/pitch: within ±90°");
  return true;
}

base::StatusOr<sim::Scenario> VirtualScenario(const DeviceOptions& o) {
  auto sc = sim::MakePreset(o.source.empty() ? "plane500" : o.source);
  if (!sc.ok()) return sc.status();
  if (o.object_offset_mm != 0 || o.object_yaw_deg != 0 || o.object_pitch_deg != 0) {
    Eigen::Vector3d pivot(0, 0, 500);
    if (!sc->scene.spheres.empty()) pivot = sc->scene.spheres[0].center;
    sim::TransformScene(sim::ObjectPose(pivot, o.object_yaw_deg, o.object_pitch_deg,
                                        Eigen::Vector3d(0, 0, o.object_offset_mm)),
                        &sc->scene);
  }
  if (o.noise_sigma >= 0) sc->render.noise_sigma = o.noise_sigma;
  if (o.projector_gamma > 0) sc->render.gamma = o.projector_gamma;
  if (o.ambient >= 0) sc->render.ambient = o.ambient;
  if (o.supersampling > 0) sc->render.supersampling = o.supersampling;
  return sc;
}

namespace {

// A folder's own calibration.yaml, when it has one.
Status ReadFolderCalibration(const std::string& dir, DeviceDescription* d) {
  const std::string calib = (std::filesystem::path(dir) / "calibration.yaml").string();
  std::error_code ec;
  if (!std::filesystem::exists(calib, ec)) return Status::Ok();
  auto rig = geometry::ReadRigCalibration(calib);
  if (!rig.ok()) return rig.status();
  d->rig = *rig;
  d->rig_source = calib;
  return Status::Ok();
}

void DescribeScenario(const sim::Scenario& sc, DeviceDescription* d) {
  d->description = "virtual scanner: " + sc.name;
  d->projector_width = sc.rig.projector.width;
  d->projector_height = sc.rig.projector.height;
  d->rig = sc.rig;
  d->rig_source = "virtual scanner: " + sc.name;
}

void DescribeFolder(const CaptureFolder& f, DeviceDescription* d) {
  d->description = "folder " + f.dir;
  d->projector_width = f.sequence.projector_width;
  d->projector_height = f.sequence.projector_height;
  d->native_sequence = f.sequence;
}

// Describes the device and, when `make_devices`, sets it up (the virtual rig, the folder camera).
base::StatusOr<OpenedDevices> Open(const DeviceOptions& o, bool make_devices) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidArgument(why);
  OpenedDevices out;
  if (o.backend == "virtual") {
    auto sc = VirtualScenario(o);
    if (!sc.ok()) return sc.status();
    DescribeScenario(*sc, &out);
    if (make_devices) out.devices = MakeVirtualDevices(*sc);
    out.scenario = std::move(sc).value();
    return out;
  }
  auto folder = OpenCaptureFolder(o.source);
  if (!folder.ok()) return folder.status();
  DescribeFolder(*folder, &out);
  FRINGE_RETURN_IF_ERROR(ReadFolderCalibration(o.source, &out));
  if (make_devices) {
    auto cam = std::make_shared<FolderCamera>(*folder);
    cam->set_loop(o.loop);
    out.devices.camera = cam;
    out.devices.projector = std::make_shared<ReplayProjector>(out.projector_width, out.projector_height);
    out.devices.description = out.description;
  }
  return out;
}

}  // namespace

base::StatusOr<DeviceDescription> DescribeDevice(const DeviceOptions& o) {
  auto opened = Open(o, false);
  if (!opened.ok()) return opened.status();
  return static_cast<const DeviceDescription&>(*opened);
}

base::StatusOr<OpenedDevices> OpenDevices(const DeviceOptions& o) { return Open(o, true); }

base::StatusOr<DeviceSet> OpenDevices(const std::string& backend, const std::string& source) {
  DeviceOptions o;
  o.backend = backend;
  o.source = source;
  auto opened = OpenDevices(o);
  if (!opened.ok()) return opened.status();
  return opened->devices;
}

}  // namespace fringe::devices
