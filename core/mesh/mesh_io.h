#pragma once
// Reading and writing point clouds and meshes: PLY (binary little-endian or ASCII; positions,
// normals, RGB colours, quality, projector coordinates proj_u/proj_v, faces, and the unit a
// comment declares) and OBJ (v with optional RGB, vn, f). Writers are atomic (temp + rename);
// readers reject malformed files with a message naming the file and what is wrong.

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/camera.h"
#include "core/geometry/point_cloud.h"

namespace fringe::mesh {

struct WriteOptions {
  bool binary = true;    ///< PLY only: binary_little_endian (true) or ascii
  bool colors = true;    ///< write colours when the data has them
  bool normals = true;   ///< write normals when the data has them
  bool quality = true;   ///< PLY only: write per-vertex quality when present
  bool projector = true; ///< PLY only: write the projector coordinates (proj_u, proj_v) when present
};

/// Writes by extension (.ply or .obj). Invalid (NaN) points of a face-less cloud are skipped.
base::Status WriteMesh(const std::string& path, const geometry::TriangleMesh& mesh,
                       const WriteOptions& options = {});
base::Status WritePointCloud(const std::string& path, const geometry::PointCloud& cloud,
                             const WriteOptions& options = {});

/// An image mapped onto a mesh: 8-bit grey or BGR, and each vertex's (u, v) in it, OBJ style
/// (u right, v up, both in [0, 1]; NaN where the vertex does not project into the image).
struct Texture {
  cv::Mat image;
  std::vector<Eigen::Vector2f> uv;
};

/// The UVs of `mesh`'s vertices in an image taken by `camera` (points in its frame, mm).
std::vector<Eigen::Vector2f> CameraUvs(const geometry::TriangleMesh& mesh, const geometry::PinholeCamera& camera);

/// OBJ with its material and texture: `path` (.obj, with vt per vertex), the .mtl and .png of
/// the same stem next to it (map_Kd). Each file is written atomically, the texture and material
/// first, the OBJ last. Faces touching a vertex without a UV are written without one.
base::Status WriteTexturedObj(const std::string& path, const geometry::TriangleMesh& mesh, const Texture& texture,
                              const WriteOptions& options = {});

/// Reads by extension (.ply or .obj). Faces with more than 3 corners are fanned into triangles.
base::StatusOr<geometry::TriangleMesh> ReadMesh(const std::string& path);
/// Millimetres per unit a file declares ("m", "cm", "in"; "mm" or none: 1).
double MillimetresPer(const std::string& unit);
/// ReadMesh with the points in millimetres, whatever unit the file declares (its `units` then
/// "mm"); `note` (optional) says what was converted ("PATH: declared in m, converted to mm"), empty
/// when nothing was. The studio's import and `fringe register` read scans so.
base::StatusOr<geometry::TriangleMesh> ReadMeshInMillimetres(const std::string& path, std::string* note = nullptr);

// Format-specific entry points (used by the dispatchers above and by tests).
base::Status WritePly(const std::string& path, const geometry::TriangleMesh& mesh,
                      const WriteOptions& options);
base::StatusOr<geometry::TriangleMesh> ReadPly(const std::string& path);
base::Status WriteObj(const std::string& path, const geometry::TriangleMesh& mesh,
                      const WriteOptions& options);
base::StatusOr<geometry::TriangleMesh> ReadObj(const std::string& path);

}  // namespace fringe::mesh
