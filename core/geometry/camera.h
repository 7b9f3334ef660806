#pragma once
// Pinhole camera with OpenCV-compatible distortion (k1, k2, p1, p2, k3), and the projector as an
// inverse camera of the same model (a projector "sees" its pattern through the same optics).
//
// Pixel convention (OpenCV): pixel (0,0)'s centre is at (0,0); u to the right, v down.
// Distortion, for normalized undistorted (x, y) and r² = x² + y²:
//   x_d = x(1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2x²)
//   y_d = y(1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2y²) + 2 p2 x y
//   u = fx x_d + skew y_d + cx,  v = fy y_d + cy
// (the Bouguet form of phase_shifting.md §4, in OpenCV's coefficient order).

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <string>
#include <vector>

namespace fringe::geometry {

/// The largest image side a calibration may describe (bounds what a file can make us allocate).
inline constexpr int kMaxImageSide = 16384;

struct PinholeCamera {
  int width = 0;   ///< image width in pixels
  int height = 0;  ///< image height in pixels
  double fx = 0, fy = 0;  ///< focal lengths in pixels
  double cx = 0, cy = 0;  ///< principal point in pixels
  double skew = 0;        ///< fx·tan(skew angle); 0 for all real cameras
  std::array<double, 5> distortion{0, 0, 0, 0, 0};  ///< k1, k2, p1, p2, k3

  static PinholeCamera FromFov(int width, int height, double horizontal_fov_deg);
  /// The same lens on a sensor of `width` x `height`: focal lengths and principal point scaled by
  /// width / this width (pixel centres kept), the principal row shifted by half the height cropped
  /// or added when the aspect differs; the distortion (in normalized coordinates) unchanged.
  PinholeCamera ScaledTo(int width, int height) const;

  bool HasDistortion() const;
  /// Checks sizes, focal lengths and the principal point; `why` names the field.
  bool Check(std::string* why) const;

  /// Normalized undistorted -> normalized distorted.
  Eigen::Vector2d Distort(const Eigen::Vector2d& x) const;
  /// Inverse of Distort by Newton's method (converges to 1e-12 within the image for any
  /// distortion whose mapping is monotonic there). Returns false when it does not converge.
  bool Undistort(const Eigen::Vector2d& xd, Eigen::Vector2d* x) const;

  /// Point in this device's frame -> pixel. Returns false behind the device (z <= 0).
  bool Project(const Eigen::Vector3d& x_in_cam, Eigen::Vector2d* pixel) const;
  /// Pixel -> normalized undistorted image coordinates (the ray is (x, y, 1)).
  bool PixelToNormalized(const Eigen::Vector2d& pixel, Eigen::Vector2d* x) const;
  /// Pixel -> normalized coordinates ignoring distortion (the linear model's ray).
  Eigen::Vector2d PixelToNormalizedLinear(const Eigen::Vector2d& pixel) const;

  /// Batch projection of points in this device's frame; points behind it get NaN pixels.
  std::vector<Eigen::Vector2d> ProjectPoints(const std::vector<Eigen::Vector3d>& points) const;

  /// Normalized undistorted ray (x, y) of every pixel centre, CV_32FC2 of height x width.
  /// Pixels whose undistortion fails get NaN.
  cv::Mat NormalizedRayMap() const;

  cv::Mat CameraMatrix() const;             ///< 3x3 CV_64F
  cv::Mat DistortionCoefficients() const;   ///< 1x5 CV_64F
  Eigen::Matrix3d K() const;
};

}  // namespace fringe::geometry
