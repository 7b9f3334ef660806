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

base::StatusOr<OpenedDevices> OpenDevices(const DeviceOptions& o) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidArgument(why);
  OpenedDevices out;
  if (o.backend == "virtual") {
    auto sc = VirtualScenario(o);
    if (!sc.ok()) return sc.status();
    out.devices = MakeVirtualDevices(*sc);
    out.rig = sc->rig;
    out.rig_source = "virtual scanner: " + sc->name;
    out.scenario = *sc;
    return out;
  }
  auto folder = OpenCaptureFolder(o.source);
  if (!folder.ok()) return folder.status();
  const int w = folder->sequence.projector_width, h = folder->sequence.projector_height;
  auto cam = std::make_shared<FolderCamera>(*folder);
  cam->set_loop(o.loop);
  out.devices.camera = cam;
  out.devices.projector = std::make_shared<ReplayProjector>(w, h);
  out.devices.description = "folder " + o.source;
  out.native_sequence = folder->sequence;
  const std::string calib = (std::filesystem::path(o.source) / "calibration.yaml").string();
  std::error_code ec;
  if (std::filesystem::exists(calib, ec)) {
    auto rig = geometry::ReadRigCalibration(calib);
    if (!rig.ok()) return rig.status();
    out.rig = *rig;
    out.rig_source = calib;
  }
  return out;
}

base::StatusOr<DeviceSet> OpenDevices(const std::string& backend, const std::string& source) {
  DeviceOptions o;
  o.backend = backend;
  o.source = source;
  auto opened = OpenDevices(o);
  if (!opened.ok()) return opened.status();
  return opened->devices;
}

}  // namespace fringe::devices
