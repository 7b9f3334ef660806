#pragma once
// Ray–plane and ray–ray triangulation, and least-squares plane fitting.

#include <Eigen/Core>

#include <vector>

namespace fringe::geometry {

/// A plane n·x + d = 0 with |n| = 1.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0;
  double SignedDistance(const Eigen::Vector3d& x) const { return normal.dot(x) + d; }
};

/// Intersects origin + t·direction with the plane. Returns false when (nearly) parallel or when
/// t < 0 (behind the origin); `t` receives the ray parameter.
bool IntersectRayPlane(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                       const Plane& plane, double* t);

/// Midpoint of the shortest segment between two rays. Returns false for (nearly) parallel rays.
/// `gap` (optional) receives the length of that segment, a measure of inconsistency.
bool TriangulateRays(const Eigen::Vector3d& origin_a, const Eigen::Vector3d& dir_a,
                     const Eigen::Vector3d& origin_b, const Eigen::Vector3d& dir_b,
                     Eigen::Vector3d* point, double* gap = nullptr);

/// Total least-squares plane through the points (smallest eigenvector of the scatter matrix).
/// Returns false for fewer than 3 points or collinear points. `rms` (optional) receives the RMS
/// of the point-to-plane distances.
bool FitPlane(const std::vector<Eigen::Vector3d>& points, Plane* plane, double* rms = nullptr);

}  // namespace fringe::geometry
