// Fuzz target: the PLY reader (ASCII and binary, vertices, faces, properties in any order).
#include <cstdint>

#include "core/mesh/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fringe::fuzz::WriteInput("input.ply", data, size);
  auto mesh = fringe::mesh::ReadPly(path);
  if (mesh.ok()) {
    // What a reader accepted must be consistent: attributes are empty or one per point.
    const auto& v = mesh->vertices;
    const size_t n = v.points.size();
    if ((!v.normals.empty() && v.normals.size() != n) || (!v.colors.empty() && v.colors.size() != n) ||
        (!v.quality.empty() && v.quality.size() != n)) {
      __builtin_trap();
    }
    for (const auto& f : mesh->faces) {
      for (int i = 0; i < 3; ++i) {
        if (f[i] < 0 || static_cast<size_t>(f[i]) >= mesh->vertices.points.size()) __builtin_trap();
      }
    }
  }
  return 0;
}
