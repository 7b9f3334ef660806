#pragma once
// What the PLY and OBJ fuzz targets require of a mesh their reader accepted: attributes empty or
// one per point, every face index naming a vertex. A violation traps (a finding).
#include "core/geometry/point_cloud.h"

namespace fringe::fuzz {

inline void TrapUnlessConsistent(const geometry::TriangleMesh& mesh) {
  const auto& v = mesh.vertices;
  const size_t n = v.points.size();
  if ((!v.normals.empty() && v.normals.size() != n) || (!v.colors.empty() && v.colors.size() != n) ||
      (!v.quality.empty() && v.quality.size() != n)) {
    __builtin_trap();
  }
  for (const auto& f : mesh.faces) {
    for (int i = 0; i < 3; ++i) {
      if (f[i] < 0 || static_cast<size_t>(f[i]) >= n) __builtin_trap();
    }
  }
}

}  // namespace fringe::fuzz
