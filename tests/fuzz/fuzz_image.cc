// Fuzz target: capture files (PNG, JPEG, TIFF, BMP, PNM), read header first: what the probe
// accepts must decode to the size it claims, within the memory it allowed.
#include <cstdint>

#include "core/base/image_probe.h"
#include "core/devices/folder_camera.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  auto probe = fringe::base::ProbeImage("frame", bytes);
  if (probe.ok() && (probe->width <= 0 || probe->height <= 0 || probe->channels <= 0)) __builtin_trap();
  const std::string path = fringe::fuzz::WriteInput("frame_000.png", data, size);
  fringe::devices::CaptureLimits limits;
  limits.max_bytes = 64u << 20;  // the fuzzer's own memory limit
  auto image = fringe::devices::ReadCapture(path, limits);
  if (image.ok() && (image->cols != probe->width || image->rows != probe->height)) __builtin_trap();
  return 0;
}
