#pragma once
// The registration's PCL parts behind a PCL-free interface (PCL's headers are slow to compile and
// stay in pcl_backend.cc): a k-d tree, normals, ICP, FPFH + RANSAC and Poisson.

#include <Eigen/Core>

#include <memory>
#include <vector>

#include "core/geometry/point_cloud.h"
#include "core/geometry/pose.h"

namespace fringe::registration::internal {

/// Nearest neighbours among fixed points (PCL's FLANN k-d tree).
class NeighbourIndex {
 public:
  explicit NeighbourIndex(const std::vector<Eigen::Vector3f>& points);
  ~NeighbourIndex();
  NeighbourIndex(const NeighbourIndex&) = delete;
  NeighbourIndex& operator=(const NeighbourIndex&) = delete;
  /// The nearest point within `max_distance` (its index, and its squared distance), or -1.
  int Nearest(const Eigen::Vector3f& p, float max_distance, float* distance2) const;
  /// The distance to the second-nearest point (the nearest is usually the query itself).
  float SecondNearestDistance(const Eigen::Vector3f& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Normals from the neighbours within `radius`, facing `viewpoint` (zero where too few).
std::vector<Eigen::Vector3f> EstimateNormals(const std::vector<Eigen::Vector3f>& points, double radius,
                                             const Eigen::Vector3f& viewpoint);

struct IcpResult {
  geometry::Rigid3 target_from_source;
  bool converged = false;
};

/// An ICP target: points with normals and their search tree, built once per view and shared by
/// every pair (and thread) that aligns to it.
class IcpTarget {
 public:
  IcpTarget(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals);
  ~IcpTarget();
  IcpTarget(const IcpTarget&) = delete;
  IcpTarget& operator=(const IcpTarget&) = delete;
  struct Impl;
  std::unique_ptr<Impl> impl;
};

/// PCL point-to-plane ICP (IterativeClosestPointWithNormals) from `guess`.
IcpResult Icp(const std::vector<Eigen::Vector3f>& source, const std::vector<Eigen::Vector3f>& source_normals,
              const IcpTarget& target, const geometry::Rigid3& guess, double max_distance, int iterations);

/// Points with normals and FPFH features (computed once per view).
class FeatureCloud {
 public:
  FeatureCloud(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
               double feature_radius);
  ~FeatureCloud();
  FeatureCloud(const FeatureCloud&) = delete;
  FeatureCloud& operator=(const FeatureCloud&) = delete;
  size_t size() const;
  struct Impl;
  std::unique_ptr<Impl> impl;
};

/// Coarse target_from_source by FPFH features + RANSAC (PCL's SampleConsensusPrerejective). The
/// source side is an even subset of at most 2500 of its points (each hypothesis is scored on all
/// of them; ICP refines the result on the full clouds). `inlier_fraction` is the share of that
/// subset within `max_distance` after it. False when RANSAC finds no hypothesis.
bool FeatureAlign(const FeatureCloud& source, const FeatureCloud& target, double max_distance, int iterations,
                  geometry::Rigid3* target_from_source, double* inlier_fraction);

/// Poisson surface of oriented points (PCL), at octree `depth`.
geometry::TriangleMesh PoissonSurface(const std::vector<Eigen::Vector3f>& points,
                                      const std::vector<Eigen::Vector3f>& normals, int depth);

}  // namespace fringe::registration::internal
