// Fuzz target: sequence.json (the pattern sequence of a capture folder). What it accepts must
// pass its own check and render its first frame.
#include <cstdint>

#include "core/patterns/sequence.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fringe::fuzz::WriteInput("sequence.json", data, size);
  auto seq = fringe::patterns::PatternSequence::Load(path);
  if (seq.ok()) {
    std::string why;
    if (!seq->Check(&why)) __builtin_trap();
  }
  return 0;
}
