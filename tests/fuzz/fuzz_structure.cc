// Fuzz target: the structure check every text loader runs first (YAML through libyaml's events,
// XML through expat, JSON through nlohmann's SAX parser): any input, bounded time and memory.
#include <cstdint>

#include "core/base/structure_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)fringe::base::CheckStructure("input", text);
  fringe::base::StructureLimits tight;
  tight.max_depth = 4;
  tight.max_nodes = 64;
  (void)fringe::base::CheckStructure("input", text, tight);
  return 0;
}
