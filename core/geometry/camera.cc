#include "core/geometry/camera.h"

#include <Eigen/LU>
#include <cmath>

#include "core/base/parallel.h"

namespace fringe::geometry {

PinholeCamera PinholeCamera::FromFov(int width, int height, double horizontal_fov_deg) {
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * horizontal_fov_deg * M_PI / 180.0);
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  return c;
}

PinholeCamera PinholeCamera::ScaledTo(int w, int h) const {
  PinholeCamera c = *this;
  const double k = static_cast<double>(w) / width;
  c.fx *= k;
  c.fy *= k;
  c.skew *= k;
  c.cx = (cx + 0.5) * k - 0.5;
  c.cy = (cy + 0.5) * k - 0.5 - 0.5 * (height * k - h);
  c.width = w;
  c.height = h;
  return c;
}

bool PinholeCamera::HasDistortion() const {
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

bool PinholeCamera::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (width <= 0 || height <= 0) return fail("image_width/image_height must be positive");
  if (width > kMaxImageSide || height > kMaxImageSide)
    return fail("image_width/image_height: " + std::to_string(width) + "x" + std::to_string(height) +
                " is larger than " + std::to_string(kMaxImageSide) + " pixels a side");
  if (!(fx >= 1) || !(fy >= 1) || !(fx <= 1e7) || !(fy <= 1e7))
    return fail("camera_matrix: focal lengths must be within [1, 1e7] pixels");
  if (!std::isfinite(cx) || !std::isfinite(cy) || cx < -width || cx > 2.0 * width ||
      cy < -height || cy > 2.0 * height)
    return fail("camera_matrix: principal point is far outside the image");
  for (double d : distortion)
    if (!std::isfinite(d)) return fail("distortion_coefficients: not finite");
  return true;
}

Eigen::Vector2d PinholeCamera::Distort(const Eigen::Vector2d& p) const {
  const double x = p.x(), y = p.y();
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3],
               k3 = distortion[4];
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

bool PinholeCamera::Undistort(const Eigen::Vector2d& xd, Eigen::Vector2d* out) const {
  if (!HasDistortion()) {
    *out = xd;
    return true;
  }
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3],
               k3 = distortion[4];
  Eigen::Vector2d x = xd;
  for (int it = 0; it < 30; ++it) {
    const double u = x.x(), v = x.y();
    const double r2 = u * u + v * v;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // d radial / d r2
    const Eigen::Vector2d f(u * radial + 2.0 * p1 * u * v + p2 * (r2 + 2.0 * u * u) - xd.x(),
                            v * radial + p1 * (r2 + 2.0 * v * v) + 2.0 * p2 * u * v - xd.y());
    Eigen::Matrix2d j;
    j(0, 0) = radial + 2.0 * u * u * dradial + 2.0 * p1 * v + 6.0 * p2 * u;
    j(0, 1) = 2.0 * u * v * dradial + 2.0 * p1 * u + 2.0 * p2 * v;
    j(1, 0) = 2.0 * u * v * dradial + 2.0 * p1 * u + 2.0 * p2 * v;
    j(1, 1) = radial + 2.0 * v * v * dradial + 6.0 * p1 * v + 2.0 * p2 * u;
    const double det = j.determinant();
    if (!(std::abs(det) > 1e-12)) return false;
    const Eigen::Vector2d step = j.inverse() * f;
    x -= step;
    if (step.squaredNorm() < 1e-26) {
      *out = x;
      return true;
    }
  }
  // Accept a tiny residual; report failure for a real divergence.
  if ((Distort(x) - xd).norm() < 1e-9) {
    *out = x;
    return true;
  }
  return false;
}

bool PinholeCamera::Project(const Eigen::Vector3d& X, Eigen::Vector2d* pixel) const {
  if (!(X.z() > 0)) return false;
  const Eigen::Vector2d xd = Distort(Eigen::Vector2d(X.x() / X.z(), X.y() / X.z()));
  *pixel = {fx * xd.x() + skew * xd.y() + cx, fy * xd.y() + cy};
  return true;
}

Eigen::Vector2d PinholeCamera::PixelToNormalizedLinear(const Eigen::Vector2d& pixel) const {
  const double y = (pixel.y() - cy) / fy;
  return {(pixel.x() - cx - skew * y) / fx, y};
}

bool PinholeCamera::PixelToNormalized(const Eigen::Vector2d& pixel, Eigen::Vector2d* x) const {
  return Undistort(PixelToNormalizedLinear(pixel), x);
}

std::vector<Eigen::Vector2d> PinholeCamera::ProjectPoints(const std::vector<Eigen::Vector3d>& points) const {
  std::vector<Eigen::Vector2d> out(points.size());
  base::ParallelForRows(static_cast<int>(points.size()), [&](int a, int b) {
    for (int i = a; i < b; ++i)
      if (!Project(points[i], &out[i])) out[i] = Eigen::Vector2d::Constant(NAN);
  }, 4096);
  return out;
}

cv::Mat PinholeCamera::NormalizedRayMap() const {
  cv::Mat map(height, width, CV_32FC2);
  base::ParallelForRows(height, [&](int r0, int r1) {
    for (int r = r0; r < r1; ++r) {
      auto* row = map.ptr<cv::Vec2f>(r);
      for (int c = 0; c < width; ++c) {
        Eigen::Vector2d x;
        if (PixelToNormalized(Eigen::Vector2d(c, r), &x)) {
          row[c] = cv::Vec2f(static_cast<float>(x.x()), static_cast<float>(x.y()));
        } else {
          row[c] = cv::Vec2f(NAN, NAN);
        }
      }
    }
  });
  return map;
}

cv::Mat PinholeCamera::CameraMatrix() const {
  return (cv::Mat_<double>(3, 3) << fx, skew, cx, 0, fy, cy, 0, 0, 1);
}

cv::Mat PinholeCamera::DistortionCoefficients() const {
  return (cv::Mat_<double>(1, 5) << distortion[0], distortion[1], distortion[2], distortion[3],
          distortion[4]);
}

Eigen::Matrix3d PinholeCamera::K() const {
  Eigen::Matrix3d k;
  k << fx, skew, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

}  // namespace fringe::geometry
