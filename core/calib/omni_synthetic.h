#pragma once
// Synthetic board views through any camera model, with ground truth (omni_taylor.md §6): for the
// omni calibration's tests and benchmarks. Boards of cols x rows corners are placed at random
// directions off the optical axis and distances, facing the camera and then tilted; a pose is
// drawn again until every corner projects inside the image (bounded tries).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/base/status.h"
#include "core/calib/board.h"
#include "core/calib/omni_calibration.h"
#include "core/geometry/omni_camera.h"
#include "core/geometry/pose.h"

namespace fringe::calib {

/// An equidistant fisheye, ρ = k·θ (θ the angle from the optical axis), up to max_theta.
class EquidistantFisheye final : public geometry::CameraModel {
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
class CatadioptricUnified final : public geometry::CameraModel {
 public:
  int width = 1280, height = 1024;
  double fx = 260, fy = 260, cx = 640.5, cy = 511.7;
  double xi = 0.9;
  double min_theta = 20 * M_PI / 180;  ///< the central disc shows the camera itself
  cv::Size ImageSize() const override { return {width, height}; }
  bool ProjectPoint(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const override;
  bool PixelToRay(const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) const override;
};

struct SyntheticOmniOptions {
  int views = 11;
  int cols = 8, rows = 6;
  double square_mm = 27;
  double min_distance_mm = 250, max_distance_mm = 450;
  double min_off_axis_deg = 20, max_off_axis_deg = 80;
  double tilt_deg = 20;        ///< each board turned by up to this about an axis in its plane
  double noise_px = 0;         ///< Gaussian σ per coordinate
  uint64_t seed = 1;
};

struct SyntheticOmniViews {
  std::vector<OmniView> views;
  std::vector<geometry::Rigid3> camera_from_board;  ///< the truth
};

struct BoardImageOptions {
  int supersampling = 3;     ///< samples per pixel side
  double px_per_mm = 10;     ///< the board drawing's resolution
  double margin_mm = 15;     ///< white border around the squares
  uint8_t background = 70;   ///< what the rays that miss the board see (0 outside the model)
  double noise_dn = 1.0;     ///< Gaussian σ, 8-bit DN
  uint64_t seed = 1;
};

/// The board as `model` sees it at `camera_from_board`: 8-bit grey, each pixel the mean of its
/// supersampling² rays (the board drawing sampled bilinearly where they hit it); pixels without a
/// ray (outside a fisheye's image circle) are 0. The truth is `model.ProjectPoint` of the corners.
base::StatusOr<cv::Mat> RenderBoardImage(const geometry::CameraModel& model, const BoardSpec& spec,
                                         const geometry::Rigid3& camera_from_board, const BoardImageOptions& options = {});

base::StatusOr<SyntheticOmniViews> MakeSyntheticOmniViews(const geometry::CameraModel& model, const SyntheticOmniOptions& options);

}  // namespace fringe::calib
