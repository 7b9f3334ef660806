#include "core/registration/registration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numeric>
#include <unordered_map>

#include "core/base/logging.h"
#include "core/base/parallel.h"
#include "core/registration/pcl_backend.h"

namespace fringe::registration {
using base::Status;
using geometry::PointCloud;
using geometry::Rigid3;

const char* MethodName(Method method) {
  switch (method) {
    case Method::kPhase: return "phase";
    case Method::kIcp: return "icp";
    case Method::kFeatures: return "features";
  }
  return "?";
}

base::StatusOr<Method> ParseMethod(const std::string& name) {
  if (name == "phase") return Method::kPhase;
  if (name == "icp") return Method::kIcp;
  if (name == "features") return Method::kFeatures;
  return Status::InvalidArgument("unknown registration method '" + name + "' (phase, icp, features)");
}

double RotationAngleDeg(const Eigen::Matrix3d& r) {
  const double c = std::clamp(0.5 * (r.trace() - 1.0), -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

namespace {

// The fewest valid points a scan registered by features or ICP may have (neighbourhoods for
// normals and descriptors, a RANSAC sample of matches).
constexpr size_t kMinPointsForSearch = 100;

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// Points averaged per voxel (with their normals and colours when all inputs have them).
struct Thinned {
  std::vector<Eigen::Vector3f> points, normals;
  std::vector<std::array<uint8_t, 3>> colors;
  std::vector<int> counts;
};

uint64_t VoxelKey(const Eigen::Vector3f& p, float inv) {
  auto c = [&](float v) { return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v * inv)) + (1 << 20)) & 0x1FFFFF; };
  return c(p.x()) | (c(p.y()) << 21) | (c(p.z()) << 42);
}

struct VoxelAccumulator {
  float inv;
  bool with_normals, with_colors;
  std::unordered_map<uint64_t, int> index;
  std::vector<Eigen::Vector3d> sum, nsum, csum;
  std::vector<double> weight;
  std::vector<int> count;
  VoxelAccumulator(double voxel, bool normals, bool colors)
      : inv(static_cast<float>(1.0 / voxel)), with_normals(normals), with_colors(colors) {}
  void Add(const Eigen::Vector3f& p, const Eigen::Vector3f* n, const std::array<uint8_t, 3>* c, double w = 1.0) {
    auto [it, inserted] = index.try_emplace(VoxelKey(p, inv), static_cast<int>(sum.size()));
    if (inserted) {
      sum.emplace_back(Eigen::Vector3d::Zero());
      weight.push_back(0);
      count.push_back(0);
      if (with_normals) nsum.emplace_back(Eigen::Vector3d::Zero());
      if (with_colors) csum.emplace_back(Eigen::Vector3d::Zero());
    }
    const int k = it->second;
    sum[k] += w * p.cast<double>();
    weight[k] += w;
    ++count[k];
    if (with_normals && n) nsum[k] += n->cast<double>();
    if (with_colors && c) csum[k] += Eigen::Vector3d((*c)[0], (*c)[1], (*c)[2]);
  }
  Thinned Result() const {
    Thinned t;
    const size_t n = sum.size();
    t.points.resize(n);
    t.counts = count;
    if (with_normals) t.normals.resize(n);
    if (with_colors) t.colors.resize(n);
    for (size_t k = 0; k < n; ++k) {
      t.points[k] = (sum[k] / weight[k]).cast<float>();
      if (with_normals) {
        const Eigen::Vector3d m = nsum[k];
        t.normals[k] = m.norm() > 0 ? Eigen::Vector3f(m.normalized().cast<float>()) : Eigen::Vector3f::Zero();
      }
      if (with_colors) {
        const Eigen::Vector3d c = csum[k] / count[k];
        t.colors[k] = {static_cast<uint8_t>(c.x() + 0.5), static_cast<uint8_t>(c.y() + 0.5), static_cast<uint8_t>(c.z() + 0.5)};
      }
    }
    return t;
  }
};

// A view ready for pairing: its valid points, a thinned copy with normals and a k-d tree, and for
// the phase method a grid of its points by projector pixel.
struct View {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector2f> projector;
  double spacing = 0;
  std::vector<Eigen::Vector3f> thin, thin_normals;
  std::unique_ptr<internal::NeighbourIndex> thin_index;
  std::unique_ptr<internal::IcpTarget> icp_target;  // icp, features: thin + normals as ICP's target
  std::unique_ptr<internal::FeatureCloud> features;
  // projector grid: cells of 1 px over [u0, u0 + gw) × [v0, v0 + gh), CSR
  int u0 = 0, v0 = 0, gw = 0, gh = 0;
  std::vector<int> cell_start, cell_points;
  double density = 0;  // points per occupied projector pixel
};

void BuildProjectorGrid(View* v) {
  float umin = INFINITY, vmin = INFINITY, umax = -INFINITY, vmax = -INFINITY;
  for (const auto& p : v->projector) {
    umin = std::min(umin, p.x()), umax = std::max(umax, p.x());
    vmin = std::min(vmin, p.y()), vmax = std::max(vmax, p.y());
  }
  v->u0 = static_cast<int>(std::floor(umin)) - 1;
  v->v0 = static_cast<int>(std::floor(vmin)) - 1;
  // Coordinates are within ±65536 and span ≤ 16384 px (RegisterViews checks): a bounded grid.
  v->gw = static_cast<int>(std::ceil(umax)) - v->u0 + 2;
  v->gh = static_cast<int>(std::ceil(vmax)) - v->v0 + 2;
  const size_t cells = static_cast<size_t>(v->gw) * v->gh;
  std::vector<int> count(cells + 1, 0);
  auto cell_of = [&](const Eigen::Vector2f& p) -> long {
    const int cu = static_cast<int>(std::floor(p.x())) - v->u0, cv = static_cast<int>(std::floor(p.y())) - v->v0;
    if (cu < 0 || cv < 0 || cu >= v->gw || cv >= v->gh) return -1;
    return static_cast<long>(cv) * v->gw + cu;
  };
  for (const auto& p : v->projector) {
    const long c = cell_of(p);
    if (c >= 0) ++count[c + 1];
  }
  size_t occupied = 0;
  for (size_t c = 0; c < cells; ++c) occupied += count[c + 1] > 0;
  v->density = occupied ? static_cast<double>(v->projector.size()) / occupied : 0;
  for (size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
  v->cell_start = count;
  v->cell_points.assign(count[cells], 0);
  std::vector<int> fill(count.begin(), count.end() - 1);
  for (size_t i = 0; i < v->projector.size(); ++i) {
    const long c = cell_of(v->projector[i]);
    if (c >= 0) v->cell_points[fill[c]++] = static_cast<int>(i);
  }
}

// The point of view `b` at projector coordinate `uv`: a plane fit X(u, v) = c + J (u, v) of b's
// points within `radius` projector pixels. False where b has too few points there or they do not
// lie on one smooth patch (an edge or an occlusion boundary).
bool PointAtProjector(const View& b, const Eigen::Vector2f& uv, float radius, double max_fit_rms, Eigen::Vector3f* out) {
  const int cu0 = static_cast<int>(std::floor(uv.x() - radius)) - b.u0, cu1 = static_cast<int>(std::floor(uv.x() + radius)) - b.u0;
  const int cv0 = static_cast<int>(std::floor(uv.y() - radius)) - b.v0, cv1 = static_cast<int>(std::floor(uv.y() + radius)) - b.v0;
  if (cu1 < 0 || cv1 < 0 || cu0 >= b.gw || cv0 >= b.gh) return false;
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d rhs = Eigen::Matrix3d::Zero();  // columns: X, Y, Z
  int n = 0;
  int idx[256];
  const float r2 = radius * radius;
  for (int cv = std::max(0, cv0); cv <= std::min(b.gh - 1, cv1); ++cv) {
    for (int cu = std::max(0, cu0); cu <= std::min(b.gw - 1, cu1); ++cu) {
      const size_t c = static_cast<size_t>(cv) * b.gw + cu;
      for (int k = b.cell_start[c]; k < b.cell_start[c + 1]; ++k) {
        const int i = b.cell_points[k];
        const Eigen::Vector2f d = b.projector[i] - uv;
        if (d.squaredNorm() > r2 || n >= 256) continue;
        idx[n++] = i;
        const Eigen::Vector3d a(1.0, d.x(), d.y());
        m += a * a.transpose();
        rhs += a * b.points[i].cast<double>().transpose();
      }
    }
  }
  if (n < 5) return false;
  Eigen::LDLT<Eigen::Matrix3d> ldlt(m);
  if (ldlt.info() != Eigen::Success || !(std::abs(m.determinant()) > 1e-6 * std::pow(m(0, 0), 3) * 1e-3)) return false;
  const Eigen::Matrix3d coef = ldlt.solve(rhs);  // rows: c, ∂X/∂u, ∂X/∂v
  double ss = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2f d = b.projector[idx[k]] - uv;
    const Eigen::Vector3d fit = coef.row(0).transpose() + d.x() * coef.row(1).transpose() + d.y() * coef.row(2).transpose();
    ss += (fit - b.points[idx[k]].cast<double>()).squaredNorm();
  }
  if (!(std::sqrt(ss / n) <= max_fit_rms)) return false;
  *out = coef.row(0).transpose().cast<float>();
  return true;
}

struct Pair {
  Eigen::Vector3f p, q;  // p in view a, q in view b
  Eigen::Vector3f n;     // point-to-plane pairs: q's normal (in b); zero for point-to-point
};

// Rigid a_from_b from pairs, by Umeyama, re-estimated on the pairs within the gate.
Rigid3 RobustUmeyama(std::vector<Pair>* pairs, double min_gate, double fixed_gate, double* rms) {
  Rigid3 t;
  std::vector<Pair>& ps = *pairs;
  for (int round = 0; round < 5 && ps.size() >= 3; ++round) {
    Eigen::Matrix3Xd src(3, ps.size()), dst(3, ps.size());
    for (size_t k = 0; k < ps.size(); ++k) {
      src.col(k) = ps[k].q.cast<double>();
      dst.col(k) = ps[k].p.cast<double>();
    }
    const Eigen::Matrix4d m = Eigen::umeyama(src, dst, false);
    t.rotation = m.topLeftCorner<3, 3>();
    t.translation = m.topRightCorner<3, 1>();
    std::vector<double> r(ps.size());
    for (size_t k = 0; k < ps.size(); ++k) r[k] = (t * ps[k].q.cast<double>() - ps[k].p.cast<double>()).norm();
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double gate = fixed_gate > 0 ? fixed_gate : std::max(min_gate, 4.0 * sorted[sorted.size() / 2]);
    std::vector<Pair> kept;
    kept.reserve(ps.size());
    for (size_t k = 0; k < ps.size(); ++k)
      if (r[k] <= gate) kept.push_back(ps[k]);
    const bool same = kept.size() == ps.size();
    ps.swap(kept);
    if (same) break;
  }
  double ss = 0;
  for (const auto& p : ps) ss += (t * p.q.cast<double>() - p.p.cast<double>()).squaredNorm();
  *rms = ps.empty() ? 0 : std::sqrt(ss / ps.size());
  return t;
}

// Phase pairs between views a and b: for an even sample of a's points, b's point at the same
// projector coordinate. `tried` counts the sample.
std::vector<Pair> PhasePairs(const View& a, const View& b, const RegistrationOptions& o, size_t* tried,
                             size_t* found_count) {
  const size_t n = a.points.size();
  const size_t want = std::max<size_t>(o.max_pairs_per_edge, 1);
  const size_t stride = std::max<size_t>(1, n / (2 * want));
  const size_t samples = (n + stride - 1) / stride;
  std::vector<Pair> found(samples);
  std::vector<uint8_t> ok(samples, 0);
  const double max_fit = 2.0 * std::max(b.spacing, 1e-6);
  // A camera coarser than the projector has fewer than one point per projector pixel: widen the
  // radius so that about 12 of b's points fall inside.
  const float radius = static_cast<float>(std::max(o.projector_radius_px, std::sqrt(12.0 / (M_PI * std::max(b.density, 1e-3)))));
  base::ParallelForRows(static_cast<int>(samples), [&](int s0, int s1) {
    for (int s = s0; s < s1; ++s) {
      const size_t i = static_cast<size_t>(s) * stride;
      Eigen::Vector3f q;
      if (!a.projector[i].allFinite()) continue;
      if (!PointAtProjector(b, a.projector[i], std::min(radius, 8.0f), max_fit, &q)) continue;
      found[s] = {a.points[i], q, Eigen::Vector3f::Zero()};
      ok[s] = 1;
    }
  }, 1024);
  std::vector<Pair> out;
  for (size_t s = 0; s < samples; ++s)
    if (ok[s]) out.push_back(found[s]);
  // The overlap is the share of the sample with a partner, before thinning to `want`.
  *tried = samples;
  *found_count = out.size();
  if (out.size() > want) {  // an even subsample
    std::vector<Pair> sub;
    const double step = static_cast<double>(out.size()) / want;
    for (size_t k = 0; k < want; ++k) sub.push_back(out[static_cast<size_t>(k * step)]);
    out.swap(sub);
  }
  return out;
}

// Closest-point pairs of a's thinned points in b's thinned cloud, with a at `world_from_a` and b at
// `world_from_b`; `tried` counts a's points.
std::vector<Pair> ClosestPairs(const View& a, const View& b, const Rigid3& world_from_a, const Rigid3& world_from_b,
                               double gate, size_t max_pairs, size_t* tried) {
  const Rigid3 b_from_a = world_from_b.Inverse() * world_from_a;
  const Eigen::Matrix3f r = b_from_a.rotation.cast<float>();
  const Eigen::Vector3f t = b_from_a.translation.cast<float>();
  const size_t n = a.thin.size();
  const size_t stride = std::max<size_t>(1, n / std::max<size_t>(max_pairs, 1));
  const size_t samples = (n + stride - 1) / stride;
  std::vector<Pair> found(samples);
  std::vector<uint8_t> ok(samples, 0);
  base::ParallelForRows(static_cast<int>(samples), [&](int s0, int s1) {
    for (int s = s0; s < s1; ++s) {
      const size_t i = static_cast<size_t>(s) * stride;
      const Eigen::Vector3f x = r * a.thin[i] + t;
      float d2 = 0;
      const int j = b.thin_index->Nearest(x, static_cast<float>(gate), &d2);
      if (j < 0 || b.thin_normals[j].squaredNorm() < 0.5f) continue;
      found[s] = {a.thin[i], b.thin[j], b.thin_normals[j]};
      ok[s] = 1;
    }
  }, 512);
  std::vector<Pair> out;
  for (size_t s = 0; s < samples; ++s)
    if (ok[s]) out.push_back(found[s]);
  *tried = samples;
  return out;
}

double PairRms(const std::vector<Pair>& pairs, const Rigid3& a_from_b) {
  if (pairs.empty()) return 0;
  double ss = 0;
  for (const auto& p : pairs) {
    const Eigen::Vector3d d = a_from_b * p.q.cast<double>() - p.p.cast<double>();
    const double e = p.n.squaredNorm() > 0 ? (a_from_b.rotation * p.n.cast<double>()).dot(d) : d.norm();
    ss += e * e;
  }
  return std::sqrt(ss / pairs.size());
}

struct PointToPoint {
  PointToPoint(const Eigen::Vector3f& p, const Eigen::Vector3f& q) : p_(p.cast<double>()), q_(q.cast<double>()) {}
  template <typename T>
  bool operator()(const T* const pose_a, const T* const pose_b, T* residual) const {
    T p[3] = {T(p_.x()), T(p_.y()), T(p_.z())}, q[3] = {T(q_.x()), T(q_.y()), T(q_.z())}, pa[3], qb[3];
    ceres::AngleAxisRotatePoint(pose_a, p, pa);
    ceres::AngleAxisRotatePoint(pose_b, q, qb);
    for (int k = 0; k < 3; ++k) residual[k] = (pa[k] + pose_a[3 + k]) - (qb[k] + pose_b[3 + k]);
    return true;
  }
  Eigen::Vector3d p_, q_;
};

struct PointToPlane {
  PointToPlane(const Pair& pr) : p_(pr.p.cast<double>()), q_(pr.q.cast<double>()), n_(pr.n.cast<double>()) {}
  template <typename T>
  bool operator()(const T* const pose_a, const T* const pose_b, T* residual) const {
    T p[3] = {T(p_.x()), T(p_.y()), T(p_.z())}, q[3] = {T(q_.x()), T(q_.y()), T(q_.z())};
    T n[3] = {T(n_.x()), T(n_.y()), T(n_.z())}, pa[3], qb[3], nw[3];
    ceres::AngleAxisRotatePoint(pose_a, p, pa);
    ceres::AngleAxisRotatePoint(pose_b, q, qb);
    ceres::AngleAxisRotatePoint(pose_b, n, nw);
    residual[0] = T(0);
    for (int k = 0; k < 3; ++k) residual[0] += nw[k] * ((pa[k] + pose_a[3 + k]) - (qb[k] + pose_b[3 + k]));
    return true;
  }
  Eigen::Vector3d p_, q_, n_;
};

std::array<double, 6> ToParams(const Rigid3& t) {
  std::array<double, 6> x{};
  const Eigen::Matrix3d r = t.rotation;  // column-major, as ceres expects
  ceres::RotationMatrixToAngleAxis(r.data(), x.data());
  for (int k = 0; k < 3; ++k) x[3 + k] = t.translation[k];
  return x;
}

Rigid3 FromParams(const std::array<double, 6>& x) {
  Rigid3 t;
  ceres::AngleAxisToRotationMatrix(x.data(), t.rotation.data());
  t.translation = Eigen::Vector3d(x[3], x[4], x[5]);
  return t;
}

struct EdgePairs {
  int a, b;
  std::vector<Pair> pairs;
};

// Joint solve of all registered views' world_from_view over the pairs (view `world` fixed).
void SolveGlobal(const std::vector<EdgePairs>& edges, int world, double huber, int threads, std::vector<Rigid3>* poses,
                 const std::vector<bool>& registered) {
  std::vector<std::array<double, 6>> x(poses->size());
  for (size_t v = 0; v < poses->size(); ++v) x[v] = ToParams((*poses)[v]);
  ceres::Problem problem;
  for (const auto& e : edges) {
    if (!registered[e.a] || !registered[e.b]) continue;
    for (const auto& p : e.pairs) {
      ceres::CostFunction* cost =
          p.n.squaredNorm() > 0
              ? static_cast<ceres::CostFunction*>(new ceres::AutoDiffCostFunction<PointToPlane, 1, 6, 6>(new PointToPlane(p)))
              : new ceres::AutoDiffCostFunction<PointToPoint, 3, 6, 6>(new PointToPoint(p.p, p.q));
      problem.AddResidualBlock(cost, new ceres::HuberLoss(huber), x[e.a].data(), x[e.b].data());
    }
  }
  if (problem.NumResidualBlocks() == 0) return;
  problem.SetParameterBlockConstant(x[world].data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = 30;
  so.num_threads = threads;
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-10;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  for (size_t v = 0; v < poses->size(); ++v)
    if (registered[v] && problem.HasParameterBlock(x[v].data())) (*poses)[v] = FromParams(x[v]);
}

// The extent of the central 90 % of the points on each axis, as a diagonal (stray points far
// off do not count).
double Diagonal(const std::vector<Eigen::Vector3f>& pts) {
  const size_t stride = std::max<size_t>(1, pts.size() / 20000);
  double ss = 0;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<float> v;
    for (size_t i = 0; i < pts.size(); i += stride) v.push_back(pts[i][axis]);
    const size_t lo = v.size() / 20, hi = v.size() - 1 - v.size() / 20;
    std::nth_element(v.begin(), v.begin() + lo, v.end());
    const float a = v[lo];
    std::nth_element(v.begin(), v.begin() + hi, v.end());
    const float b = v[hi];
    ss += static_cast<double>(b - a) * (b - a);
  }
  return std::sqrt(ss);
}

}  // namespace

double MedianSpacing(const PointCloud& cloud) {
  std::vector<Eigen::Vector3f> pts;
  for (const auto& p : cloud.points)
    if (PointCloud::IsValid(p)) pts.push_back(p);
  if (pts.size() < 2) return 0;
  internal::NeighbourIndex index(pts);
  const size_t stride = std::max<size_t>(1, pts.size() / 2000);
  std::vector<float> d;
  for (size_t i = 0; i < pts.size(); i += stride) {
    const float s = index.SecondNearestDistance(pts[i]);
    if (std::isfinite(s)) d.push_back(s);
  }
  if (d.empty()) return 0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

bool RegistrationOptions::Check(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(projector_radius_px)) return fail("projector_radius_px: must be > 0");
  if (!positive(icp_voxel_mm)) return fail("icp_voxel_mm: must be > 0");
  if (!positive(icp_max_distance_mm)) return fail("icp_max_distance_mm: must be > 0");
  if (!positive(feature_voxel_mm)) return fail("feature_voxel_mm: must be > 0");
  if (max_pairs_per_edge < 3 || global_pairs_per_edge < 3 || min_pairs < 3) return fail("pairs: at least 3");
  if (icp_iterations < 1 || ransac_iterations < 1) return fail("iterations: at least 1");
  if (global_rounds < 0) return fail("global_rounds: must be >= 0");
  if (!(min_overlap >= 0 && min_overlap <= 1)) return fail("min_overlap: must be in [0, 1]");
  if (!(std::isfinite(outlier_mm) && outlier_mm >= 0)) return fail("outlier_mm: must be >= 0 (0: from the residuals)");
  if (threads < 0) return fail("threads: must be >= 0 (0: all cores)");
  return true;
}

bool MergeOptions::Check(std::string* why) const {
  if (!(std::isfinite(voxel_mm) && voxel_mm >= 0)) {
    if (why) *why = "voxel_mm: must be >= 0 (0: from the point spacing)";
    return false;
  }
  if (poisson_depth < 1 || poisson_depth > 16) {
    if (why) *why = "poisson_depth: must be in [1, 16]";
    return false;
  }
  return true;
}

base::StatusOr<RegistrationResult> RegisterViews(const std::vector<ScanView>& scans, const RegistrationOptions& o,
                                                 base::JobContext* job) {
  const auto t0 = Clock::now();
  if (std::string why; !o.Check(&why)) return Status::InvalidArgument("register options: " + why);
  if (scans.size() < 2) return Status::BadInput("register: needs at least two scans (got " + std::to_string(scans.size()) + ")");
  if (!(o.icp_voxel_mm > 0) || !(o.feature_voxel_mm > 0) || !(o.icp_max_distance_mm > 0) || !(o.projector_radius_px > 0))
    return Status::InvalidArgument("register: voxel sizes, the ICP distance and the projector radius must be > 0");
  const int threads = o.threads > 0 ? o.threads : std::max(1, cv::getNumThreads());
  const size_t n = scans.size();
  std::vector<View> views(n);
  if (job && !job->BeginStage("prepare", static_cast<int>(n))) return Status::Cancelled();
  for (size_t v = 0; v < n; ++v) {
    const PointCloud& c = scans[v].cloud;
    View& w = views[v];
    // Checked before any search sees them: PCL's kd-trees assert on infinite and huge values.
    if (const size_t bad = c.CountImplausible(); bad > 0)
      return Status::BadInput("register: scan '" + scans[v].name + "': " + std::to_string(bad) + " of " +
                              std::to_string(c.size()) + " points have infinite coordinates or coordinates beyond " +
                              "±1e6 mm (NaN marks a missing point)");
    const bool has_proj = c.projector.size() == c.points.size();
    for (size_t i = 0; i < c.points.size(); ++i) {
      if (!PointCloud::IsValid(c.points[i]) || !c.points[i].allFinite()) continue;
      if (o.method == Method::kPhase) {
        // Projector coordinates beyond any projector (a corrupt file) count as missing.
        if (!has_proj || !c.projector[i].allFinite() || c.projector[i].cwiseAbs().maxCoeff() > 65536.f) continue;
        w.projector.push_back(c.projector[i]);
      }
      w.points.push_back(c.points[i]);
    }
    if (o.method == Method::kPhase && w.points.size() < 3) {
      return Status::BadInput("register: scan '" + scans[v].name + "' has no points with projector coordinates (proj_u, proj_v) " +
                              "in both directions: reconstruct it from vertical and horizontal fringes, or use --method "
                              "features");
    }
    // Features need neighbourhoods for their normals and descriptors and RANSAC a sample of
    // matches; ICP a neighbourhood per point: a handful of points is no scan.
    const size_t needed = o.method == Method::kPhase ? 3 : kMinPointsForSearch;
    if (w.points.size() < needed)
      return Status::BadInput("register: scan '" + scans[v].name + "' has " + std::to_string(w.points.size()) +
                              " valid points; --method " + MethodName(o.method) + " needs at least " + std::to_string(needed));
    PointCloud pc;
    pc.points = w.points;
    w.spacing = MedianSpacing(pc);
    if (job && !job->Step()) return Status::Cancelled();
  }
  // Scans in different units: views of one object do not differ 20× in size (cm: 10×, inch: 25×,
  // m: 1000×).
  const double d0 = Diagonal(views[0].points);
  for (size_t v = 1; v < n; ++v) {
    const double ratio = Diagonal(views[v].points) / std::max(d0, 1e-12);
    if (ratio > 20.0 || ratio < 1.0 / 20.0) {
      return Status::BadInput("register: scan '" + scans[v].name + "' is " + std::to_string(ratio) + "× the size of '" +
                              scans[0].name + "' (extent " + std::to_string(Diagonal(views[v].points)) + " vs " +
                              std::to_string(d0) + "): are the scans in different units? Fringe Studio works in mm");
    }
  }
  // One projector's pixels: a span beyond 16384 px (and a grid of that size) is not honest data.
  if (o.method == Method::kPhase) {
    for (size_t v = 0; v < n; ++v) {
      Eigen::Vector2f lo = Eigen::Vector2f::Constant(INFINITY), hi = -lo;
      for (const auto& q : views[v].projector) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
      if ((hi - lo).maxCoeff() > 16384.f)
        return Status::BadInput("register: scan '" + scans[v].name + "': its projector coordinates (proj_u, proj_v) span " +
                                "more than 16384 px: not one projector's pixels");
    }
  }
  // Thinned copies with normals (facing each view's own origin, its camera).
  base::ParallelForRows(static_cast<int>(n), [&](int v0, int v1) {
    for (int v = v0; v < v1; ++v) {
      View& w = views[v];
      VoxelAccumulator acc(o.icp_voxel_mm, false, false);
      for (const auto& p : w.points) acc.Add(p, nullptr, nullptr);
      w.thin = acc.Result().points;
      w.thin_normals = internal::EstimateNormals(w.thin, 3.0 * o.icp_voxel_mm, Eigen::Vector3f::Zero());
      w.thin_index = std::make_unique<internal::NeighbourIndex>(w.thin);
      if (o.method != Method::kPhase || o.refine_icp) w.icp_target = std::make_unique<internal::IcpTarget>(w.thin, w.thin_normals);
      if (o.method == Method::kFeatures) {
        VoxelAccumulator coarse(o.feature_voxel_mm, false, false);
        for (const auto& p : w.points) coarse.Add(p, nullptr, nullptr);
        const std::vector<Eigen::Vector3f> pts = coarse.Result().points;
        w.features = std::make_unique<internal::FeatureCloud>(
            pts, internal::EstimateNormals(pts, 2.5 * o.feature_voxel_mm, Eigen::Vector3f::Zero()), 5.0 * o.feature_voxel_mm);
      }
      if (o.method == Method::kPhase) BuildProjectorGrid(&w);
    }
  }, 1);

  FRINGE_LOG(kDebug) << "register: prepared " << n << " views in " << Seconds(t0, Clock::now()) << " s";
  // Pairwise: every view pair that overlaps enough becomes an edge.
  RegistrationResult result;
  std::vector<EdgePairs> edge_pairs;
  std::vector<double> best_overlap(n, 0.0);
  std::vector<size_t> best_pairs(n, 0);
  const int pair_count = static_cast<int>(n * (n - 1) / 2);
  if (job && !job->BeginStage("pairs", pair_count)) return Status::Cancelled();
  const double icp_gate = 2.0 * o.icp_voxel_mm;
  // The pairs run two at a time (each pair's work is one thread's: RANSAC, ICP); the edges are
  // then taken in order, as one thread would.
  struct PairWork {
    Edge e;
    std::vector<Pair> pairs;
    bool have = false;
  };
  std::vector<std::pair<size_t, size_t>> todo;
  for (size_t a = 0; a < n; ++a)
    for (size_t b = a + 1; b < n; ++b) todo.emplace_back(a, b);
  std::vector<PairWork> work(todo.size());
  std::mutex job_mutex;
  std::atomic<bool> stopped{false};
  cv::parallel_for_(cv::Range(0, static_cast<int>(todo.size())), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      if (stopped) return;
      const size_t a = todo[k].first, b = todo[k].second;
      Edge& e = work[k].e;
      std::vector<Pair>& pairs = work[k].pairs;
      bool& have = work[k].have;
      e.a = static_cast<int>(a);
      e.b = static_cast<int>(b);
      if (o.method == Method::kPhase) {
        // Query from the smaller view, so the overlap is a fraction of it.
        const bool swap = views[b].points.size() < views[a].points.size();
        const View& qa = views[swap ? b : a];
        const View& qb = views[swap ? a : b];
        size_t tried = 0, found = 0;
        pairs = PhasePairs(qa, qb, o, &tried, &found);
        if (swap)
          for (auto& p : pairs) std::swap(p.p, p.q);
        e.overlap = tried ? static_cast<double>(found) / tried : 0;
        if (pairs.size() >= std::max<size_t>(o.min_pairs, 3)) {
          double rms = 0;
          e.a_from_b = RobustUmeyama(&pairs, 0.5 * std::max(views[a].spacing, views[b].spacing), o.outlier_mm, &rms);
          e.rms_mm = rms;
          have = true;
        }
      } else {
        Rigid3 guess;  // icp: the scans as they are
        bool coarse_ok = true;
        if (o.method == Method::kFeatures) {
          const auto tf = Clock::now();
          double inliers = 0;
          coarse_ok = internal::FeatureAlign(*views[b].features, *views[a].features, 1.5 * o.feature_voxel_mm,
                                             o.ransac_iterations, &guess, &inliers);
          FRINGE_LOG(kDebug) << "register: features " << a << "-" << b << ": " << Seconds(tf, Clock::now()) << " s, inliers "
                             << inliers;
        }
        if (coarse_ok) {
          e.a_from_b = guess;
          have = true;
        }
      }
      if (have && (o.method != Method::kPhase || o.refine_icp)) {
        // PCL ICP (point-to-plane), the gate shrinking over three passes.
        Rigid3 t = e.a_from_b;
        double gate = o.method == Method::kPhase ? icp_gate : o.icp_max_distance_mm;
        // The source side evenly thinned to at most 3000 points: plenty for six parameters.
        std::vector<Eigen::Vector3f> src, src_n;
        const size_t stride = std::max<size_t>(1, views[b].thin.size() / 3000);
        for (size_t i = 0; i < views[b].thin.size(); i += stride) {
          if (views[b].thin_normals[i].squaredNorm() < 0.5f) continue;
          src.push_back(views[b].thin[i]);
          src_n.push_back(views[b].thin_normals[i]);
        }
        for (int pass = 0; pass < 2; ++pass, gate *= 0.25) {
          const auto r = internal::Icp(src, src_n, *views[a].icp_target, t,
                                       std::max(gate, icp_gate), o.icp_iterations);
          if (r.converged) t = r.target_from_source;
        }
        FRINGE_LOG(kDebug) << "register: ICP " << a << "-" << b << " done at " << Seconds(t0, Clock::now()) << " s";
        // Phase pairs are exact correspondences: ICP may only polish, never move far from them.
        const Rigid3 diff = e.a_from_b.Inverse() * t;
        if (o.method != Method::kPhase || (diff.translation.norm() < icp_gate && RotationAngleDeg(diff.rotation) < 0.5))
          e.a_from_b = t;
        if (o.method != Method::kPhase) {
          // The overlap: the smaller view's thinned points with a partner within the gate.
          const bool a_small = views[a].thin.size() <= views[b].thin.size();
          size_t tried = 0;
          Rigid3 world_from_b = e.a_from_b;
          pairs = a_small ? ClosestPairs(views[a], views[b], Rigid3(), world_from_b, icp_gate, o.max_pairs_per_edge, &tried)
                          : ClosestPairs(views[b], views[a], world_from_b, Rigid3(), icp_gate, o.max_pairs_per_edge, &tried);
          e.overlap = tried ? static_cast<double>(pairs.size()) / tried : 0;
          if (!a_small) {
            // Stored as (a point, b point, normal in b): re-find from a's side for the solver.
            pairs = ClosestPairs(views[a], views[b], Rigid3(), world_from_b, icp_gate, o.max_pairs_per_edge, &tried);
          }
          e.rms_mm = PairRms(pairs, e.a_from_b);
        }
      }
      e.pairs = pairs.size();
      std::lock_guard<std::mutex> lock(job_mutex);
      if (job && !stopped && !job->Step()) stopped = true;
    }
  }, static_cast<double>(todo.size()));
  if (stopped) return Status::Cancelled();
  for (PairWork& w : work) {
    const Edge& e = w.e;
    if (w.have && e.pairs >= o.min_pairs && e.overlap >= o.min_overlap) {
      result.edges.push_back(e);
      edge_pairs.push_back({e.a, e.b, std::move(w.pairs)});
    }
    for (int v : {e.a, e.b}) {
      if (e.overlap > best_overlap[v] || (e.overlap == best_overlap[v] && e.pairs > best_pairs[v])) {
        best_overlap[v] = e.overlap;
        best_pairs[v] = e.pairs;
      }
    }
  }
  const auto t1 = Clock::now();

  // Initial poses: a maximum spanning tree (most pairs first) from the first view.
  std::vector<Rigid3> poses(n);
  std::vector<bool> registered(n, false);
  std::vector<int> anchor(n, -1);
  registered[0] = true;
  for (;;) {
    int best = -1;
    for (size_t k = 0; k < result.edges.size(); ++k) {
      const Edge& e = result.edges[k];
      if (registered[e.a] == registered[e.b]) continue;
      if (best < 0 || e.pairs > result.edges[best].pairs) best = static_cast<int>(k);
    }
    if (best < 0) break;
    const Edge& e = result.edges[best];
    if (registered[e.a]) {
      poses[e.b] = poses[e.a] * e.a_from_b;
      registered[e.b] = true;
      anchor[e.b] = e.a;
    } else {
      poses[e.a] = poses[e.b] * e.a_from_b.Inverse();
      registered[e.a] = true;
      anchor[e.a] = e.b;
    }
  }

  // Global alignment.
  if (job && !job->BeginStage("global", std::max(1, o.global_rounds))) return Status::Cancelled();
  auto huber_for = [&](const std::vector<EdgePairs>& eps) {
    std::vector<double> r;
    for (const auto& e : eps) {
      const Rigid3 a_from_b = poses[e.a].Inverse() * poses[e.b];
      for (size_t k = 0; k < e.pairs.size(); k += std::max<size_t>(1, e.pairs.size() / 200))
        r.push_back(PairRms({e.pairs[k]}, a_from_b));
    }
    if (r.empty()) return 1.0;
    std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
    return std::max(2.0 * r[r.size() / 2], 1e-3);
  };
  if (o.global && result.edges.size() > 0) {
    if (o.method == Method::kPhase) {
      SolveGlobal(edge_pairs, 0, huber_for(edge_pairs), threads, &poses, registered);
    } else {
      for (int round = 0; round < std::max(1, o.global_rounds); ++round) {
        const double gate = std::max(icp_gate, o.icp_max_distance_mm * std::pow(0.5, round + 1));
        cv::parallel_for_(cv::Range(0, static_cast<int>(edge_pairs.size())), [&](const cv::Range& range) {
          for (int k = range.start; k < range.end; ++k) {
            EdgePairs& e = edge_pairs[k];
            size_t tried = 0;
            e.pairs = ClosestPairs(views[e.a], views[e.b], poses[e.a], poses[e.b], gate, o.global_pairs_per_edge, &tried);
          }
        }, static_cast<double>(edge_pairs.size()));
        SolveGlobal(edge_pairs, 0, huber_for(edge_pairs), threads, &poses, registered);
        if (job && !job->Step()) return Status::Cancelled();
      }
    }
  }
  const auto t2 = Clock::now();

  // Report.
  result.views.resize(n);
  for (size_t v = 0; v < n; ++v) {
    ViewPose& p = result.views[v];
    p.name = scans[v].name;
    p.registered = registered[v];
    p.anchor = anchor[v];
    p.world_from_view = poses[v];
    p.overlap = best_overlap[v];
    if (!p.registered) {
      p.world_from_view = Rigid3();
      p.reason = "too little overlap with the other views (best " + std::to_string(static_cast<int>(100 * best_overlap[v] + 0.5)) +
                 " % of the smaller view, " + std::to_string(best_pairs[v]) + " pairs; needs " +
                 std::to_string(static_cast<int>(100 * o.min_overlap + 0.5)) + " % and " + std::to_string(o.min_pairs) + ")";
      continue;
    }
    double ss = 0;
    size_t count = 0;
    for (const auto& e : edge_pairs) {
      if ((e.a != static_cast<int>(v) && e.b != static_cast<int>(v)) || !registered[e.a] || !registered[e.b]) continue;
      const Rigid3 a_from_b = poses[e.a].Inverse() * poses[e.b];
      const double r = PairRms(e.pairs, a_from_b);
      ss += r * r * e.pairs.size();
      count += e.pairs.size();
    }
    p.pairs = count;
    p.rms_mm = count ? std::sqrt(ss / count) : 0;
  }
  result.pairing_seconds = Seconds(t0, t1);
  result.global_seconds = Seconds(t1, t2);
  result.seconds = Seconds(t0, Clock::now());
  return result;
}

std::vector<std::vector<float>> PointResiduals(const std::vector<ScanView>& scans, const std::vector<ViewPose>& poses,
                                               double max_distance_mm, double voxel_mm) {
  const size_t n = std::min(scans.size(), poses.size());
  std::vector<std::vector<float>> out(scans.size());
  // Each registered view in the world, thinned.
  std::vector<std::vector<Eigen::Vector3f>> world(n);
  for (size_t v = 0; v < n; ++v) {
    out[v].assign(scans[v].cloud.points.size(), NAN);
    if (!poses[v].registered) continue;
    VoxelAccumulator acc(std::max(voxel_mm, 1e-3), false, false);
    const Eigen::Matrix3f r = poses[v].world_from_view.rotation.cast<float>();
    const Eigen::Vector3f t = poses[v].world_from_view.translation.cast<float>();
    for (const auto& p : scans[v].cloud.points)
      if (PointCloud::IsValid(p) && p.allFinite()) acc.Add(r * p + t, nullptr, nullptr);
    world[v] = acc.Result().points;
  }
  for (size_t v = 0; v < n; ++v) {
    if (!poses[v].registered) continue;
    std::vector<Eigen::Vector3f> others;
    for (size_t k = 0; k < n; ++k)
      if (k != v) others.insert(others.end(), world[k].begin(), world[k].end());
    if (others.empty()) continue;
    internal::NeighbourIndex index(others);
    const Eigen::Matrix3f r = poses[v].world_from_view.rotation.cast<float>();
    const Eigen::Vector3f t = poses[v].world_from_view.translation.cast<float>();
    const auto& pts = scans[v].cloud.points;
    base::ParallelForRows(static_cast<int>(pts.size()), [&](int i0, int i1) {
      for (int i = i0; i < i1; ++i) {
        if (!PointCloud::IsValid(pts[i]) || !pts[i].allFinite()) continue;
        float d2 = 0;
        if (index.Nearest(r * pts[i] + t, static_cast<float>(max_distance_mm), &d2) >= 0) out[v][i] = std::sqrt(d2);
      }
    }, 4096);
  }
  return out;
}

base::StatusOr<MergeResult> MergeViews(const std::vector<ScanView>& scans, const std::vector<ViewPose>& poses,
                                       const MergeOptions& o) {
  if (std::string why; !o.Check(&why)) return Status::InvalidArgument("merge options: " + why);
  if (scans.size() != poses.size())
    return Status::InvalidArgument("merge: " + std::to_string(scans.size()) + " scans but " + std::to_string(poses.size()) + " poses");
  for (size_t v = 0; v < scans.size(); ++v)
    if (const size_t bad = scans[v].cloud.CountImplausible(); poses[v].registered && bad > 0)
      return Status::BadInput("merge: scan '" + scans[v].name + "': " + std::to_string(bad) +
                              " points have infinite coordinates or coordinates beyond ±1e6 mm");
  MergeResult r;
  r.voxel_mm = o.voxel_mm;
  if (!(r.voxel_mm > 0)) {
    for (size_t v = 0; v < scans.size() && !(r.voxel_mm > 0); ++v)
      if (poses[v].registered) r.voxel_mm = 2.0 * MedianSpacing(scans[v].cloud);
  }
  if (!(r.voxel_mm > 0)) return Status::BadInput("merge: no registered view with points");
  bool normals = true, colors = true;
  for (size_t v = 0; v < scans.size(); ++v) {
    if (!poses[v].registered) continue;
    normals = normals && scans[v].cloud.normals.size() == scans[v].cloud.points.size();
    colors = colors && scans[v].cloud.colors.size() == scans[v].cloud.points.size();
  }
  VoxelAccumulator acc(r.voxel_mm, normals, colors);
  for (size_t v = 0; v < scans.size(); ++v) {
    if (!poses[v].registered) continue;
    const PointCloud& c = scans[v].cloud;
    const Eigen::Matrix3f rot = poses[v].world_from_view.rotation.cast<float>();
    const Eigen::Vector3f t = poses[v].world_from_view.translation.cast<float>();
    for (size_t i = 0; i < c.points.size(); ++i) {
      if (!PointCloud::IsValid(c.points[i]) || !c.points[i].allFinite()) continue;
      const Eigen::Vector3f p = rot * c.points[i] + t;
      Eigen::Vector3f nn;
      if (normals) nn = rot * c.normals[i];
      acc.Add(p, normals ? &nn : nullptr, colors ? &c.colors[i] : nullptr);
      ++r.input_points;
    }
  }
  Thinned t = acc.Result();
  r.points.points = std::move(t.points);
  r.points.normals = std::move(t.normals);
  r.points.colors = std::move(t.colors);
  r.points.width = static_cast<int>(r.points.points.size());
  r.points.height = 1;
  if (o.poisson) {
    if (o.poisson_depth < 4 || o.poisson_depth > 12) return Status::InvalidArgument("merge: Poisson depth must be 4..12");
    std::vector<Eigen::Vector3f> normals_for = r.points.normals;
    if (normals_for.size() != r.points.points.size() ||
        std::all_of(normals_for.begin(), normals_for.end(), [](const Eigen::Vector3f& n) { return n.squaredNorm() == 0; })) {
      // Without scan normals: estimated, facing the first registered view's camera.
      Eigen::Vector3f eye = Eigen::Vector3f::Zero();
      for (size_t v = 0; v < poses.size(); ++v)
        if (poses[v].registered) { eye = poses[v].world_from_view.translation.cast<float>(); break; }
      normals_for = internal::EstimateNormals(r.points.points, 3.0 * r.voxel_mm, eye);
    }
    geometry::TriangleMesh surface = internal::PoissonSurface(r.points.points, normals_for, o.poisson_depth);
    // Poisson closes the surface over holes and beyond the data: keep faces near the points.
    internal::NeighbourIndex index(r.points.points);
    const float keep = static_cast<float>(2.0 * r.voxel_mm);
    std::vector<int> remap(surface.vertices.points.size(), -1);
    geometry::TriangleMesh trimmed;
    std::vector<bool> near(surface.vertices.points.size());
    for (size_t i = 0; i < near.size(); ++i) near[i] = index.Nearest(surface.vertices.points[i], keep, nullptr) >= 0;
    for (const auto& f : surface.faces) {
      if (!near[f[0]] || !near[f[1]] || !near[f[2]]) continue;
      std::array<int, 3> g{};
      for (int k = 0; k < 3; ++k) {
        if (remap[f[k]] < 0) {
          remap[f[k]] = static_cast<int>(trimmed.vertices.points.size());
          trimmed.vertices.points.push_back(surface.vertices.points[f[k]]);
        }
        g[k] = remap[f[k]];
      }
      trimmed.faces.push_back(g);
    }
    trimmed.vertices.width = static_cast<int>(trimmed.vertices.points.size());
    trimmed.vertices.height = 1;
    r.surface = std::move(trimmed);
  }
  return r;
}

}  // namespace fringe::registration
