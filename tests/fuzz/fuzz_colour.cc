// Fuzz target: the colour calibration (fringe calibrate colour's YAML; scan/reconstruct
// --colour-calib and the studio's panel read it), in each of FileStorage's syntaxes.
#include <cstdint>

#include "core/pipeline/colour_calibration.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* const kNames[] = {"colour.yaml", "colour.xml", "colour.json"};
  const char* name = kNames[size > 0 ? data[0] % 3 : 0];
  const std::string path = fringe::fuzz::WriteInput(name, data + (size > 0), size - (size > 0));
  auto c = fringe::pipeline::ReadColourCalibration(path);
  if (c.ok()) {
    std::string why;
    if (!c->Check(&why)) __builtin_trap();
  }
  return 0;
}
