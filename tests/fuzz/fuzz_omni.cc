// Fuzz target: the omni model readers (OCamCalib's calib_results.txt, py-OCamCalib's JSON, our
// YAML), told apart by their text as ReadOmniCalibration does. A model that reads must be one the
// warps can use.
#include <cstdint>

#include "core/geometry/omni_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fringe::fuzz::WriteInput("calib_results.txt", data, size);
  auto cam = fringe::geometry::ReadOmniCalibration(path);
  if (cam.ok()) {
    std::string why;
    if (!cam->Check(&why)) __builtin_trap();
    Eigen::Vector3d ray;
    (void)cam->PixelToRay(Eigen::Vector2d(cam->xc, cam->yc), &ray);
  }
  return 0;
}
