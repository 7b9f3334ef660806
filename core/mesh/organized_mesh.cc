#include "core/mesh/organized_mesh.h"

#include "core/mesh/filters.h"

#include "core/base/parallel.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <cmath>
#include <opencv2/core/utility.hpp>

namespace fringe::mesh {

using base::Status;
using geometry::PointCloud;

bool OrganizedMeshOptions::Check(std::string* why) const {
  if (!(max_edge_factor > 0) || !(max_edge_mm > 0)) {
    if (why) *why = "max_edge_factor/max_edge_mm: must be > 0";
    return false;
  }
  if (!(focal_px > 0)) {
    if (why) *why = "focal_px: must be > 0 (the camera focal length)";
    return false;
  }
  return true;
}

Status MeshOrganized(const PointCloud& cloud, const OrganizedMeshOptions& opt,
                     geometry::TriangleMesh* mesh) {
  std::string why;
  if (!opt.Check(&why)) return Status::InvalidArgument("mesh options: " + why);
  if (!cloud.organized()) return Status::BadInput("organized meshing needs an organized cloud");
  const int w = cloud.width, h = cloud.height;
  const auto& p = cloud.points;
  const float factor = static_cast<float>(opt.max_edge_factor / opt.focal_px);
  const float abs_limit = static_cast<float>(opt.max_edge_mm);
  auto ok = [&](size_t a, size_t b) {
    if (!PointCloud::IsValid(p[a]) || !PointCloud::IsValid(p[b])) return false;
    const float limit = std::min(abs_limit, factor * std::min(p[a].z(), p[b].z()));
    return (p[a] - p[b]).squaredNorm() <= limit * limit;
  };
  // Rows in parallel into per-block lists, concatenated in row order (deterministic output).
  constexpr int kRowsPerBlock = 16;
  const int blocks = std::max(0, (h - 1 + kRowsPerBlock - 1) / kRowsPerBlock);
  std::vector<std::vector<std::array<int, 3>>> block_faces(blocks);
  cv::parallel_for_(cv::Range(0, blocks), [&](const cv::Range& range) {
    for (int blk = range.start; blk < range.end; ++blk) {
      auto& faces = block_faces[blk];
      faces.reserve(static_cast<size_t>(2) * w * kRowsPerBlock);
      const int y1 = std::min(h - 1, (blk + 1) * kRowsPerBlock);
      for (int y = blk * kRowsPerBlock; y < y1; ++y) {
        for (int x = 0; x + 1 < w; ++x) {
          // a b
          // c d      (image: x right, y down; seen from the camera, a->c->b is counter-clockwise)
          const int a = y * w + x, b = a + 1, c = a + w, d = c + 1;
          if (!PointCloud::IsValid(p[a]) + !PointCloud::IsValid(p[b]) + !PointCloud::IsValid(p[c]) +
                  !PointCloud::IsValid(p[d]) > 1)
            continue;  // fewer than 3 corners: no face
          const bool ab = ok(a, b), ac = ok(a, c), bd = ok(b, d), cd = ok(c, d);
          const bool ad = ok(a, d), bc = ok(b, c);
          const bool prefer_ad =
              ad && (!bc || (p[a] - p[d]).squaredNorm() <= (p[b] - p[c]).squaredNorm());
          if (prefer_ad) {
            if (ab && bd) faces.push_back({a, d, b});
            if (ac && cd) faces.push_back({a, c, d});
          } else if (bc) {
            if (ab && ac) faces.push_back({a, c, b});
            if (bd && cd) faces.push_back({b, c, d});
          }
        }
      }
    }
  });
  size_t total = 0;
  std::vector<size_t> face_offset(blocks + 1, 0);
  for (int b = 0; b < blocks; ++b) face_offset[b + 1] = face_offset[b] + block_faces[b].size();
  total = face_offset[blocks];
  mesh->faces.resize(total);  // reuses the capacity of the previous scan
  if (!opt.drop_unused_vertices) {
    cv::parallel_for_(cv::Range(0, blocks), [&](const cv::Range& range) {
      for (int b = range.start; b < range.end; ++b)
        std::copy(block_faces[b].begin(), block_faces[b].end(), mesh->faces.begin() + face_offset[b]);
    });
    mesh->vertices = cloud;
    return Status::Ok();
  }
  // Compaction, all in parallel: mark used vertices (relaxed atomic bytes: neighbouring blocks
  // share a row), count per row, prefix-sum the rows, then renumber and copy.
  std::unique_ptr<std::atomic<uint8_t>[]> used(new std::atomic<uint8_t>[p.size()]);
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (size_t i = static_cast<size_t>(r0) * w; i < static_cast<size_t>(r1) * w; ++i)
      used[i].store(0, std::memory_order_relaxed);
  });
  cv::parallel_for_(cv::Range(0, blocks), [&](const cv::Range& range) {
    for (int b = range.start; b < range.end; ++b)
      for (const auto& f : block_faces[b])
        for (int v : f) used[v].store(1, std::memory_order_relaxed);
  });
  std::vector<int> row_start(h + 1, 0);
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      int n = 0;
      for (size_t i = static_cast<size_t>(y) * w; i < static_cast<size_t>(y + 1) * w; ++i)
        n += used[i].load(std::memory_order_relaxed);
      row_start[y + 1] = n;
    }
  });
  for (int y = 0; y < h; ++y) row_start[y + 1] += row_start[y];
  const int next = row_start[h];
  PointCloud& out = mesh->vertices;
  out.points.resize(next);
  out.normals.resize(cloud.normals.empty() ? 0 : next);
  out.colors.resize(cloud.colors.empty() ? 0 : next);
  out.quality.resize(cloud.quality.empty() ? 0 : next);
  out.projector.resize(cloud.projector.empty() ? 0 : next);
  std::vector<int> remap(p.size());
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      int k = row_start[y];
      for (size_t i = static_cast<size_t>(y) * w; i < static_cast<size_t>(y + 1) * w; ++i) {
        if (!used[i].load(std::memory_order_relaxed)) continue;
        remap[i] = k;
        out.points[k] = p[i];
        if (!out.normals.empty()) out.normals[k] = cloud.normals[i];
        if (!out.colors.empty()) out.colors[k] = cloud.colors[i];
        if (!out.quality.empty()) out.quality[k] = cloud.quality[i];
        if (!out.projector.empty()) out.projector[k] = cloud.projector[i];
        ++k;
      }
    }
  });
  out.width = next;
  out.height = 1;
  cv::parallel_for_(cv::Range(0, blocks), [&](const cv::Range& range) {
    for (int b = range.start; b < range.end; ++b) {
      auto dst = mesh->faces.begin() + face_offset[b];
      for (const auto& f : block_faces[b]) *dst++ = {remap[f[0]], remap[f[1]], remap[f[2]]};
    }
  });
  return Status::Ok();
}

geometry::PointCloud OrganizeOnCamera(const geometry::PointCloud& v, const geometry::PinholeCamera& cam) {
  geometry::PointCloud grid;
  grid.width = cam.width;
  grid.height = cam.height;
  const size_t n = static_cast<size_t>(cam.width) * cam.height;
  grid.points.assign(n, Eigen::Vector3f::Constant(NAN));
  if (!v.colors.empty()) grid.colors.assign(n, {0, 0, 0});
  if (!v.quality.empty()) grid.quality.assign(n, 0.f);
  if (!v.normals.empty()) grid.normals.assign(n, Eigen::Vector3f::Zero());
  if (!v.projector.empty()) grid.projector.assign(n, Eigen::Vector2f::Constant(NAN));
  for (size_t i = 0; i < v.points.size(); ++i) {
    Eigen::Vector2d px;
    if (!cam.Project(v.points[i].cast<double>(), &px)) continue;
    const long x = std::lround(px.x()), y = std::lround(px.y());
    if (x < 0 || y < 0 || x >= cam.width || y >= cam.height) continue;
    const size_t k = static_cast<size_t>(y) * cam.width + x;
    if (geometry::PointCloud::IsValid(grid.points[k]) && grid.points[k].z() <= v.points[i].z()) continue;
    grid.points[k] = v.points[i];
    if (!v.colors.empty()) grid.colors[k] = v.colors[i];
    if (!v.quality.empty()) grid.quality[k] = v.quality[i];
    if (!v.normals.empty()) grid.normals[k] = v.normals[i];
    if (!v.projector.empty()) grid.projector[k] = v.projector[i];
  }
  return grid;
}

base::Status RemeshOnCamera(const geometry::PointCloud& points, const geometry::PinholeCamera& camera, bool filter,
                            OrganizedMeshOptions options, geometry::TriangleMesh* mesh, size_t* removed) {
  if (removed) *removed = 0;
  geometry::PointCloud grid = OrganizeOnCamera(points, camera);
  size_t on_camera = 0;
  for (const auto& p : grid.points) on_camera += std::isfinite(p.z());
  if (on_camera == 0)
    return base::Status::BadInput("no point projects into the " + std::to_string(camera.width) + "x" +
                                  std::to_string(camera.height) + " camera (the cloud of another rig?)");
  if (filter) {
    size_t n = 0;
    FRINGE_RETURN_IF_ERROR(RemoveStatisticalOutliers({}, &grid, &n));
    if (removed) *removed = n;
  }
  options.focal_px = 0.5 * (camera.fx + camera.fy);
  return MeshOrganized(grid, options, mesh);
}

}  // namespace fringe::mesh
