#include "core/geometry/triangulation.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace fringe::geometry {

bool IntersectRayPlane(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                       const Plane& plane, double* t) {
  const double denom = plane.normal.dot(direction);
  if (std::abs(denom) < 1e-12 * direction.norm()) return false;
  const double s = -(plane.normal.dot(origin) + plane.d) / denom;
  if (s < 0) return false;
  *t = s;
  return true;
}

bool TriangulateRays(const Eigen::Vector3d& oa, const Eigen::Vector3d& da,
                     const Eigen::Vector3d& ob, const Eigen::Vector3d& db, Eigen::Vector3d* point,
                     double* gap) {
  const Eigen::Vector3d w = oa - ob;
  const double a = da.dot(da), b = da.dot(db), c = db.dot(db), d = da.dot(w), e = db.dot(w);
  const double denom = a * c - b * b;
  if (denom < 1e-12 * a * c) return false;
  const double s = (b * e - c * d) / denom;
  const double t = (a * e - b * d) / denom;
  const Eigen::Vector3d pa = oa + s * da, pb = ob + t * db;
  *point = 0.5 * (pa + pb);
  if (gap) *gap = (pa - pb).norm();
  return true;
}

bool FitPlane(const std::vector<Eigen::Vector3d>& points, Plane* plane, double* rms) {
  if (points.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d q = p - mean;
    scatter += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  if (eig.info() != Eigen::Success) return false;
  const Eigen::Vector3d ev = eig.eigenvalues();
  if (ev(1) <= 1e-12 * std::max(ev(2), 1e-300)) return false;  // collinear
  plane->normal = eig.eigenvectors().col(0).normalized();
  plane->d = -plane->normal.dot(mean);
  if (rms) *rms = std::sqrt(std::max(ev(0), 0.0) / static_cast<double>(points.size()));
  return true;
}

}  // namespace fringe::geometry
