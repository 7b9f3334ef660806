#include "core/devices/factory.h"

#include "core/devices/folder_camera.h"
#include "core/devices/virtual_devices.h"

namespace fringe::devices {

std::vector<std::string> BackendNames() { return {"virtual", "folder"}; }

base::StatusOr<DeviceSet> OpenDevices(const std::string& backend, const std::string& source) {
  if (backend == "virtual") {
    auto scenario = sim::MakePreset(source.empty() ? "plane500" : source);
    if (!scenario.ok()) return scenario.status();
    return MakeVirtualDevices(*scenario);
  }
  if (backend == "folder") {
    auto folder = OpenCaptureFolder(source);
    if (!folder.ok()) return folder.status();
    DeviceSet set;
    const int w = folder->sequence.projector_width, h = folder->sequence.projector_height;
    set.camera = std::make_shared<FolderCamera>(*folder);
    set.projector = std::make_shared<ReplayProjector>(w, h);
    set.description = "folder " + source;
    return set;
  }
  return base::Status::InvalidArgument("unknown device '" + backend + "' (virtual, folder)");
}

}  // namespace fringe::devices
