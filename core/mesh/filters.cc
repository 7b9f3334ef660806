#include "core/mesh/filters.h"

#include <algorithm>
#include <cmath>

#include "core/base/parallel.h"

namespace fringe::mesh {

using base::Status;
using geometry::PointCloud;

bool OutlierFilterOptions::Check(std::string* why) const {
  if (neighbours < 1 || neighbours > 24) {
    if (why) *why = "neighbours: must be in 1..24";
    return false;
  }
  if (!(std_ratio > 0)) {
    if (why) *why = "std_ratio: must be > 0";
    return false;
  }
  return true;
}

Status RemoveStatisticalOutliers(const OutlierFilterOptions& opt, PointCloud* cloud,
                                 size_t* removed) {
  std::string why;
  if (!opt.Check(&why)) return Status::InvalidArgument("outlier filter: " + why);
  if (!cloud->organized()) return internal::RemoveStatisticalOutliersPcl(opt, cloud, removed);

  const int w = cloud->width, h = cloud->height, rad = opt.neighbours <= 8 ? 1 : 2;
  const auto& p = cloud->points;
  std::vector<float> mean_dist(p.size(), NAN);
  base::ParallelForRows(h, [&](int r0, int r1) {
    float d[24];
    for (int y = r0; y < r1; ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        if (!PointCloud::IsValid(p[i])) continue;
        int n = 0;
        for (int dy = -rad; dy <= rad; ++dy) {
          const int yy = y + dy;
          if (yy < 0 || yy >= h) continue;
          for (int dx = -rad; dx <= rad; ++dx) {
            const int xx = x + dx;
            if ((dx == 0 && dy == 0) || xx < 0 || xx >= w) continue;
            const Eigen::Vector3f& q = p[static_cast<size_t>(yy) * w + xx];
            if (PointCloud::IsValid(q)) d[n++] = (q - p[i]).norm();
          }
        }
        if (n == 0) continue;  // isolated: handled below
        const int k = std::min(n, opt.neighbours);
        std::partial_sort(d, d + k, d + n);
        float s = 0;
        for (int j = 0; j < k; ++j) s += d[j];
        mean_dist[i] = s / k;
      }
    }
  });
  double sum = 0, sum2 = 0;
  size_t count = 0;
  for (float m : mean_dist) {
    if (!std::isfinite(m)) continue;
    sum += m;
    sum2 += static_cast<double>(m) * m;
    ++count;
  }
  size_t n_removed = 0;
  if (count > 1) {
    const double mean = sum / count;
    const double stddev = std::sqrt(std::max(0.0, sum2 / count - mean * mean));
    const float limit = static_cast<float>(mean + opt.std_ratio * stddev);
    for (size_t i = 0; i < p.size(); ++i) {
      if (!PointCloud::IsValid(p[i])) continue;
      // A point with no valid grid neighbour is isolated: an outlier by construction.
      if (!std::isfinite(mean_dist[i]) || mean_dist[i] > limit) {
        cloud->points[i] = Eigen::Vector3f::Constant(NAN);
        ++n_removed;
      }
    }
  }
  if (removed) *removed = n_removed;
  return Status::Ok();
}

}  // namespace fringe::mesh
