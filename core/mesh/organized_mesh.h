#pragma once
// Triangulating an organized cloud along its pixel grid without bridging depth discontinuities.

#include <string>

#include "core/base/status.h"
#include "core/geometry/camera.h"
#include "core/geometry/point_cloud.h"

namespace fringe::mesh {

struct OrganizedMeshOptions {
  /// An edge is kept when it is shorter than max_edge_factor · (pixel footprint Z/f) and than
  /// max_edge_mm. A 20 mm step at 500 mm with f = 1400 px (footprint 0.36 mm) is cut for any
  /// factor below ~55; steep but continuous surfaces (up to ~80° incidence) survive factor 8.
  double max_edge_factor = 8.0;
  double max_edge_mm = 1e9;
  /// Camera focal length in pixels (for the footprint); required.
  double focal_px = 0;
  /// Keep only vertices used by a face (compacts the mesh); false keeps the organized layout.
  bool drop_unused_vertices = true;
  bool Check(std::string* why) const;
};

/// Two triangles per 2×2 cell whose edges pass the test (one when only three corners do),
/// choosing the shorter diagonal. Faces are counter-clockwise seen from the camera.
base::Status MeshOrganized(const geometry::PointCloud& cloud, const OrganizedMeshOptions& options,
                           geometry::TriangleMesh* mesh);

/// Organizes an unorganized cloud on a camera's pixel grid: each point goes to the pixel it projects
/// to (the nearer point wins), with its colour, quality and normal; pixels without one are NaN.
/// What `fringe mesh --calib` does before meshing a cloud that lost its grid (e.g. a PLY export).
geometry::PointCloud OrganizeOnCamera(const geometry::PointCloud& points, const geometry::PinholeCamera& camera);

/// A cloud (or a mesh's vertices) meshed again on a camera's grid, as `fringe mesh --calib` does:
/// organized on `camera` (OrganizeOnCamera), with `filter` its statistical outliers removed
/// (`*removed` counts them), then meshed with the camera's focal length as the footprint's.
/// kBadInput when no point projects into the camera (the cloud of another rig).
base::Status RemeshOnCamera(const geometry::PointCloud& points, const geometry::PinholeCamera& camera, bool filter,
                            OrganizedMeshOptions options, geometry::TriangleMesh* mesh, size_t* removed);

}  // namespace fringe::mesh
