#pragma once
// Analytic scenes for the virtual scanner, in the camera frame (mm): bounded or infinite planes
// with optional checkerboard albedo, spheres and triangle meshes (BVH-accelerated).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_cloud.h"
#include "core/geometry/pose.h"

namespace fringe::sim {

struct Hit {
  double t = std::numeric_limits<double>::infinity();  ///< ray parameter (direction need not be unit)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();    ///< unit, facing the ray origin
  double albedo = 0;                                   ///< diffuse reflectance 0..1
  /// The surface's colour: R, G, B reflectance relative to `albedo` (mean 1; white = 1, 1, 1).
  Eigen::Vector3f colour = Eigen::Vector3f::Ones();
};

/// `rgb` (any positive scale) as a colour of mean 1 (Hit::colour); white for black or invalid.
Eigen::Vector3f Chroma(const Eigen::Vector3d& rgb);

/// A rectangle centre ± half_u·axis_u ± half_v·axis_v (infinite when half sizes are infinite).
struct PlaneObject {
  Eigen::Vector3d center = Eigen::Vector3d(0, 0, 500);
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();
  double half_u = std::numeric_limits<double>::infinity();
  double half_v = std::numeric_limits<double>::infinity();
  double albedo = 0.9;
  double checker_mm = 0;       ///< > 0: checkerboard of this square size (dark squares use checker_albedo)
  double checker_albedo = 0.1;
  int checker_cols = 0, checker_rows = 0;  ///< squares of the pattern (0 = unbounded pattern)
  /// > 0: every square has its own random albedo in [checker_albedo, albedo] and a random colour
  /// (drawn from this seed and the square's index) instead of alternating light and dark.
  uint32_t checker_seed = 0;
  Eigen::Vector3d colour = Eigen::Vector3d::Ones();  ///< R, G, B (its chroma colours the light squares)
  bool background = false;  ///< a wall behind the object: TransformScene leaves it in place
  Eigen::Vector3d Normal() const { return axis_u.cross(axis_v).normalized(); }
};

struct SphereObject {
  Eigen::Vector3d center = Eigen::Vector3d(0, 0, 500);
  double radius = 50;
  double albedo = 0.9;
  Eigen::Vector3d colour = Eigen::Vector3d::Ones();  ///< R, G, B (its chroma, see Chroma)
};

/// Triangle mesh with per-vertex albedo (grey of the vertex colour, or `albedo`) and colour (the
/// vertex colour's chroma, or white).
class MeshObject {
 public:
  MeshObject(geometry::TriangleMesh mesh, double albedo);
  bool Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit* hit) const;
  const geometry::TriangleMesh& mesh() const { return mesh_; }
  double albedo() const { return albedo_; }

 private:
  struct Node {
    Eigen::Vector3f lo, hi;
    int left = -1, right = -1;  ///< children, or -1 for a leaf
    int first = 0, count = 0;   ///< leaf triangles [first, first + count) of order_
  };
  int Build(int first, int count, int depth);
  geometry::TriangleMesh mesh_;
  double albedo_;
  std::vector<Node> nodes_;
  std::vector<int> order_;
  std::vector<Eigen::Vector3f> centroids_;
};

class Scene {
 public:
  std::vector<PlaneObject> planes;
  std::vector<SphereObject> spheres;
  std::vector<std::shared_ptr<const MeshObject>> meshes;
  /// Objects that move between exposures (all but `background` planes); meshes do not move.
  /// The scene with those objects moved by `d` (mm, camera frame).
  Scene Moved(const Eigen::Vector3d& d) const;

  /// Nearest intersection with t in (t_min, t_max). Returns false when nothing is hit.
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min,
                 double t_max, Hit* hit) const;
};

/// Moves every object of the scene rigidly: x_new = moved_from_original * x (camera frame, mm);
/// planes marked `background` stay where they are.
void TransformScene(const geometry::Rigid3& moved_from_original, Scene* scene);

/// The pose that rotates by `yaw_deg` about the vertical axis and `pitch_deg` about the horizontal
/// axis through `pivot`, then shifts by `offset` (the virtual scanner's object pose controls).
geometry::Rigid3 ObjectPose(const Eigen::Vector3d& pivot, double yaw_deg, double pitch_deg,
                            const Eigen::Vector3d& offset);

}  // namespace fringe::sim
