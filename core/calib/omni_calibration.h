#pragma once
// Calibration of the Taylor omnidirectional model from views of a planar board (omni_taylor.md
// §2, §4; Scaramuzza et al. 2006 and the OCamCalib toolbox's refinements):
//   1. per view, the linear extrinsics: u(r21 X + r22 Y + t2) − v(r11 X + r12 Y + t1) = 0 by SVD,
//      r31, r32 from orthonormality, the four candidates reduced by positive depth for every
//      point, then by a per-view quadratic fit's a2 ≥ 0 (the toolbox's branch);
//   2. jointly, the intrinsics a0, a2..aN and one t3 per view by least squares, its columns scaled
//      (ρ^N reaches 1e11);
//   3. the centre: iterations of a grid of candidate centres, each scored by the reprojection
//      RMS of steps 1–2 (9 iterations of 6×6, first over ±H/4, ±W/4, then ±1 step around the best);
//   4. Ceres: every intrinsic (xc, yc, c, d, e, a0, a2..aN) and every pose, pixel reprojection
//      error through world2cam (the root's derivative by one Newton step on Jets from the root,
//      which is implicit differentiation), optionally under a Huber loss; standard deviations
//      from the covariance scaled by the residual variance.
// Degree `0` = automatic: every degree from 2 to max_auto_degree is calibrated on all views but
// one fold and scored on the held-out fold (its poses fitted with the intrinsics fixed); the
// lowest degree within 2 % of the best held-out RMS wins.
// Errors: "rms" is √(mean of squared Euclidean pixel errors); a view's mean ± std are of the
// Euclidean errors of its points.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/geometry/omni_camera.h"
#include "core/geometry/pose.h"

namespace fringe::calib {

/// One board view: board points (X, Y) in mm on the board's plane and where the image shows them.
struct OmniView {
  std::string name;
  std::vector<Eigen::Vector2d> board_points;
  std::vector<Eigen::Vector2d> image_points;
};

struct OmniCalibrationOptions {
  int degree = 4;              ///< N of f(ρ); 0 = automatic (held-out views)
  int max_auto_degree = 6;     ///< the highest degree the automatic choice tries
  bool search_center = true;   ///< step 3 (else the centre starts at initial_center / the image centre)
  Eigen::Vector2d initial_center{-1, -1};  ///< x, y; negative = the image centre
  int center_grid = 6, center_iterations = 9;
  bool refine = true;          ///< step 4
  bool refine_affine = true;   ///< c, d, e free in step 4 (else identity)
  double huber_px = 0;         ///< > 0: Huber loss with this scale (px)
  int max_iterations = 200;
  double inverse_max_error_px = 0.01;  ///< the fast path's fit (TaylorOmniCamera::FitInverse)
  bool Check(std::string* why) const;
};

struct OmniViewResult {
  std::string name;
  bool used = false;
  std::string problem;  ///< why a view was left out (empty when used)
  double rms_px = 0, mean_px = 0, std_px = 0;
  geometry::Rigid3 camera_from_board;  ///< camera frame as TaylorOmniCamera's (x right, y down, z forward)
  std::vector<Eigen::Vector2d> residuals;  ///< per point, projected − observed, px (used views)
};

struct OmniDegreeScore {
  int degree = 0;
  double train_rms_px = 0;    ///< all views
  double heldout_rms_px = 0;  ///< the held-out folds (0 when not computed)
};

struct OmniCalibration {
  geometry::TaylorOmniCamera camera;
  double rms_px = 0;         ///< after refinement
  double linear_rms_px = 0;  ///< after steps 1–3
  std::vector<OmniViewResult> views;
  std::vector<OmniDegreeScore> degrees;  ///< the automatic choice's table (one row for a fixed degree)
  /// Standard deviations: xc, yc, c, d, e, then a0, a2, …, aN (empty when not estimable).
  std::vector<double> std_dev;
  int ViewsUsed() const;
};

/// Every view needs at least 6 points (the linear extrinsics); views whose linear step finds no
/// consistent pose are listed with the reason and left out. Fails with kBadInput when fewer than
/// 2 views remain (the intrinsics need tilted views) or the degree is too high for the data.
base::StatusOr<OmniCalibration> CalibrateOmni(const std::vector<OmniView>& views, cv::Size image_size,
                                              const OmniCalibrationOptions& options, base::JobContext* job = nullptr);

/// How well a given model explains board views: each view's pose is fitted with `camera` held
/// fixed (the linear extrinsics' candidates, t3 from the model, then Ceres), and its errors are
/// reported as CalibrateOmni reports them. For checking a calibration — this project's, or
/// OCamCalib's calib_results.txt — on the images it came from or on new ones. A view with fewer
/// than 6 points, or whose pose the model cannot fit, is listed with why. The result's `camera`
/// is `camera`; it has no degree table and no standard deviations. Fails with kBadInput when no
/// view can be fitted, or the model is not usable.
base::StatusOr<OmniCalibration> CheckOmniModel(const geometry::TaylorOmniCamera& camera, const std::vector<OmniView>& views);

}  // namespace fringe::calib
