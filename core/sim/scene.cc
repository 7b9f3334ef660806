#include "core/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace fringe::sim {

namespace {

bool IntersectPlane(const PlaneObject& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                    double t_min, double t_max, Hit* hit) {
  const Eigen::Vector3d n = p.Normal();
  const double den = n.dot(d);
  if (std::abs(den) < 1e-15) return false;
  const double t = n.dot(p.center - o) / den;
  if (!(t > t_min && t < t_max && t < hit->t)) return false;
  const Eigen::Vector3d q = o + t * d - p.center;
  const double a = q.dot(p.axis_u), b = q.dot(p.axis_v);
  if (std::abs(a) > p.half_u || std::abs(b) > p.half_v) return false;
  double albedo = p.albedo;
  bool dark = false;
  if (p.checker_mm > 0) {
    // Squares counted from the rectangle's corner so a bounded board has whole squares.
    const double ua = p.checker_cols > 0 ? a + 0.5 * p.checker_cols * p.checker_mm : a;
    const double vb = p.checker_rows > 0 ? b + 0.5 * p.checker_rows * p.checker_mm : b;
    const long i = static_cast<long>(std::floor(ua / p.checker_mm));
    const long j = static_cast<long>(std::floor(vb / p.checker_mm));
    const bool inside = (p.checker_cols <= 0 || (i >= 0 && i < p.checker_cols)) &&
                        (p.checker_rows <= 0 || (j >= 0 && j < p.checker_rows));
    if (inside && p.checker_seed > 0) {
      // A hash of the square: albedo uniform in [checker_albedo, albedo], and a colour.
      auto mix = [](uint64_t z) {
        z += 0x9E3779B97F4A7C15ull;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
      };
      const uint64_t k = mix(mix(static_cast<uint64_t>(p.checker_seed)) ^ (static_cast<uint64_t>(i) * 0x1000193u) ^
                             (static_cast<uint64_t>(j) << 32));
      auto unit = [&](int n) { return static_cast<double>((mix(k + static_cast<uint64_t>(n)) >> 11) & 0xFFFFF) / 1048575.0; };
      albedo = p.checker_albedo + (p.albedo - p.checker_albedo) * unit(0);
      hit->t = t;
      hit->normal = den < 0 ? n : -n;
      hit->albedo = albedo;
      hit->colour = Chroma(Eigen::Vector3d(0.3 + unit(1), 0.3 + unit(2), 0.3 + unit(3)));
      return true;
    }
    if (inside && ((i + j) & 1)) albedo = p.checker_albedo, dark = true;
  }
  hit->t = t;
  hit->normal = den < 0 ? n : -n;
  hit->albedo = albedo;
  hit->colour = dark ? Eigen::Vector3f::Ones() : Chroma(p.colour);
  return true;
}

bool IntersectSphere(const SphereObject& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                     double t_min, double t_max, Hit* hit) {
  const Eigen::Vector3d oc = o - s.center;
  const double a = d.squaredNorm(), b = oc.dot(d), c = oc.squaredNorm() - s.radius * s.radius;
  const double disc = b * b - a * c;
  if (disc < 0) return false;
  const double sq = std::sqrt(disc);
  double t = (-b - sq) / a;
  if (!(t > t_min)) t = (-b + sq) / a;
  if (!(t > t_min && t < t_max && t < hit->t)) return false;
  hit->t = t;
  Eigen::Vector3d n = (o + t * d - s.center) / s.radius;
  if (n.dot(d) > 0) n = -n;
  hit->normal = n;
  hit->albedo = s.albedo;
  hit->colour = Chroma(s.colour);
  return true;
}

bool RayBox(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, const Eigen::Vector3d& o,
            const Eigen::Vector3d& inv, double t_max) {
  double t0 = 0, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    double a = (lo[k] - o[k]) * inv[k], b = (hi[k] - o[k]) * inv[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

Eigen::Vector3f Chroma(const Eigen::Vector3d& rgb) {
  const double mean = rgb.mean();
  if (!(mean > 0) || !rgb.allFinite() || rgb.minCoeff() < 0) return Eigen::Vector3f::Ones();
  return (rgb / mean).cast<float>();
}

MeshObject::MeshObject(geometry::TriangleMesh mesh, double albedo)
    : mesh_(std::move(mesh)), albedo_(albedo) {
  const auto& p = mesh_.vertices.points;
  centroids_.resize(mesh_.faces.size());
  for (size_t i = 0; i < mesh_.faces.size(); ++i) {
    const auto& f = mesh_.faces[i];
    centroids_[i] = (p[f[0]] + p[f[1]] + p[f[2]]) / 3.0f;
  }
  order_.resize(mesh_.faces.size());
  std::iota(order_.begin(), order_.end(), 0);
  if (!order_.empty()) Build(0, static_cast<int>(order_.size()), 0);
}

int MeshObject::Build(int first, int count, int depth) {
  const auto& p = mesh_.vertices.points;
  Node node;
  node.lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  node.hi = -node.lo;
  for (int i = first; i < first + count; ++i) {
    for (int v : mesh_.faces[order_[i]]) {
      node.lo = node.lo.cwiseMin(p[v]);
      node.hi = node.hi.cwiseMax(p[v]);
    }
  }
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (count <= 4 || depth > 40) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  int axis;
  (node.hi - node.lo).maxCoeff(&axis);
  const int mid = first + count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
                   [&](int a, int b) { return centroids_[a][axis] < centroids_[b][axis]; });
  const int left = Build(first, mid - first, depth + 1);
  const int right = Build(mid, first + count - mid, depth + 1);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

bool MeshObject::Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max,
                           Hit* hit) const {
  if (nodes_.empty()) return false;
  const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  const auto& p = mesh_.vertices.points;
  const auto& colors = mesh_.vertices.colors;
  bool found = false;
  int stack[96];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (!RayBox(n.lo, n.hi, o, inv, std::min(t_max, hit->t))) continue;
    if (n.left >= 0) {
      stack[top++] = n.left;
      stack[top++] = n.right;
      continue;
    }
    for (int i = n.first; i < n.first + n.count; ++i) {
      const auto& f = mesh_.faces[order_[i]];
      // Möller–Trumbore.
      const Eigen::Vector3d a = p[f[0]].cast<double>(), b = p[f[1]].cast<double>(),
                            c = p[f[2]].cast<double>();
      const Eigen::Vector3d e1 = b - a, e2 = c - a, pv = d.cross(e2);
      const double det = e1.dot(pv);
      if (std::abs(det) < 1e-14) continue;
      const double inv_det = 1.0 / det;
      const Eigen::Vector3d tv = o - a;
      const double u = tv.dot(pv) * inv_det;
      if (u < 0 || u > 1) continue;
      const Eigen::Vector3d qv = tv.cross(e1);
      const double v = d.dot(qv) * inv_det;
      if (v < 0 || u + v > 1) continue;
      const double t = e2.dot(qv) * inv_det;
      if (!(t > 1e-9 && t < t_max && t < hit->t)) continue;
      hit->t = t;
      Eigen::Vector3d nn = e1.cross(e2).normalized();
      if (nn.dot(d) > 0) nn = -nn;
      hit->normal = nn;
      if (colors.size() == p.size()) {
        auto grey = [&](int vi) {
          return (0.299 * colors[vi][0] + 0.587 * colors[vi][1] + 0.114 * colors[vi][2]) / 255.0;
        };
        hit->albedo = (1 - u - v) * grey(f[0]) + u * grey(f[1]) + v * grey(f[2]);
        Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
        for (int k = 0; k < 3; ++k)
          rgb += (k == 0 ? 1 - u - v : k == 1 ? u : v) *
                 Eigen::Vector3d(colors[f[k]][0], colors[f[k]][1], colors[f[k]][2]);
        hit->colour = Chroma(rgb);
      } else {
        hit->albedo = albedo_;
        hit->colour = Eigen::Vector3f::Ones();
      }
      found = true;
    }
  }
  return found;
}

void TransformScene(const geometry::Rigid3& t, Scene* scene) {
  for (auto& p : scene->planes) {
    if (p.background) continue;
    p.center = t * p.center;
    p.axis_u = t.rotation * p.axis_u;
    p.axis_v = t.rotation * p.axis_v;
  }
  for (auto& s : scene->spheres) s.center = t * s.center;
  for (auto& m : scene->meshes) {
    geometry::TriangleMesh moved = m->mesh();
    const Eigen::Matrix3f r = t.rotation.cast<float>();
    const Eigen::Vector3f tr = t.translation.cast<float>();
    for (auto& p : moved.vertices.points) p = r * p + tr;
    for (auto& n : moved.vertices.normals) n = r * n;
    m = std::make_shared<MeshObject>(std::move(moved), m->albedo());
  }
}

geometry::Rigid3 ObjectPose(const Eigen::Vector3d& pivot, double yaw_deg, double pitch_deg,
                            const Eigen::Vector3d& offset) {
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitX())).toRotationMatrix();
  return geometry::Rigid3(r, pivot - r * pivot + offset);
}

bool Scene::Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                      double t_max, Hit* hit) const {
  *hit = Hit{};
  bool found = false;
  for (const auto& p : planes) found |= IntersectPlane(p, o, d, t_min, t_max, hit);
  for (const auto& s : spheres) found |= IntersectSphere(s, o, d, t_min, t_max, hit);
  for (const auto& m : meshes) found |= m->Intersect(o, d, std::min(t_max, hit->t), hit);
  return found;
}

Scene Scene::Moved(const Eigen::Vector3d& d) const {
  Scene s = *this;
  for (auto& p : s.planes)
    if (!p.background) p.center += d;
  for (auto& sp : s.spheres) sp.center += d;
  return s;
}

}  // namespace fringe::sim
