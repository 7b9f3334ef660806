#pragma once
// Reading and writing point clouds and meshes: PLY (binary little-endian or ASCII; positions,
// normals, RGB colours, quality, faces) and OBJ (v with optional RGB, vn, f). Writers are atomic
// (temp + rename); readers reject malformed files with a message naming the file and what is wrong.

#include <string>

#include "core/base/status.h"
#include "core/geometry/point_cloud.h"

namespace fringe::mesh {

struct WriteOptions {
  bool binary = true;    ///< PLY only: binary_little_endian (true) or ascii
  bool colors = true;    ///< write colours when the data has them
  bool normals = true;   ///< write normals when the data has them
  bool quality = true;   ///< PLY only: write per-vertex quality when present
};

/// Writes by extension (.ply or .obj). Invalid (NaN) points of a face-less cloud are skipped.
base::Status WriteMesh(const std::string& path, const geometry::TriangleMesh& mesh,
                       const WriteOptions& options = {});
base::Status WritePointCloud(const std::string& path, const geometry::PointCloud& cloud,
                             const WriteOptions& options = {});

/// Reads by extension (.ply or .obj). Faces with more than 3 corners are fanned into triangles.
base::StatusOr<geometry::TriangleMesh> ReadMesh(const std::string& path);

// Format-specific entry points (used by the dispatchers above and by tests).
base::Status WritePly(const std::string& path, const geometry::TriangleMesh& mesh,
                      const WriteOptions& options);
base::StatusOr<geometry::TriangleMesh> ReadPly(const std::string& path);
base::Status WriteObj(const std::string& path, const geometry::TriangleMesh& mesh,
                      const WriteOptions& options);
base::StatusOr<geometry::TriangleMesh> ReadObj(const std::string& path);

}  // namespace fringe::mesh
