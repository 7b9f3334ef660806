#pragma once
// Device backends by name, shared by the CLI, project files and the GUI.
//   "virtual" + a preset name   -> the simulated rig
//   "folder"  + a capture folder -> replay of sequence.json's frames

#include <string>
#include <vector>

#include "core/devices/device.h"

namespace fringe::devices {

std::vector<std::string> BackendNames();

/// `source` is the preset (virtual) or the folder (folder). Errors name the backend/source.
base::StatusOr<DeviceSet> OpenDevices(const std::string& backend, const std::string& source);

}  // namespace fringe::devices
