#pragma once
// Scaramuzza's Taylor model of omnidirectional cameras — catadioptric (a camera looking into a
// mirror) and fisheye (omni_taylor.md §1), in the OCamCalib toolbox's form, so its
// calib_results.txt means the same here.
//
// The toolbox's sensor plane (u'', v''): u'' runs along the image rows, v'' along the columns
// (MATLAB's order). A pixel (x = column, y = row, OpenCV's order, as everywhere in the project):
//   y = c·u'' + d·v'' + yc,   x = e·u'' + v'' + xc          (the affine [[c, d], [e, 1]])
// The ray of a sensor point is (u'', v'', f(ρ)), ρ = √(u''² + v''²),
//   f(ρ) = a0 + a1 ρ + a2 ρ² + … + aN ρ^N          (a1 = 0 in the toolbox form; a0 < 0).
// That ray is in the toolbox's frame (x_t along rows, y_t along columns, the optical axis along
// −z_t). The project's camera frame is OpenCV's (x right, y down, z forward):
//   X = y_t,   Y = x_t,   Z = −z_t            (a proper rotation; the axis is +Z).
//
// world2cam (ProjectPoint): for a point with r = √(x_t² + y_t²), m = z_t / r, the sensor radius is
// the smallest positive root of a0 + (a1 − m) ρ + a2 ρ² + … + aN ρ^N (none: the model does not
// see the point). The fast path (ProjectPointFast) evaluates instead the inverse polynomial
// ρ(θ) = Σ inverse[i] θ^i, θ = atan(m) (OCamCalib's invpol), fitted by FitInverse over the θ the
// image covers to a stated maximum error; outside that range it falls back to the roots.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/camera.h"

namespace fringe::geometry {

/// What every camera model of the project answers: its image size, where a point of its frame
/// (x right, y down, z forward) appears, and the unit ray of a pixel.
class CameraModel {
 public:
  virtual ~CameraModel() = default;
  virtual cv::Size ImageSize() const = 0;
  /// Point in the camera frame -> pixel; false where the model does not see the point.
  virtual bool ProjectPoint(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const = 0;
  /// Pixel -> unit ray in the camera frame; false outside the model's domain.
  virtual bool PixelToRay(const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) const = 0;
};

/// The pinhole (with its distortion) behind CameraModel.
class PinholeModel final : public CameraModel {
 public:
  explicit PinholeModel(PinholeCamera camera) : camera_(std::move(camera)) {}
  cv::Size ImageSize() const override { return {camera_.width, camera_.height}; }
  bool ProjectPoint(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const override {
    return camera_.Project(p, pixel);
  }
  bool PixelToRay(const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) const override;
  const PinholeCamera& camera() const { return camera_; }

 private:
  PinholeCamera camera_;
};

class TaylorOmniCamera final : public CameraModel {
 public:
  int width = 0, height = 0;
  double xc = 0, yc = 0;       ///< distortion centre, pixels (x column, y row)
  double c = 1, d = 0, e = 0;  ///< the affine (the toolbox's c, d, e)
  std::vector<double> poly;    ///< a0, a1, …, aN (the toolbox's ss)
  /// The fast path: ρ(θ) = Σ inverse[i] θ^i for θ in [inverse_theta_min, inverse_theta_max].
  std::vector<double> inverse;
  double inverse_theta_min = 0, inverse_theta_max = 0;
  double inverse_max_error_px = 0;  ///< the fit's largest error over its range (FitInverse)

  int Degree() const { return static_cast<int>(poly.size()) - 1; }
  /// Sizes, centre inside the image, a0 ≠ 0, an invertible affine, finite values; `why` names the field.
  bool Check(std::string* why) const;

  cv::Size ImageSize() const override { return {width, height}; }
  /// cam2world.
  bool PixelToRay(const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) const override;
  /// world2cam by the smallest positive root (exact).
  bool ProjectPoint(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const override;
  /// world2cam by the inverse polynomial where it holds, else by the roots.
  bool ProjectPointFast(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const;
  /// ProjectPointFast of many points (both cores); points not seen get NaN pixels.
  void ProjectPointsFast(const std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector2d>* pixels) const;

  /// Fits `inverse` over the θ whose sensor radius lies inside the image (its farthest corner
  /// from the centre), raising the degree until the largest error is below max_error_px.
  /// Fails (kBadInput) when no θ of the image has a root, or no degree up to max_degree suffices.
  base::Status FitInverse(double max_error_px = 0.01, int max_degree = 24);

  /// In the toolbox's frame: sensor point (u'', v'') <-> pixel, and projection of a toolbox-frame point.
  Eigen::Vector2d SensorToPixel(const Eigen::Vector2d& s) const;
  Eigen::Vector2d PixelToSensor(const Eigen::Vector2d& pixel) const;
  bool ProjectToolboxPoint(const Eigen::Vector3d& pt, Eigen::Vector2d* pixel) const;
  /// The farthest image corner's sensor radius (the largest ρ the image can show).
  double MaxSensorRadius() const;

  /// Unit rays of every pixel centre (CV_32FC3, camera frame); NaN where ValidMask is 0.
  cv::Mat RayMap() const;
  /// 255 where the model is one-to-one: sensor radii below the first where f(ρ)/ρ stops growing
  /// (there a pixel's ray would project back onto another pixel, the smallest root's).
  cv::Mat ValidMask() const;
};

// Two closed-form omni models: the virtual scanner's fisheye and mirror cameras (board images,
// fringe scenes) and the omni calibration's ground truth.

/// An equidistant fisheye, ρ = k·θ (θ the angle from the optical axis), up to max_theta.
class EquidistantFisheye final : public CameraModel {
 public:
  int width = 1280, height = 1024;
  double xc = 640.7, yc = 512.3;
  double k = 301.6;                    ///< px per radian
  double max_theta = 95 * M_PI / 180;  ///< half the field of view
  cv::Size ImageSize() const override { return {width, height}; }
  bool ProjectPoint(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const override;
  bool PixelToRay(const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) const override;
};

/// A central catadioptric camera (a mirror of revolution seen by a pinhole at its focus: the
/// parabolic, hyperbolic and elliptic mirrors), in the unified sphere model (Geyer–Daniilidis,
/// Mei): a point goes to the unit sphere, then is projected from (0, 0, −ξ) onto the image,
/// x = X_s / (Z_s + ξ), pixel = (fx x + cx, fy y + cy). ξ = 1 is the parabolic mirror; it sees
/// up to acos(−ξ) from its axis (past 180°: points behind it).
class CatadioptricUnified final : public CameraModel {
 public:
  int width = 1280, height = 1024;
  double fx = 260, fy = 260, cx = 640.5, cy = 511.7;
  double xi = 0.9;
  double min_theta = 20 * M_PI / 180;  ///< the central disc shows the camera itself
  cv::Size ImageSize() const override { return {width, height}; }
  bool ProjectPoint(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const override;
  bool PixelToRay(const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) const override;
};

/// How two models' rays agree over pixels `step_px` apart whose radius from (cx, cy) lies in
/// [min_radius_px, max_radius_px] and where both have a ray.
struct RayAgreement {
  double mean_deg = 0, worst_deg = 0;
  int samples = 0;
};
RayAgreement CompareRays(const CameraModel& a, const CameraModel& b, double cx, double cy, double min_radius_px,
                         double max_radius_px, int step_px = 8);

/// Unit rays of every pixel centre of any model (CV_32FC3, camera frame; NaN where it has none).
cv::Mat RayMapOf(const CameraModel& model);

/// The smallest positive real root of poly(ρ) − m·ρ (poly: a0 … aN) no larger than max_rho.
bool SmallestPositiveRoot(const std::vector<double>& poly, double m, double max_rho, double* rho);

/// Camera frame <-> the toolbox's frame.
inline Eigen::Vector3d ToolboxFromCamera(const Eigen::Vector3d& p) { return {p.y(), p.x(), -p.z()}; }
inline Eigen::Vector3d CameraFromToolbox(const Eigen::Vector3d& t) { return {t.y(), t.x(), -t.z()}; }

}  // namespace fringe::geometry
