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
  /// A specular highlight on a glossy board: a Gaussian of this peak (DN, 0 = none) and σ around
  /// the pixel glare_at, added before the noise and clipped at 255 (it hides a few squares).
  double glare_dn = 0, glare_sigma_px = 18;
  Eigen::Vector2d glare_at = Eigen::Vector2d::Zero();
  uint64_t seed = 1;
};

/// The board as `model` sees it at `camera_from_board`: 8-bit grey, each pixel the mean of its
/// supersampling² rays (the board drawing sampled bilinearly where they hit it); pixels without a
/// ray (outside a fisheye's image circle) are 0. The truth is `model.ProjectPoint` of the corners.
base::StatusOr<cv::Mat> RenderBoardImage(const geometry::CameraModel& model, const BoardSpec& spec,
                                         const geometry::Rigid3& camera_from_board, const BoardImageOptions& options = {});

base::StatusOr<SyntheticOmniViews> MakeSyntheticOmniViews(const geometry::CameraModel& model, const SyntheticOmniOptions& options);

}  // namespace fringe::calib
