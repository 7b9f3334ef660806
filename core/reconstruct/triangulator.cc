#include "core/reconstruct/triangulator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/base/check.h"
#include "core/base/parallel.h"
#include "core/reconstruct/cubic.h"

namespace fringe::reconstruct {

using base::Status;
using geometry::PointCloud;

const std::vector<MethodInfo>& Methods() {
  static const std::vector<MethodInfo> table = {
      {Method::kNonlinear, "nonlinear", "Camera nonlinear",
       "camera rays with the lens distortion undone, projector plane from the phase (default)", false},
      {Method::kLinear, "linear", "Linear", "pinhole camera and projector, no distortion", false},
      {Method::kEightImage, "eight-image", "Eight-image (both directions)",
       "camera and projector rays from absolute u and v, both lens models (needs both fringe directions)", true},
      {Method::kIterative, "iterative", "Iterative (projector distortion)",
       "projector plane corrected for its lens distortion by fixed-point iteration", false},
      {Method::kCubic, "cubic", "Cubic (projector k1)", "projector k1 solved in closed form (Cardano)", false},
  };
  return table;
}

const MethodInfo& MethodInfoFor(Method m) {
  for (const auto& i : Methods())
    if (i.method == m) return i;
  FRINGE_CHECK_MSG(false, "unknown triangulation method");
  return Methods().front();
}

const char* MethodName(Method m) {
  for (const auto& i : Methods())
    if (i.method == m) return i.name;
  return "?";
}

std::string MethodNames(const char* separator) {
  std::string s;
  for (const auto& i : Methods()) s += std::string(s.empty() ? "" : separator) + i.name;
  return s;
}

bool ParseMethod(const std::string& name, Method* m) {
  for (const auto& i : Methods()) {
    if (name == i.name) {
      *m = i.method;
      return true;
    }
  }
  return false;
}

bool TriangulationOptions::Check(std::string* why) const {
  if (!(min_depth_mm > 0) || !(max_depth_mm > min_depth_mm)) {
    if (why) *why = "min_depth_mm/max_depth_mm: need 0 < min < max";
    return false;
  }
  if (!(normal_max_gap > 0)) {
    if (why) *why = "normal_max_gap: must be > 0";
    return false;
  }
  if (iterations < 1 || iterations > 20) {
    if (why) *why = "iterations: must be in [1, 20]";
    return false;
  }
  return true;
}

namespace {

// A point's RGB from the decode's texture: the colour texture (B, G, R) when there is one, else
// grey; `scale` maps the captures' full scale to 255.
inline std::array<uint8_t, 3> TextureColour(float grey, const cv::Vec3f* colour, float scale) {
  const auto level = [&](float t) { return static_cast<uint8_t>(std::clamp(t * scale, 0.0f, 255.0f) + 0.5f); };
  if (colour) return {level((*colour)[2]), level((*colour)[1]), level((*colour)[0])};
  const uint8_t g = level(grey);
  return {g, g, g};
}

}  // namespace

base::StatusOr<std::shared_ptr<const Triangulator>> Triangulator::Create(
    const geometry::RigCalibration& rig, const TriangulationOptions& options) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("triangulation options: " + why);
  if (!rig.Check(&why)) return Status::InvalidArgument("calibration: " + why);
  std::shared_ptr<Triangulator> t(new Triangulator());
  t->rig_ = rig;
  t->options_ = options;
  if (options.method == Method::kLinear) {
    const auto& cam = rig.camera;
    t->rays_.create(cam.height, cam.width, CV_32FC2);
    for (int r = 0; r < cam.height; ++r) {
      auto* row = t->rays_.ptr<cv::Vec2f>(r);
      for (int c = 0; c < cam.width; ++c) {
        const Eigen::Vector2d x = cam.PixelToNormalizedLinear(Eigen::Vector2d(c, r));
        row[c] = cv::Vec2f(static_cast<float>(x.x()), static_cast<float>(x.y()));
      }
    }
  } else {
    t->rays_ = rig.camera.NormalizedRayMap();
  }
  Eigen::Matrix<double, 3, 4> rt;
  rt.leftCols<3>() = rig.projector_from_camera.rotation;
  rt.col(3) = rig.projector_from_camera.translation;
  t->projection_ = rig.projector.K() * rt;
  const cv::Size size = t->rays_.size();
  t->row1_dot_.create(size, CV_32F);
  t->row2_dot_.create(size, CV_32F);
  t->row3_dot_.create(size, CV_32F);
  const Eigen::Matrix<double, 3, 4>& p = t->projection_;
  base::ParallelForRows(size.height, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const cv::Vec2f* ray = t->rays_.ptr<cv::Vec2f>(y);
      float* d1 = t->row1_dot_.ptr<float>(y);
      float* d2 = t->row2_dot_.ptr<float>(y);
      float* d3 = t->row3_dot_.ptr<float>(y);
      for (int x = 0; x < size.width; ++x) {
        const double dx = ray[x][0], dy = ray[x][1];
        d1[x] = static_cast<float>(p(0, 0) * dx + p(0, 1) * dy + p(0, 2));
        d2[x] = static_cast<float>(p(1, 0) * dx + p(1, 1) * dy + p(1, 2));
        d3[x] = static_cast<float>(p(2, 0) * dx + p(2, 1) * dy + p(2, 2));
      }
    }
  });
  return std::shared_ptr<const Triangulator>(t);
}

Status Triangulator::Triangulate(const decode::DecodeResult& dec, PointCloud* cloud,
                                 cv::Mat* depth) const {
  const cv::Size size = dec.mask.size();
  if (size.width != rig_.camera.width || size.height != rig_.camera.height) {
    return Status::BadInput("captures are " + std::to_string(size.width) + "x" +
                            std::to_string(size.height) + " but the calibration's camera is " +
                            std::to_string(rig_.camera.width) + "x" +
                            std::to_string(rig_.camera.height));
  }
  // With both directions decoded, the one across the baseline: the camera centre in the projector
  // frame is t, and u^p changes with depth in proportion to t_x, v^p to t_y (a camera above the
  // projector sees vertical fringes move along themselves: no depth in u^p).
  const Eigen::Vector3d& baseline = rig_.projector_from_camera.translation;
  const bool use_u = dec.vertical.present &&
                     (!dec.horizontal.present || std::abs(baseline.x()) >= std::abs(baseline.y()));
  if (options_.method == Method::kEightImage && !(dec.vertical.present && dec.horizontal.present)) {
    return Status::BadInput(
        "the eight-image method needs vertical and horizontal fringes in the captures");
  }
  if (!dec.vertical.present && !dec.horizontal.present)
    return Status::BadInput("no decoded fringe direction");

  cloud->width = size.width;
  cloud->height = size.height;
  const size_t n = static_cast<size_t>(size.area());
  // Sized here, written in full by the parallel rows below (no serial clearing pass).
  cloud->points.resize(n);
  cloud->quality.resize(n);
  cloud->colors.resize(n);
  cloud->projector.resize(n);
  cloud->normals.clear();
  if (depth) depth->create(size, CV_32F);

  const Eigen::Matrix<double, 3, 4>& p = projection_;
  const int row_sel = use_u ? 0 : 1;
  const float f1 = static_cast<float>(p(row_sel, 3)), f3 = static_cast<float>(p(2, 3));
  const cv::Mat& row_dot = use_u ? row1_dot_ : row2_dot_;
  const Eigen::Matrix3d& rp = rig_.projector_from_camera.rotation;
  const Eigen::Vector3d& tp = rig_.projector_from_camera.translation;
  const float zmin = static_cast<float>(options_.min_depth_mm);
  const float zmax = static_cast<float>(options_.max_depth_mm);
  const float tex_scale = static_cast<float>(255.0 / dec.full_scale);
  const bool eight = options_.method == Method::kEightImage;
  const bool closed_form = options_.method == Method::kLinear || options_.method == Method::kNonlinear;

  base::ParallelForRows(size.height, [&](int r0, int r1) {
    std::vector<float> zbuf(size.width);
    for (int y = r0; y < r1; ++y) {
      const cv::Vec2f* ray = rays_.ptr<cv::Vec2f>(y);
      const uint8_t* __restrict mask = dec.mask.ptr<uint8_t>(y);
      const float* __restrict coord =
          (use_u ? dec.vertical.coordinate : dec.horizontal.coordinate).ptr<float>(y);
      const float* tex = dec.texture.ptr<float>(y);
      const cv::Vec3f* ctex = dec.colour_texture.empty() ? nullptr : dec.colour_texture.ptr<cv::Vec3f>(y);
      const float* q = dec.quality.ptr<float>(y);
      const float* pu = dec.vertical.present ? dec.vertical.coordinate.ptr<float>(y) : nullptr;
      const float* pv = dec.horizontal.present ? dec.horizontal.coordinate.ptr<float>(y) : nullptr;
      float* __restrict z = zbuf.data();
      if (closed_form) {
        // Vectorised: depth for every pixel, NaN where masked or out of range.
        const float* __restrict a = row_dot.ptr<float>(y);
        const float* __restrict b = row3_dot_.ptr<float>(y);
        for (int x = 0; x < size.width; ++x) {
          const float u = coord[x];
          const float zz = (f1 - u * f3) / (u * b[x] - a[x]);
          z[x] = (mask[x] != 0 && zz >= zmin && zz <= zmax) ? zz : NAN;
        }
      } else if (eight) {
        const float* vcoord = dec.horizontal.coordinate.ptr<float>(y);
        for (int x = 0; x < size.width; ++x) {
          float zz = NAN;
          Eigen::Vector2d xp;
          if (mask[x] && rig_.projector.PixelToNormalized(Eigen::Vector2d(coord[x], vcoord[x]), &xp)) {
            const Eigen::Vector3d d(ray[x][0], ray[x][1], 1.0);
            const double den = xp.x() * rp.row(2).dot(d) - rp.row(0).dot(d);
            zz = static_cast<float>((tp.x() - xp.x() * tp.z()) / den);
          }
          z[x] = (zz >= zmin && zz <= zmax) ? zz : NAN;
        }
      } else {
        for (int x = 0; x < size.width; ++x) {
          const double zz = mask[x] ? (options_.method == Method::kIterative
                                           ? SolveIterative(ray[x][0], ray[x][1], coord[x], use_u)
                                           : SolveCubicDepth(ray[x][0], ray[x][1], coord[x], use_u))
                                    : NAN;
          z[x] = (zz >= zmin && zz <= zmax) ? static_cast<float>(zz) : NAN;
        }
      }
      if (depth) std::copy(z, z + size.width, depth->ptr<float>(y));
      const size_t base = static_cast<size_t>(y) * size.width;
      Eigen::Vector3f* pts = cloud->points.data() + base;
      for (int x = 0; x < size.width; ++x) {
        if (!(z[x] == z[x])) {  // NaN: an invalid point
          pts[x] = Eigen::Vector3f::Constant(NAN);
          cloud->colors[base + x] = {0, 0, 0};
          cloud->quality[base + x] = 0.0f;
          cloud->projector[base + x] = Eigen::Vector2f::Constant(NAN);
          continue;
        }
        cloud->projector[base + x] = Eigen::Vector2f(pu ? pu[x] : NAN, pv ? pv[x] : NAN);
        pts[x] = Eigen::Vector3f(z[x] * ray[x][0], z[x] * ray[x][1], z[x]);
        cloud->colors[base + x] = TextureColour(tex[x], ctex ? &ctex[x] : nullptr, tex_scale);
        cloud->quality[base + x] = q[x];
      }
    }
  });
  if (options_.compute_normals) {
    ComputeOrganizedNormals(options_.normal_max_gap, 0.5 * (rig_.camera.fx + rig_.camera.fy), cloud);
  }
  return Status::Ok();
}

double Triangulator::SolveIterative(double dx, double dy, double coord, bool use_u) const {
  const auto& proj = rig_.projector;
  const Eigen::Matrix3d& r = rig_.projector_from_camera.rotation;
  const Eigen::Vector3d& t = rig_.projector_from_camera.translation;
  const Eigen::Vector3d d(dx, dy, 1.0);
  const int lead = use_u ? 0 : 1;  // the projector axis the phase measured
  // The other projector coordinate starts at the principal point.
  Eigen::Vector2d pixel = use_u ? Eigen::Vector2d(coord, proj.cy) : Eigen::Vector2d(proj.cx, coord);
  double z = NAN;
  for (int it = 0; it <= options_.iterations; ++it) {
    Eigen::Vector2d xp;
    if (!proj.PixelToNormalized(pixel, &xp)) return NAN;
    const double den = xp(lead) * r.row(2).dot(d) - r.row(lead).dot(d);
    z = (t(lead) - xp(lead) * t.z()) / den;
    if (it == options_.iterations) break;
    Eigen::Vector2d again;
    if (!proj.Project(r * (z * d) + t, &again)) return NAN;
    pixel(1 - lead) = again(1 - lead);  // keep the measured coordinate, update the other
  }
  return z;
}

double Triangulator::SolveCubicDepth(double dx, double dy, double coord, bool use_u) const {
  // Projector frame: X^p = R X_c + t, so X_c = C X^p + D with C = Rᵀ, D = −Rᵀ t (camera = world).
  const auto& proj = rig_.projector;
  const Eigen::Matrix3d c = rig_.projector_from_camera.rotation.transpose();
  const Eigen::Vector3d dd = -c * rig_.projector_from_camera.translation;
  const double xn[2] = {dx, dy};
  double p[2], q[2], rr[2], s[2];
  for (int i = 0; i < 2; ++i) {
    p[i] = c(i, 0) - xn[i] * c(2, 0);
    q[i] = c(i, 1) - xn[i] * c(2, 1);
    rr[i] = c(i, 2) - xn[i] * c(2, 2);
    s[i] = dd(i) - xn[i] * dd(2);
  }
  const double delta = p[0] * q[1] - p[1] * q[0];
  if (delta == 0) return NAN;
  // X = a1 Z + b1, Y = a2 Z + b2 (projector coordinates along the camera ray).
  const double a1 = (q[0] * rr[1] - q[1] * rr[0]) / delta, b1 = (q[0] * s[1] - q[1] * s[0]) / delta;
  const double a2 = (p[1] * rr[0] - p[0] * rr[1]) / delta, b2 = (p[1] * s[0] - p[0] * s[1]) / delta;
  // The measured axis leads: e = (X/Z)(1 + k1 r²) for u^p, (Y/Z)(1 + k1 r²) for v^p.
  const double al = use_u ? a1 : a2, bl = use_u ? b1 : b2, ao = use_u ? a2 : a1, bo = use_u ? b2 : b1;
  const double e = use_u ? (coord - proj.cx) / proj.fx : (coord - proj.cy) / proj.fy;
  const double k1 = proj.distortion[0];
  const double o3 = al + k1 * (al * al * al + al * ao * ao) - e;
  const double p2 = bl + k1 * (3 * al * al * bl + 2 * al * ao * bo + ao * ao * bl);
  const double q1 = k1 * (3 * al * bl * bl + al * bo * bo + 2 * ao * bl * bo);
  const double t0 = k1 * (bl * bl * bl + bl * bo * bo);
  const double z0 = bl / (e - al);
  const double zp = CubicRootNearest(o3, p2, q1, t0, z0);
  // Back to the camera frame: Z_c = C_3 · X^p + D_3.
  return c(2, 0) * (a1 * zp + b1) + c(2, 1) * (a2 * zp + b2) + c(2, 2) * zp + dd(2);
}

namespace {

// The neighbour two steps from `c` along `stride` when it lies within 2 gaps of `c`, else the one
// step away when within one gap, else `c` itself (`steps` = how many steps the image border allows).
// One comparison in the common case; NaN neighbours fail the comparisons too.
inline const Eigen::Vector3f* FarthestNeighbour(const Eigen::Vector3f* c, ptrdiff_t stride, int steps,
                                                float limit2) {
  if (steps >= 2 && (c[2 * stride] - *c).squaredNorm() <= 4 * limit2) return c + 2 * stride;
  if (steps >= 1 && (c[stride] - *c).squaredNorm() <= limit2) return c + stride;
  return c;
}

}  // namespace

void ComputeOrganizedNormals(double max_gap, double focal_px, PointCloud* cloud, bool by_range) {
  const int w = cloud->width, h = cloud->height;
  cloud->normals.resize(cloud->points.size());
  const float gap = static_cast<float>(max_gap / focal_px);
  constexpr int kReach = 2;  // central differences over up to 2 pixels each side: half the noise of 1
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const Eigen::Vector3f* row = cloud->points.data() + static_cast<size_t>(y) * w;
      Eigen::Vector3f* out = cloud->normals.data() + static_cast<size_t>(y) * w;
      const int up = std::min(kReach, y), down = std::min(kReach, h - 1 - y);
      for (int x = 0; x < w; ++x) {
        // Isolated points (no valid neighbour along a direction) keep a zero normal.
        out[x].setZero();
        const Eigen::Vector3f* c = row + x;
        if (!PointCloud::IsValid(*c)) continue;
        const float step_gap = gap * (by_range ? c->norm() : c->z());
        const float limit2 = step_gap * step_gap;
        const Eigen::Vector3f du = *FarthestNeighbour(c, 1, std::min(kReach, w - 1 - x), limit2) -
                                   *FarthestNeighbour(c, -1, std::min(kReach, x), limit2);
        const Eigen::Vector3f dv = *FarthestNeighbour(c, w, down, limit2) - *FarthestNeighbour(c, -w, up, limit2);
        Eigen::Vector3f n = du.cross(dv);
        const float len = n.norm();
        if (!(len > 0)) continue;
        n /= len;
        if (n.dot(*c) > 0) n = -n;
        out[x] = n;
      }
    }
  });
}

bool RayTriangulationOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(min_range_mm > 0 && max_range_mm > min_range_mm)) return fail("min_range_mm/max_range_mm: need 0 < min < max");
  if (!(normal_max_gap > 0)) return fail("normal_max_gap: must be > 0");
  if (iterations < 1 || iterations > 20) return fail("iterations: must be in [1, 20]");
  return true;
}

Status TriangulateRays(const cv::Mat& rays, const geometry::PinholeCamera& projector,
                       const geometry::Rigid3& projector_from_camera, const decode::DecodeResult& dec,
                       const RayTriangulationOptions& options, PointCloud* cloud, cv::Mat* range) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("ray triangulation options: " + why);
  if (!projector.Check(&why)) return Status::InvalidArgument("projector: " + why);
  if (rays.type() != CV_32FC3) return Status::InvalidArgument("camera rays: need a CV_32FC3 ray map");
  const cv::Size size = dec.mask.size();
  if (rays.size() != size)
    return Status::BadInput("captures are " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                            " but the camera model's rays are " + std::to_string(rays.cols) + "x" +
                            std::to_string(rays.rows));
  if (!dec.vertical.present && !dec.horizontal.present) return Status::BadInput("no decoded fringe direction");
  const Eigen::Matrix3d& r = projector_from_camera.rotation;
  const Eigen::Vector3d& t = projector_from_camera.translation;
  const bool both = dec.vertical.present && dec.horizontal.present;
  const bool use_u = dec.vertical.present && (!dec.horizontal.present || std::abs(t.x()) >= std::abs(t.y()));
  const int lead = use_u ? 0 : 1;

  // λ along d for the projector's normalized coordinate x^p(lead).
  auto solve = [&](const Eigen::Vector3d& d, double xl) {
    const double den = xl * r.row(2).dot(d) - r.row(lead).dot(d);
    return (t(lead) - xl * t.z()) / den;
  };
  auto along = [&](const Eigen::Vector3d& d, double pu, double pv) -> double {
    if (both) {
      Eigen::Vector2d xp;
      if (!projector.PixelToNormalized(Eigen::Vector2d(pu, pv), &xp)) return NAN;
      return solve(d, xp(lead));
    }
    const double coord = use_u ? pu : pv;
    Eigen::Vector2d pixel = use_u ? Eigen::Vector2d(coord, projector.cy) : Eigen::Vector2d(projector.cx, coord);
    double lambda = NAN;
    for (int it = 0; it <= options.iterations; ++it) {
      Eigen::Vector2d xp, again;
      if (!projector.PixelToNormalized(pixel, &xp)) return NAN;
      lambda = solve(d, xp(lead));
      if (it == options.iterations || !(lambda > 0)) break;
      if (!projector.Project(r * (lambda * d) + t, &again)) return NAN;
      pixel(1 - lead) = again(1 - lead);  // the measured coordinate stays
    }
    return lambda;
  };

  cloud->width = size.width;
  cloud->height = size.height;
  const size_t n = static_cast<size_t>(size.area());
  cloud->points.assign(n, Eigen::Vector3f::Constant(NAN));
  cloud->quality.assign(n, 0.0f);
  cloud->colors.assign(n, {0, 0, 0});
  cloud->projector.assign(n, Eigen::Vector2f::Constant(NAN));
  cloud->normals.clear();
  if (range) range->create(size, CV_32F);
  const float tex_scale = static_cast<float>(255.0 / dec.full_scale);
  base::ParallelForRows(size.height, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const cv::Vec3f* ray = rays.ptr<cv::Vec3f>(y);
      const uint8_t* mask = dec.mask.ptr<uint8_t>(y);
      const float* pu = dec.vertical.present ? dec.vertical.coordinate.ptr<float>(y) : nullptr;
      const float* pv = dec.horizontal.present ? dec.horizontal.coordinate.ptr<float>(y) : nullptr;
      const float* tex = dec.texture.ptr<float>(y);
      const cv::Vec3f* ctex = dec.colour_texture.empty() ? nullptr : dec.colour_texture.ptr<cv::Vec3f>(y);
      const float* q = dec.quality.ptr<float>(y);
      float* out_range = range ? range->ptr<float>(y) : nullptr;
      for (int x = 0; x < size.width; ++x) {
        if (out_range) out_range[x] = NAN;
        const Eigen::Vector3d d(ray[x][0], ray[x][1], ray[x][2]);
        if (!mask[x] || !d.allFinite()) continue;
        const double lambda = along(d, pu ? pu[x] : NAN, pv ? pv[x] : NAN);
        if (!(lambda >= options.min_range_mm && lambda <= options.max_range_mm)) continue;
        const size_t i = static_cast<size_t>(y) * size.width + x;
        cloud->points[i] = (lambda * d).cast<float>();
        cloud->projector[i] = Eigen::Vector2f(pu ? pu[x] : NAN, pv ? pv[x] : NAN);
        cloud->colors[i] = TextureColour(tex[x], ctex ? &ctex[x] : nullptr, tex_scale);
        cloud->quality[i] = q[x];
        if (out_range) out_range[x] = static_cast<float>(lambda);
      }
    }
  });
  if (options.compute_normals) {
    // The angular footprint of a pixel: the median angle between horizontal neighbours' rays.
    std::vector<float> steps;
    for (int y = size.height / 8; y < size.height; y += std::max(1, size.height / 8))
      for (int x = 0; x + 1 < size.width; x += std::max(1, size.width / 64)) {
        const cv::Vec3f a = rays.at<cv::Vec3f>(y, x), b = rays.at<cv::Vec3f>(y, x + 1);
        const float dot = a.dot(b);
        if (std::isfinite(dot)) steps.push_back(std::acos(std::min(1.0f, dot)));
      }
    if (!steps.empty()) {
      std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
      const double step = steps[steps.size() / 2];
      if (step > 0) ComputeOrganizedNormals(options.normal_max_gap, 1.0 / step, cloud, true);
    }
  }
  return Status::Ok();
}

}  // namespace fringe::reconstruct
