#include "core/geometry/omni_camera.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/base/parallel.h"

namespace fringe::geometry {

bool PinholeModel::PixelToRay(const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) const {
  Eigen::Vector2d x;
  if (!camera_.PixelToNormalized(pixel, &x)) return false;
  *ray = Eigen::Vector3d(x.x(), x.y(), 1).normalized();
  return true;
}

bool SmallestPositiveRoot(const std::vector<double>& poly, double m, double max_rho, double* rho) {
  // Coefficients of poly(ρ) − mρ, the highest non-zero one last.
  double q[32];
  int n = static_cast<int>(std::min<size_t>(poly.size(), 32));
  for (int i = 0; i < n; ++i) q[i] = poly[i];
  if (n < 2) q[1] = 0, n = 2;
  q[1] -= m;
  while (n > 1 && q[n - 1] == 0) --n;
  const int degree = n - 1;
  if (degree < 1 || !std::isfinite(m)) return false;
  double best = INFINITY;
  if (degree == 1) {
    best = -q[0] / q[1];
  } else {
    // The companion matrix's eigenvalues.
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(degree, degree);
    for (int i = 1; i < degree; ++i) C(i, i - 1) = 1;
    for (int i = 0; i < degree; ++i) C(i, degree - 1) = -q[i] / q[degree];
    Eigen::EigenSolver<Eigen::MatrixXd> es(C, false);
    if (es.info() != Eigen::Success) return false;
    for (int i = 0; i < degree; ++i) {
      const std::complex<double> z = es.eigenvalues()[i];
      if (std::abs(z.imag()) > 1e-9 * std::max(1.0, std::abs(z.real()))) continue;
      if (z.real() > 0 && z.real() < best) best = z.real();
    }
    if (!std::isfinite(best)) return false;
    // Two Newton steps polish the eigenvalue.
    for (int it = 0; it < 2; ++it) {
      double g = 0, dg = 0;
      for (int i = degree; i >= 0; --i) {
        dg = dg * best + g;
        g = g * best + q[i];
      }
      if (dg == 0) break;
      best -= g / dg;
    }
  }
  if (!(best > 0) || !(best <= max_rho)) return false;
  *rho = best;
  return true;
}

namespace {

// atan2(y, x) for x >= 0 to within 9e-10 rad: the smaller of |y|/x and its inverse, a, through
// a minimax odd polynomial of degree 19 on [0, 1] (fitted for this; even and odd halves in a⁴ for
// two short chains), without branches. libm's atan2 was half the fast path's time, and a reduction
// to tan 15° with the plain series a second division (9 % of it).
inline double AtanForNonNegativeX(double y, double x) {
  const double ay = std::abs(y);
  const bool swap = ay > x;
  const double num = swap ? x : ay, den = swap ? ay : x;
  const double a = den > 0 ? num / den : 0.0;
  const double u = a * a, u2 = u * u;
  constexpr double c0 = 0.99999998056097605, c1 = -0.33333180379237387, c2 = 0.19996436839787018,
                   c3 = -0.14247222822450475, c4 = 0.10878010348009327, c5 = -0.082137623776811691,
                   c6 = 0.055028106903328683, c7 = -0.028490778077415187, c8 = 0.0095673398805636075,
                   c9 = -0.0015093028482267106;
  const double even = c0 + u2 * (c2 + u2 * (c4 + u2 * (c6 + u2 * c8)));
  const double odd = c1 + u2 * (c3 + u2 * (c5 + u2 * (c7 + u2 * c9)));
  double t = a * (even + u * odd);
  t = swap ? M_PI / 2 - t : t;
  return std::copysign(t, y);
}

}  // namespace

bool TaylorOmniCamera::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide)
    return fail("image size: must be in [1, " + std::to_string(kMaxImageSide) + "]");
  if (!std::isfinite(xc) || !std::isfinite(yc) || xc < 0 || yc < 0 || xc > width || yc > height)
    return fail("center: must lie inside the image");
  if (!std::isfinite(c) || !std::isfinite(d) || !std::isfinite(e) || std::abs(c - d * e) < 1e-6)
    return fail("affine: c, d, e must be finite with c - d*e != 0");
  if (poly.size() < 2 || poly.size() > 16) return fail("taylor: needs 2 to 16 coefficients (degree 1 to 15)");
  for (double a : poly)
    if (!std::isfinite(a)) return fail("taylor: coefficients must be finite");
  if (poly[0] == 0) return fail("taylor: a0 must not be 0");
  for (double a : inverse)
    if (!std::isfinite(a)) return fail("inverse: coefficients must be finite");
  if (inverse.size() > 64) return fail("inverse: at most 64 coefficients");
  return true;
}

Eigen::Vector2d TaylorOmniCamera::SensorToPixel(const Eigen::Vector2d& s) const {
  return {e * s.x() + s.y() + xc, c * s.x() + d * s.y() + yc};
}

Eigen::Vector2d TaylorOmniCamera::PixelToSensor(const Eigen::Vector2d& p) const {
  const double row = p.y() - yc, col = p.x() - xc, inv = 1.0 / (c - d * e);
  return {inv * (row - d * col), inv * (-e * row + c * col)};
}

double TaylorOmniCamera::MaxSensorRadius() const {
  double r = 0;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(width - 1, 0),
                                       Eigen::Vector2d(0, height - 1), Eigen::Vector2d(width - 1, height - 1)})
    r = std::max(r, PixelToSensor(corner).norm());
  return r;
}

bool TaylorOmniCamera::PixelToRay(const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) const {
  if (poly.empty()) return false;
  const Eigen::Vector2d s = PixelToSensor(pixel);
  const double rho = s.norm();
  double f = 0;
  for (int i = static_cast<int>(poly.size()) - 1; i >= 0; --i) f = f * rho + poly[i];
  const Eigen::Vector3d t(s.x(), s.y(), f);
  const double n = t.norm();
  if (!(n > 0) || !std::isfinite(n)) return false;
  *ray = CameraFromToolbox(t / n);
  return true;
}

bool TaylorOmniCamera::ProjectToolboxPoint(const Eigen::Vector3d& pt, Eigen::Vector2d* pixel) const {
  const double r = std::hypot(pt.x(), pt.y());
  double rho = 0;
  if (r < 1e-12 * std::abs(pt.z())) {
    // On the axis: the centre, if the axis is the side the model looks at (f(0) = a0 has z's sign).
    if (pt.z() * poly[0] <= 0) return false;
    *pixel = SensorToPixel(Eigen::Vector2d::Zero());
    return true;
  }
  if (!SmallestPositiveRoot(poly, pt.z() / r, 1e7, &rho)) return false;
  *pixel = SensorToPixel(Eigen::Vector2d(pt.x() / r * rho, pt.y() / r * rho));
  return true;
}

bool TaylorOmniCamera::ProjectPoint(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const {
  if (poly.empty()) return false;
  return ProjectToolboxPoint(ToolboxFromCamera(p), pixel);
}

namespace {

// The fast path's arithmetic with the model's numbers in locals (the batch loop keeps them in
// registers): false where θ is outside the fitted range (the caller takes the roots).
struct FastPath {
  const double* inv;
  int degree;
  double theta_min, theta_max, c, d, e, xc, yc;
  explicit FastPath(const TaylorOmniCamera& m)
      : inv(m.inverse.data()), degree(static_cast<int>(m.inverse.size()) - 1), theta_min(m.inverse_theta_min),
        theta_max(m.inverse_theta_max), c(m.c), d(m.d), e(m.e), xc(m.xc), yc(m.yc) {}
  inline bool Project(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const {
    const double xt = p.y(), yt = p.x(), zt = -p.z();
    const double r = std::sqrt(xt * xt + yt * yt);  // not std::hypot: a third of the time
    const double theta = AtanForNonNegativeX(zt, r);
    if (!(theta >= theta_min && theta <= theta_max)) return false;
    // ρ(θ) as even + θ·odd in θ²: two chains of half the length.
    const double t2 = theta * theta;
    double even = 0, odd = 0;
    int i = degree;
    if (i % 2 == 0) even = inv[i--];
    for (; i >= 1; i -= 2) {
      odd = odd * t2 + inv[i];
      even = even * t2 + inv[i - 1];
    }
    const double rho = even + theta * odd;
    const double k = r > 0 ? rho / r : 0;
    const double sx = xt * k, sy = yt * k;  // the toolbox's sensor plane: u'' along rows
    *pixel = Eigen::Vector2d(e * sx + sy + xc, c * sx + d * sy + yc);
    return true;
  }
};

}  // namespace

bool TaylorOmniCamera::ProjectPointFast(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const {
  if (inverse.empty() || !FastPath(*this).Project(p, pixel)) return ProjectPoint(p, pixel);
  return true;
}

void TaylorOmniCamera::ProjectPointsFast(const std::vector<Eigen::Vector3d>& points,
                                         std::vector<Eigen::Vector2d>* pixels) const {
  pixels->resize(points.size());
  const int n = static_cast<int>(points.size());
  const bool fast = !inverse.empty();
  const FastPath path(*this);
  constexpr int kBlock = 4096;
  base::ParallelForRows((n + kBlock - 1) / kBlock, [&](int b0, int b1) {
    for (int i = b0 * kBlock, end = std::min(n, b1 * kBlock); i < end; ++i) {
      Eigen::Vector2d& out = (*pixels)[i];
      if ((fast && path.Project(points[i], &out)) || ProjectPoint(points[i], &out)) continue;
      out = Eigen::Vector2d::Constant(NAN);
    }
  }, 1);
}

base::Status TaylorOmniCamera::FitInverse(double max_error_px, int max_degree) {
  std::string why;
  if (!Check(&why)) return base::Status::BadInput("omni model: " + why);
  const double rho_max = MaxSensorRadius();
  // θ over OCamCalib's range, densely; the contiguous stretch around the image whose radii lie
  // inside it (beyond the farthest corner no pixel needs it).
  std::vector<double> th, rh;
  const double lo = -M_PI / 2 + 0.01, hi = 1.4;
  const int samples = 2000;
  for (int i = 0; i <= samples; ++i) {
    const double t = lo + (hi - lo) * i / samples;
    double rho = 0;
    if (SmallestPositiveRoot(poly, std::tan(t), rho_max, &rho)) {
      th.push_back(t);
      rh.push_back(rho);
    } else if (!th.empty()) {
      break;  // the stretch ended
    }
  }
  if (th.size() < 8)
    return base::Status::BadInput("omni model: the polynomial gives no sensor radius inside the image for any "
                                  "viewing angle (is its sign convention the toolbox's, a0 < 0?)");
  const double scale = std::abs(c) > 1 ? std::abs(c) : 1.0;  // sensor units -> pixels, about
  for (int degree = 2; degree <= max_degree; ++degree) {
    const int n = static_cast<int>(th.size());
    Eigen::MatrixXd A(n, degree + 1);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      double p = 1;
      for (int k = 0; k <= degree; ++k, p *= th[i]) A(i, k) = p;
      b(i) = rh[i];
    }
    const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
    double worst = 0;
    for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(A.row(i).dot(x) - b(i)) * scale);
    if (worst < max_error_px || degree == max_degree) {
      if (worst >= max_error_px)
        return base::Status::BadInput("omni model: no inverse polynomial up to degree " + std::to_string(max_degree) +
                                      " reaches " + std::to_string(max_error_px) + " px (best " +
                                      std::to_string(worst) + " px)");
      inverse.assign(x.data(), x.data() + x.size());
      inverse_theta_min = th.front();
      inverse_theta_max = th.back();
      inverse_max_error_px = worst;
      return base::Status::Ok();
    }
  }
  return base::Status::BadInput("omni model: max_degree must be >= 2");
}

cv::Mat TaylorOmniCamera::RayMap() const {
  cv::Mat rays(height, width, CV_32FC3, cv::Scalar::all(NAN));
  const cv::Mat valid = ValidMask();
  base::ParallelForRows(height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < width; ++x) {
        Eigen::Vector3d r;
        if (valid.at<uint8_t>(y, x) && PixelToRay(Eigen::Vector2d(x, y), &r))
          rays.at<cv::Vec3f>(y, x) = cv::Vec3f(static_cast<float>(r.x()), static_cast<float>(r.y()), static_cast<float>(r.z()));
      }
  });
  return rays;
}

cv::Mat TaylorOmniCamera::ValidMask() const {
  // f(ρ)/ρ must decrease with ρ for the smallest root to be this pixel's: the valid pixels are
  // those with ρ below the first ρ where d(f/ρ)/dρ changes sign (and where the ray exists).
  const double rho_max = MaxSensorRadius();
  double limit = rho_max;
  auto slope = [&](double rho) {  // d/dρ (f(ρ)/ρ) = (ρ f'(ρ) − f(ρ)) / ρ²
    double f = 0, df = 0;
    for (int i = static_cast<int>(poly.size()) - 1; i >= 0; --i) {
      df = df * rho + f;
      f = f * rho + poly[i];
    }
    return (rho * df - f) / (rho * rho);
  };
  const double s0 = slope(1e-3);
  for (double rho = 1; rho <= rho_max; rho += 0.5)
    if (slope(rho) * s0 <= 0) {
      limit = rho;
      break;
    }
  cv::Mat mask(height, width, CV_8U, cv::Scalar(0));
  base::ParallelForRows(height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < width; ++x)
        if (PixelToSensor(Eigen::Vector2d(x, y)).norm() < limit) mask.at<uint8_t>(y, x) = 255;
  });
  return mask;
}

bool EquidistantFisheye::ProjectPoint(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const {
  const double r = std::hypot(p.x(), p.y());
  const double theta = std::atan2(r, p.z());
  if (!(theta <= max_theta) || !(p.norm() > 0)) return false;
  const double rho = k * theta;
  *pixel = r > 0 ? Eigen::Vector2d(xc + rho * p.x() / r, yc + rho * p.y() / r) : Eigen::Vector2d(xc, yc);
  return true;
}

bool EquidistantFisheye::PixelToRay(const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) const {
  const Eigen::Vector2d d(pixel.x() - xc, pixel.y() - yc);
  const double rho = d.norm(), theta = rho / k;
  if (theta > max_theta) return false;
  const double s = rho > 0 ? std::sin(theta) / rho : 0;
  *ray = Eigen::Vector3d(d.x() * s, d.y() * s, std::cos(theta));
  return true;
}

bool CatadioptricUnified::ProjectPoint(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const {
  const double n = p.norm();
  if (!(n > 0)) return false;
  const Eigen::Vector3d s = p / n;
  const double den = s.z() + xi;
  if (!(den > 1e-9) || std::acos(std::clamp(s.z(), -1.0, 1.0)) < min_theta) return false;
  *pixel = Eigen::Vector2d(fx * s.x() / den + cx, fy * s.y() / den + cy);
  return true;
}

bool CatadioptricUnified::PixelToRay(const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) const {
  const double x = (pixel.x() - cx) / fx, y = (pixel.y() - cy) / fy, r2 = x * x + y * y;
  const double root = 1 + (1 - xi * xi) * r2;
  if (root < 0) return false;
  const double eta = (xi + std::sqrt(root)) / (r2 + 1);
  const Eigen::Vector3d s(eta * x, eta * y, eta - xi);
  if (std::acos(std::clamp(s.z(), -1.0, 1.0)) < min_theta) return false;
  *ray = s.normalized();
  return true;
}

cv::Mat RayMapOf(const CameraModel& model) {
  const cv::Size size = model.ImageSize();
  cv::Mat rays(size, CV_32FC3, cv::Scalar::all(NAN));
  base::ParallelForRows(size.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < size.width; ++x) {
        Eigen::Vector3d r;
        if (model.PixelToRay(Eigen::Vector2d(x, y), &r))
          rays.at<cv::Vec3f>(y, x) = cv::Vec3f(static_cast<float>(r.x()), static_cast<float>(r.y()), static_cast<float>(r.z()));
      }
  });
  return rays;
}

RayAgreement CompareRays(const CameraModel& a, const CameraModel& b, double cx, double cy, double min_radius_px,
                         double max_radius_px, int step_px) {
  RayAgreement out;
  const cv::Size size = a.ImageSize();
  double sum = 0;
  for (int y = 0; y < size.height; y += std::max(1, step_px))
    for (int x = 0; x < size.width; x += std::max(1, step_px)) {
      const double r = std::hypot(x - cx, y - cy);
      if (r < min_radius_px || r > max_radius_px) continue;
      Eigen::Vector3d ra, rb;
      if (!a.PixelToRay(Eigen::Vector2d(x, y), &ra) || !b.PixelToRay(Eigen::Vector2d(x, y), &rb)) continue;
      const double deg = std::atan2(ra.cross(rb).norm(), ra.dot(rb)) * 180 / M_PI;
      sum += deg;
      out.worst_deg = std::max(out.worst_deg, deg);
      ++out.samples;
    }
  if (out.samples > 0) out.mean_deg = sum / out.samples;
  return out;
}

}  // namespace fringe::geometry
