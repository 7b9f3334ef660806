#pragma once
// Statistical outlier removal (Rusu et al. 2008): a point whose mean distance to its k nearest
// neighbours exceeds mean + std_ratio · std over the cloud is removed.
// Organized clouds use their pixel grid for neighbours (fast, exact for scans); unorganized clouds
// use PCL's k-d tree (pcl::StatisticalOutlierRemoval).

#include <cstddef>
#include <string>

#include "core/base/status.h"
#include "core/geometry/point_cloud.h"

namespace fringe::mesh {

struct OutlierFilterOptions {
  int neighbours = 8;       ///< k (organized: the valid points of the (2r+1)² window, r = 1 for k ≤ 8, 2 above)
  /// Threshold in standard deviations (> 0). 5 keeps the Gaussian tail of camera noise (3 would
  /// drop ~2% of a clean scan) and still removes flying pixels at depth edges, which lie many
  /// standard deviations out.
  double std_ratio = 5.0;
  bool Check(std::string* why) const;
};

/// Removes outliers in place. Organized clouds keep their layout (removed points become NaN);
/// unorganized clouds shrink. `removed` (optional) receives the count.
base::Status RemoveStatisticalOutliers(const OutlierFilterOptions& options,
                                       geometry::PointCloud* cloud, size_t* removed = nullptr);

namespace internal {
/// The PCL path, exposed for tests that compare both paths.
base::Status RemoveStatisticalOutliersPcl(const OutlierFilterOptions& options,
                                          geometry::PointCloud* cloud, size_t* removed);
}  // namespace internal

}  // namespace fringe::mesh
