#include "core/reconstruct/triangulator.h"

#include <Eigen/Geometry>
#include <cmath>

#include "core/base/parallel.h"

namespace fringe::reconstruct {

using base::Status;
using geometry::PointCloud;

const char* MethodName(Method m) {
  switch (m) {
    case Method::kLinear: return "linear";
    case Method::kNonlinear: return "nonlinear";
    case Method::kEightImage: return "eight-image";
  }
  return "?";
}

bool ParseMethod(const std::string& name, Method* m) {
  for (Method c : {Method::kLinear, Method::kNonlinear, Method::kEightImage}) {
    if (name == MethodName(c)) {
      *m = c;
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
  return true;
}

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
  const bool use_u = dec.vertical.present;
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

  base::ParallelForRows(size.height, [&](int r0, int r1) {
    std::vector<float> zbuf(size.width);
    for (int y = r0; y < r1; ++y) {
      const cv::Vec2f* ray = rays_.ptr<cv::Vec2f>(y);
      const uint8_t* __restrict mask = dec.mask.ptr<uint8_t>(y);
      const float* __restrict coord =
          (use_u ? dec.vertical.coordinate : dec.horizontal.coordinate).ptr<float>(y);
      const float* tex = dec.texture.ptr<float>(y);
      const float* q = dec.quality.ptr<float>(y);
      float* __restrict z = zbuf.data();
      if (!eight) {
        // Vectorised: depth for every pixel, NaN where masked or out of range.
        const float* __restrict a = row_dot.ptr<float>(y);
        const float* __restrict b = row3_dot_.ptr<float>(y);
        for (int x = 0; x < size.width; ++x) {
          const float u = coord[x];
          const float zz = (f1 - u * f3) / (u * b[x] - a[x]);
          z[x] = (mask[x] != 0 && zz >= zmin && zz <= zmax) ? zz : NAN;
        }
      } else {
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
      }
      if (depth) std::copy(z, z + size.width, depth->ptr<float>(y));
      const size_t base = static_cast<size_t>(y) * size.width;
      Eigen::Vector3f* pts = cloud->points.data() + base;
      for (int x = 0; x < size.width; ++x) {
        if (!(z[x] == z[x])) {  // NaN: an invalid point
          pts[x] = Eigen::Vector3f::Constant(NAN);
          cloud->colors[base + x] = {0, 0, 0};
          cloud->quality[base + x] = 0.0f;
          continue;
        }
        pts[x] = Eigen::Vector3f(z[x] * ray[x][0], z[x] * ray[x][1], z[x]);
        const uint8_t g = static_cast<uint8_t>(std::clamp(tex[x] * tex_scale, 0.0f, 255.0f) + 0.5f);
        cloud->colors[base + x] = {g, g, g};
        cloud->quality[base + x] = q[x];
      }
    }
  });
  if (options_.compute_normals) {
    ComputeOrganizedNormals(options_.normal_max_gap, 0.5 * (rig_.camera.fx + rig_.camera.fy), cloud);
  }
  return Status::Ok();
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

void ComputeOrganizedNormals(double max_gap, double focal_px, PointCloud* cloud) {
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
        const float step_gap = gap * c->z();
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

}  // namespace fringe::reconstruct
