// Fuzz target: poses.json (fringe register --poses; the studio's registration panel reads it).
#include <cstdint>

#include "core/registration/poses_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fringe::fuzz::WriteInput("poses.json", data, size);
  auto poses = fringe::registration::ReadPoses(path);
  if (poses.ok()) {
    for (const auto& p : *poses)
      if (!p.world_from_view.rotation.allFinite() || !p.world_from_view.translation.allFinite()) __builtin_trap();
  }
  return 0;
}
