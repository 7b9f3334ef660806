// The only translation unit of the registration that includes PCL.
#include "core/registration/pcl_backend.h"

#include <pcl/conversions.h>
#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/surface/poisson.h>

#include <cmath>

namespace fringe::registration::internal {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToXyz(const std::vector<Eigen::Vector3f>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) (*c)[i].getVector3fMap() = points[i];
  return c;
}

pcl::PointCloud<pcl::PointNormal>::Ptr ToPointNormal(const std::vector<Eigen::Vector3f>& points,
                                                     const std::vector<Eigen::Vector3f>& normals) {
  pcl::PointCloud<pcl::PointNormal>::Ptr c(new pcl::PointCloud<pcl::PointNormal>);
  c->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    (*c)[i].getVector3fMap() = points[i];
    (*c)[i].getNormalVector3fMap() = normals[i];
    (*c)[i].curvature = 0;
  }
  return c;
}

geometry::Rigid3 ToRigid(const Eigen::Matrix4f& m) {
  geometry::Rigid3 r;
  r.rotation = m.topLeftCorner<3, 3>().cast<double>();
  // Re-orthonormalise the single-precision rotation.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r.rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  r.rotation = svd.matrixU() * svd.matrixV().transpose();
  r.translation = m.topRightCorner<3, 1>().cast<double>();
  return r;
}

Eigen::Matrix4f ToMatrix(const geometry::Rigid3& r) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = r.rotation.cast<float>();
  m.topRightCorner<3, 1>() = r.translation.cast<float>();
  return m;
}

}  // namespace

struct NeighbourIndex::Impl {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
};

NeighbourIndex::NeighbourIndex(const std::vector<Eigen::Vector3f>& points) : impl_(std::make_unique<Impl>()) {
  if (!points.empty()) impl_->tree.setInputCloud(ToXyz(points));
}
NeighbourIndex::~NeighbourIndex() = default;

int NeighbourIndex::Nearest(const Eigen::Vector3f& p, float max_distance, float* distance2) const {
  if (!impl_->tree.getInputCloud()) return -1;
  pcl::PointXYZ q;
  q.getVector3fMap() = p;
  pcl::Indices idx(1);
  std::vector<float> d2(1);
  if (impl_->tree.nearestKSearch(q, 1, idx, d2) < 1 || d2[0] > max_distance * max_distance) return -1;
  if (distance2) *distance2 = d2[0];
  return idx[0];
}

float NeighbourIndex::SecondNearestDistance(const Eigen::Vector3f& p) const {
  if (!impl_->tree.getInputCloud()) return NAN;
  pcl::PointXYZ q;
  q.getVector3fMap() = p;
  pcl::Indices idx(2);
  std::vector<float> d2(2);
  if (impl_->tree.nearestKSearch(q, 2, idx, d2) < 2) return NAN;
  return std::sqrt(d2[1]);
}

std::vector<Eigen::Vector3f> EstimateNormals(const std::vector<Eigen::Vector3f>& points, double radius,
                                             const Eigen::Vector3f& viewpoint) {
  auto cloud = ToXyz(points);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setRadiusSearch(radius);
  ne.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  std::vector<Eigen::Vector3f> out(points.size(), Eigen::Vector3f::Zero());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f n = normals[i].getNormalVector3fMap();
    if (n.allFinite()) out[i] = n;
  }
  return out;
}

struct IcpTarget::Impl {
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud;
  pcl::search::KdTree<pcl::PointNormal>::Ptr tree;
};

IcpTarget::IcpTarget(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals)
    : impl(std::make_unique<Impl>()) {
  impl->cloud = ToPointNormal(points, normals);
  impl->tree.reset(new pcl::search::KdTree<pcl::PointNormal>);
  impl->tree->setInputCloud(impl->cloud);
}
IcpTarget::~IcpTarget() = default;

IcpResult Icp(const std::vector<Eigen::Vector3f>& source, const std::vector<Eigen::Vector3f>& source_normals,
              const IcpTarget& target, const geometry::Rigid3& guess, double max_distance, int iterations) {
  pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
  icp.setInputSource(ToPointNormal(source, source_normals));
  icp.setInputTarget(target.impl->cloud);
  icp.setSearchMethodTarget(target.impl->tree, true);  // built once, with its cloud
  icp.setMaxCorrespondenceDistance(max_distance);
  icp.setMaximumIterations(iterations);
  icp.setTransformationEpsilon(1e-9);
  icp.setEuclideanFitnessEpsilon(1e-6);
  pcl::PointCloud<pcl::PointNormal> aligned;
  icp.align(aligned, ToMatrix(guess));
  IcpResult r;
  r.converged = icp.hasConverged();
  r.target_from_source = r.converged ? ToRigid(icp.getFinalTransformation()) : guess;
  return r;
}

using Feature = pcl::FPFHSignature33;

struct FeatureCloud::Impl {
  pcl::PointCloud<pcl::PointNormal>::Ptr points;
  pcl::PointCloud<Feature>::Ptr features;
  // An even subset (at most kSourceSamples) for when the cloud is RANSAC's source.
  pcl::PointCloud<pcl::PointNormal>::Ptr sample_points;
  pcl::PointCloud<Feature>::Ptr sample_features;
};

// RANSAC's source: every hypothesis is scored on all of its points, and a few thousand measure a
// pose's inlier share as well as all of them.
constexpr size_t kSourceSamples = 2500;

FeatureCloud::FeatureCloud(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                           double feature_radius)
    : impl(std::make_unique<Impl>()) {
  impl->points = ToPointNormal(points, normals);
  pcl::FPFHEstimation<pcl::PointNormal, pcl::PointNormal, Feature> fe;
  fe.setInputCloud(impl->points);
  fe.setInputNormals(impl->points);
  fe.setSearchMethod(pcl::search::KdTree<pcl::PointNormal>::Ptr(new pcl::search::KdTree<pcl::PointNormal>));
  fe.setRadiusSearch(feature_radius);
  impl->features.reset(new pcl::PointCloud<Feature>);
  fe.compute(*impl->features);
  impl->sample_points.reset(new pcl::PointCloud<pcl::PointNormal>);
  impl->sample_features.reset(new pcl::PointCloud<Feature>);
  const size_t stride = std::max<size_t>(1, (impl->points->size() + kSourceSamples - 1) / kSourceSamples);
  for (size_t i = 0; i < impl->points->size(); i += stride) {
    impl->sample_points->push_back((*impl->points)[i]);
    impl->sample_features->push_back((*impl->features)[i]);
  }
}
FeatureCloud::~FeatureCloud() = default;
size_t FeatureCloud::size() const { return impl->points->size(); }

bool FeatureAlign(const FeatureCloud& source, const FeatureCloud& target, double max_distance, int iterations,
                  geometry::Rigid3* target_from_source, double* inlier_fraction) {
  pcl::SampleConsensusPrerejective<pcl::PointNormal, pcl::PointNormal, Feature> align;
  align.setInputSource(source.impl->sample_points);
  align.setSourceFeatures(source.impl->sample_features);
  align.setInputTarget(target.impl->points);
  align.setTargetFeatures(target.impl->features);
  align.setMaximumIterations(iterations);
  align.setNumberOfSamples(3);
  align.setCorrespondenceRandomness(5);
  align.setSimilarityThreshold(0.9f);
  align.setMaxCorrespondenceDistance(max_distance);
  align.setInlierFraction(0.2f);
  pcl::PointCloud<pcl::PointNormal> aligned;
  align.align(aligned);
  if (!align.hasConverged()) return false;
  *target_from_source = ToRigid(align.getFinalTransformation());
  const size_t used = source.impl->sample_points->size();
  *inlier_fraction = used ? static_cast<double>(align.getInliers().size()) / used : 0.0;
  return true;
}

geometry::TriangleMesh PoissonSurface(const std::vector<Eigen::Vector3f>& points,
                                      const std::vector<Eigen::Vector3f>& normals, int depth) {
  pcl::Poisson<pcl::PointNormal> poisson;
  poisson.setDepth(depth);
  poisson.setInputCloud(ToPointNormal(points, normals));
  pcl::PolygonMesh mesh;
  poisson.reconstruct(mesh);
  geometry::TriangleMesh out;
  pcl::PointCloud<pcl::PointXYZ> vertices;
  pcl::fromPCLPointCloud2(mesh.cloud, vertices);
  out.vertices.points.reserve(vertices.size());
  for (const auto& v : vertices) out.vertices.points.push_back(v.getVector3fMap());
  out.vertices.width = static_cast<int>(vertices.size());
  out.vertices.height = 1;
  for (const auto& poly : mesh.polygons) {
    for (size_t k = 1; k + 1 < poly.vertices.size(); ++k)
      out.faces.push_back({static_cast<int>(poly.vertices[0]), static_cast<int>(poly.vertices[k]),
                           static_cast<int>(poly.vertices[k + 1])});
  }
  return out;
}

}  // namespace fringe::registration::internal
