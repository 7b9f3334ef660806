#include "core/reconstruct/triangulator.h"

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
  cloud->points.assign(n, Eigen::Vector3f::Constant(NAN));
  cloud->quality.assign(n, 0.0f);
  cloud->colors.assign(n, {0, 0, 0});
  cloud->normals.clear();
  if (depth) depth->create(size, CV_32F);

  const Eigen::Matrix<double, 3, 4>& p = projection_;
  const int row_sel = use_u ? 0 : 1;
  const float e1x = p(row_sel, 0), e1y = p(row_sel, 1), e1z = p(row_sel, 2), f1 = p(row_sel, 3);
  const float e3x = p(2, 0), e3y = p(2, 1), e3z = p(2, 2), f3 = p(2, 3);
  const Eigen::Matrix3d& rp = rig_.projector_from_camera.rotation;
  const Eigen::Vector3d& tp = rig_.projector_from_camera.translation;
  const float zmin = static_cast<float>(options_.min_depth_mm);
  const float zmax = static_cast<float>(options_.max_depth_mm);
  const float tex_scale = static_cast<float>(255.0 / dec.full_scale);
  const bool eight = options_.method == Method::kEightImage;

  base::ParallelForRows(size.height, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const cv::Vec2f* ray = rays_.ptr<cv::Vec2f>(y);
      const uint8_t* mask = dec.mask.ptr<uint8_t>(y);
      const float* coord = (use_u ? dec.vertical.coordinate : dec.horizontal.coordinate).ptr<float>(y);
      const float* vcoord = eight ? dec.horizontal.coordinate.ptr<float>(y) : nullptr;
      const float* tex = dec.texture.ptr<float>(y);
      const float* q = dec.quality.ptr<float>(y);
      float* zrow = depth ? depth->ptr<float>(y) : nullptr;
      Eigen::Vector3f* pts = cloud->points.data() + static_cast<size_t>(y) * size.width;
      for (int x = 0; x < size.width; ++x) {
        float z = NAN;
        const float dx = ray[x][0], dy = ray[x][1];
        if (mask[x]) {
          if (!eight) {
            const float u = coord[x];
            const float a = e1x * dx + e1y * dy + e1z;
            const float b = e3x * dx + e3y * dy + e3z;
            z = (f1 - u * f3) / (u * b - a);
          } else {
            Eigen::Vector2d xp;
            const Eigen::Vector2d uv(coord[x], vcoord[x]);
            if (rig_.projector.PixelToNormalized(uv, &xp)) {
              const Eigen::Vector3d d(dx, dy, 1.0);
              const double den = xp.x() * rp.row(2).dot(d) - rp.row(0).dot(d);
              z = static_cast<float>((tp.x() - xp.x() * tp.z()) / den);
            }
          }
          if (!(z >= zmin && z <= zmax)) z = NAN;
        }
        if (zrow) zrow[x] = z;
        if (std::isfinite(z)) {
          const size_t i = static_cast<size_t>(y) * size.width + x;
          pts[x] = Eigen::Vector3f(z * dx, z * dy, z);
          const float t = std::clamp(tex[x] * tex_scale, 0.0f, 255.0f);
          const uint8_t g = static_cast<uint8_t>(t + 0.5f);
          cloud->colors[i] = {g, g, g};
          cloud->quality[i] = q[x];
        }
      }
    }
  });
  if (options_.compute_normals) {
    ComputeOrganizedNormals(options_.normal_max_gap, 0.5 * (rig_.camera.fx + rig_.camera.fy), cloud);
  }
  return Status::Ok();
}

void ComputeOrganizedNormals(double max_gap, double focal_px, PointCloud* cloud) {
  const int w = cloud->width, h = cloud->height;
  cloud->normals.resize(cloud->points.size());
  // Border rows/columns and skipped points keep a zero normal.
  std::fill(cloud->normals.begin(), cloud->normals.end(), Eigen::Vector3f::Zero());
  const float gap = static_cast<float>(max_gap / focal_px);
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (int y = std::max(r0, 1); y < std::min(r1, h - 1); ++y) {
      for (int x = 1; x < w - 1; ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        const Eigen::Vector3f& c = cloud->points[i];
        if (!PointCloud::IsValid(c)) continue;
        const Eigen::Vector3f& l = cloud->points[i - 1];
        const Eigen::Vector3f& r = cloud->points[i + 1];
        const Eigen::Vector3f& u = cloud->points[i - w];
        const Eigen::Vector3f& d = cloud->points[i + w];
        const float limit2 = (gap * c.z()) * (gap * c.z());
        // NaN neighbours fail these comparisons too.
        if (!((l - c).squaredNorm() <= limit2 && (r - c).squaredNorm() <= limit2 &&
              (u - c).squaredNorm() <= limit2 && (d - c).squaredNorm() <= limit2))
          continue;
        Eigen::Vector3f n = (r - l).cross(d - u);
        const float len = n.norm();
        if (!(len > 0)) continue;
        n /= len;
        if (n.dot(c) > 0) n = -n;
        cloud->normals[i] = n;
      }
    }
  });
}

}  // namespace fringe::reconstruct
