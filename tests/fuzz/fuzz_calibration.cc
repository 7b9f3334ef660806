// Fuzz target: every reader of a calibration file (OpenCV FileStorage YAML/XML/JSON behind the
// nesting and size checks): a sensor of any kind (and as each kind), rig, single camera and gamma
// LUT. The first byte picks the format so one corpus covers all three syntaxes.
#include <cstdint>

#include "core/geometry/calibration_io.h"
#include "core/geometry/sensor.h"
#include "core/pipeline/calibrate.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* const kNames[] = {"calibration.yaml", "calibration.xml", "calibration.json"};
  const char* name = kNames[size > 0 ? data[0] % 3 : 0];
  const std::string path = fringe::fuzz::WriteInput(name, data + (size > 0), size - (size > 0));
  auto rig = fringe::geometry::ReadRigCalibration(path);
  if (rig.ok()) {
    const auto& cam = rig->camera;
    if (cam.width <= 0 || cam.height <= 0) __builtin_trap();
  }
  auto sensor = fringe::geometry::ReadSensorCalibration(path);
  if (sensor.ok()) {
    if (sensor->cameras.empty() || sensor->cameras.size() > 64) __builtin_trap();
    (void)sensor->Describe();
    (void)sensor->Stereo(0, 1);
    (void)sensor->CameraProjector();
  }
  for (const auto& k : fringe::geometry::SensorKinds()) (void)fringe::geometry::ReadSensorCalibration(path, k.kind);
  (void)fringe::geometry::ReadCameraCalibration(path);
  (void)fringe::pipeline::ReadGammaLut(path);
  return 0;
}
