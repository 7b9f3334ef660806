// The only translation unit that includes PCL (slow headers).
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "core/mesh/filters.h"

namespace fringe::mesh::internal {

base::Status RemoveStatisticalOutliersPcl(const OutlierFilterOptions& opt,
                                          geometry::PointCloud* cloud, size_t* removed) {
  geometry::PointCloud compact = cloud->Compacted();
  if (compact.size() <= static_cast<size_t>(opt.neighbours)) {
    if (removed) *removed = cloud->size() - compact.size();
    *cloud = compact;
    return base::Status::Ok();
  }
  auto input = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  input->resize(compact.size());
  for (size_t i = 0; i < compact.size(); ++i) {
    (*input)[i].x = compact.points[i].x();
    (*input)[i].y = compact.points[i].y();
    (*input)[i].z = compact.points[i].z();
  }
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor(true);
  sor.setInputCloud(input);
  sor.setMeanK(opt.neighbours);
  sor.setStddevMulThresh(opt.std_ratio);
  pcl::Indices kept;
  sor.filter(kept);
  geometry::PointCloud out;
  for (int idx : kept) {
    out.points.push_back(compact.points[idx]);
    if (!compact.normals.empty()) out.normals.push_back(compact.normals[idx]);
    if (!compact.colors.empty()) out.colors.push_back(compact.colors[idx]);
    if (!compact.quality.empty()) out.quality.push_back(compact.quality[idx]);
    if (!compact.projector.empty()) out.projector.push_back(compact.projector[idx]);
  }
  out.width = static_cast<int>(out.points.size());
  out.height = 1;
  if (removed) *removed = cloud->size() - out.size();
  *cloud = std::move(out);
  return base::Status::Ok();
}

}  // namespace fringe::mesh::internal
