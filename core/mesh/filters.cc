#include "core/mesh/filters.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <cmath>

#include "core/base/parallel.h"

namespace fringe::mesh {

using base::Status;
using geometry::PointCloud;

namespace {

// k = 8 on the 3x3 grid neighbourhood: every valid neighbour counts, so no sorting is needed and
// the distances of each row vectorise (positions copied to structure-of-arrays rows, NaN = none).
void MeanNeighbourDistance8(const PointCloud& cloud, std::vector<float>* mean_dist) {
  const int w = cloud.width, h = cloud.height;
  const auto& p = cloud.points;
  base::ParallelForRows(h, [&](int r0, int r1) {
    // Rows y-1, y, y+1 padded by one NaN column on each side.
    std::vector<float> buf(9 * (w + 2), NAN);
    auto row_ptr = [&](int slot, int axis) { return buf.data() + (3 * slot + axis) * (w + 2) + 1; };
    auto load = [&](int slot, int y) {
      float* xs = row_ptr(slot, 0);
      float* ys = row_ptr(slot, 1);
      float* zs = row_ptr(slot, 2);
      if (y < 0 || y >= h) {
        std::fill(xs, xs + w, NAN);
        std::fill(ys, ys + w, NAN);
        std::fill(zs, zs + w, NAN);
        return;
      }
      const Eigen::Vector3f* src = p.data() + static_cast<size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        xs[x] = src[x].x();
        ys[x] = src[x].y();
        zs[x] = src[x].z();
      }
    };
    std::vector<float> acc(w), cnt(w);
    for (int y = r0; y < r1; ++y) {
      load(0, y - 1);
      load(1, y);
      load(2, y + 1);
      std::fill(acc.begin(), acc.end(), 0.0f);
      std::fill(cnt.begin(), cnt.end(), 0.0f);
      const float* __restrict cx = row_ptr(1, 0);
      const float* __restrict cy = row_ptr(1, 1);
      const float* __restrict cz = row_ptr(1, 2);
      float* __restrict a = acc.data();
      float* __restrict n = cnt.data();
      for (int slot = 0; slot < 3; ++slot) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (slot == 1 && dx == 0) continue;
          const float* __restrict qx = row_ptr(slot, 0) + dx;
          const float* __restrict qy = row_ptr(slot, 1) + dx;
          const float* __restrict qz = row_ptr(slot, 2) + dx;
          for (int x = 0; x < w; ++x) {
            const float ex = qx[x] - cx[x], ey = qy[x] - cy[x], ez = qz[x] - cz[x];
            const float d = std::sqrt(ex * ex + ey * ey + ez * ez);
            const bool valid = d == d;  // NaN when either point is missing
            a[x] += valid ? d : 0.0f;
            n[x] += valid ? 1.0f : 0.0f;
          }
        }
      }
      float* out = mean_dist->data() + static_cast<size_t>(y) * w;
      for (int x = 0; x < w; ++x) out[x] = n[x] > 0 ? a[x] / n[x] : NAN;
    }
  }, 16);
}

}  // namespace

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
  if (const size_t bad = cloud->CountImplausible(); bad > 0)
    return Status::BadInput("outlier filter: " + std::to_string(bad) + " of " + std::to_string(cloud->size()) +
                            " points have infinite coordinates or coordinates beyond ±1e6 mm (NaN marks a missing point)");
  if (!cloud->organized()) return internal::RemoveStatisticalOutliersPcl(opt, cloud, removed);

  const int w = cloud->width, h = cloud->height, rad = opt.neighbours <= 8 ? 1 : 2;
  const auto& p = cloud->points;
  std::vector<float> mean_dist(p.size(), NAN);
  if (opt.neighbours == 8) {
    MeanNeighbourDistance8(*cloud, &mean_dist);
  } else {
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
          if (k < n) std::nth_element(d, d + k - 1, d + n);  // the k smallest first, any order
          float s = 0;
          for (int j = 0; j < k; ++j) s += d[j];
          mean_dist[i] = s / k;
        }
      }
    });
  }
  // Mean and standard deviation of the finite mean distances, in parallel blocks.
  std::mutex mutex;
  double sum = 0, sum2 = 0;
  size_t count = 0;
  base::ParallelForRows(h, [&](int r0, int r1) {
    double s = 0, s2 = 0;
    size_t c = 0;
    for (size_t i = static_cast<size_t>(r0) * w; i < static_cast<size_t>(r1) * w; ++i) {
      const float m = mean_dist[i];
      if (!std::isfinite(m)) continue;
      s += m;
      s2 += static_cast<double>(m) * m;
      ++c;
    }
    std::lock_guard<std::mutex> lock(mutex);
    sum += s;
    sum2 += s2;
    count += c;
  });
  std::atomic<size_t> n_removed{0};
  if (count > 1) {
    const double mean = sum / count;
    const double stddev = std::sqrt(std::max(0.0, sum2 / count - mean * mean));
    const float limit = static_cast<float>(mean + opt.std_ratio * stddev);
    base::ParallelForRows(h, [&](int r0, int r1) {
      size_t n = 0;
      for (size_t i = static_cast<size_t>(r0) * w; i < static_cast<size_t>(r1) * w; ++i) {
        if (!PointCloud::IsValid(p[i])) continue;
        // A point with no valid grid neighbour is isolated: an outlier by construction.
        if (!(mean_dist[i] <= limit)) {
          cloud->points[i] = Eigen::Vector3f::Constant(NAN);
          ++n;
        }
      }
      n_removed += n;
    });
  }
  if (removed) *removed = n_removed.load();
  return Status::Ok();
}

}  // namespace fringe::mesh
