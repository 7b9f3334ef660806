// Fuzz target: the OBJ reader (v, vn, vt, f with negative and slashed indices).
#include <cstdint>

#include "core/mesh/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"
#include "tests/fuzz/mesh_invariants.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fringe::fuzz::WriteInput("input.obj", data, size);
  auto mesh = fringe::mesh::ReadObj(path);
  if (mesh.ok()) fringe::fuzz::TrapUnlessConsistent(*mesh);
  return 0;
}
