#include "core/mesh/organized_mesh.h"

#include <cmath>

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
  std::vector<std::array<int, 3>> faces;
  faces.reserve(static_cast<size_t>(2) * w * h);
  for (int y = 0; y + 1 < h; ++y) {
    for (int x = 0; x + 1 < w; ++x) {
      // a b
      // c d      (image: x right, y down; seen from the camera, a->c->b is counter-clockwise)
      const int a = y * w + x, b = a + 1, c = a + w, d = c + 1;
      const bool ab = ok(a, b), ac = ok(a, c), bd = ok(b, d), cd = ok(c, d);
      const bool ad = ok(a, d), bc = ok(b, c);
      const bool prefer_ad = ad && (!bc || (p[a] - p[d]).squaredNorm() <= (p[b] - p[c]).squaredNorm());
      if (prefer_ad) {
        if (ab && bd) faces.push_back({a, d, b});
        if (ac && cd) faces.push_back({a, c, d});
      } else if (bc) {
        if (ab && ac) faces.push_back({a, c, b});
        if (bd && cd) faces.push_back({b, c, d});
      }
    }
  }
  mesh->faces = std::move(faces);
  if (!opt.drop_unused_vertices) {
    mesh->vertices = cloud;
    return Status::Ok();
  }
  std::vector<int> remap(p.size(), -1);
  for (const auto& f : mesh->faces)
    for (int v : f) remap[v] = 0;
  PointCloud& out = mesh->vertices;
  out = PointCloud{};
  int next = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (remap[i] < 0) continue;
    remap[i] = next++;
    out.points.push_back(p[i]);
    if (!cloud.normals.empty()) out.normals.push_back(cloud.normals[i]);
    if (!cloud.colors.empty()) out.colors.push_back(cloud.colors[i]);
    if (!cloud.quality.empty()) out.quality.push_back(cloud.quality[i]);
  }
  out.width = next;
  out.height = 1;
  for (auto& f : mesh->faces)
    for (int& v : f) v = remap[v];
  return Status::Ok();
}

}  // namespace fringe::mesh
