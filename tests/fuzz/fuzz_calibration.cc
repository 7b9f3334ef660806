// Fuzz target: every reader of a calibration file (OpenCV FileStorage YAML/XML/JSON behind the
// nesting and size checks): rig, single camera and gamma LUT. The first byte picks the format so
// one corpus covers all three syntaxes.
#include <cstdint>

#include "core/geometry/calibration_io.h"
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
  (void)fringe::geometry::ReadCameraCalibration(path);
  (void)fringe::pipeline::ReadGammaLut(path);
  return 0;
}
