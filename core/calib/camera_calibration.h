#pragma once
// Planar (board) calibration of a camera — or of a projector, from board corners mapped into its
// pixels — and stereo calibration of two devices that saw the same board poses.
//
// Method: OpenCV's planar method (Zhang) for the initial estimate, then a Ceres bundle adjustment
// over the intrinsics and every view's pose (angle-axis + translation) with the chosen distortion
// model. Parameter standard deviations come from the covariance of the solution, (JᵀJ)⁻¹ scaled by
// the residual variance σ̂² = SSR / (2N − p) (phase_shifting.md §4: the source chose the model by
// these uncertainties; `CompareDistortionModels` reports them side by side).
//
// RMS errors follow OpenCV: sqrt(Σ |r_i|² / N) over N points (a point's residual is 2-D).
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/calib/board.h"
#include "core/geometry/camera.h"
#include "core/geometry/pose.h"

namespace fringe::calib {

enum class DistortionModel { kNone, kK1, kK1K2, kK1K2P1P2, kFull };

/// "none", "k1", "k1k2", "k1k2p1p2", "full" (k1 k2 p1 p2 k3).
bool ParseDistortionModel(const std::string& name, DistortionModel* model);
const char* DistortionModelName(DistortionModel model);
/// Which of the 5 coefficients (k1, k2, p1, p2, k3) the model estimates.
std::array<bool, 5> FreeDistortion(DistortionModel model);

struct CameraCalibrationOptions {
  DistortionModel model = DistortionModel::kK1K2P1P2;
  bool fix_aspect_ratio = false;     ///< fy / fx stays as the initial estimate's (1 for square pixels)
  bool fix_principal_point = false;  ///< (cx, cy) stays at the image centre ((w−1)/2, (h−1)/2)
  int max_iterations = 100;
  /// Views whose tilt is below this are "fronto-parallel"; if every view is, the focal length is
  /// not observable and calibration fails (a foreshortening measure that needs no intrinsics).
  double min_tilt_deg = 3.0;
  int min_views = 3;
  bool Check(std::string* why) const;
};

/// Whether an image point lies inside a width x height image (pixel centres at integers, the
/// border half a pixel out): the rule every calibration applies to its points, and the projector
/// corner mapping to what it keeps.
bool InsideImage(const Eigen::Vector2d& p, int width, int height);

/// The board points seen in one view (object points on the board plane z = 0, mm).
struct ViewObservations {
  std::string name;  ///< e.g. the image file, for messages
  std::vector<Eigen::Vector3d> object;
  std::vector<Eigen::Vector2d> image;
};

/// Views that show the board at the same place as an earlier view (the same image given twice,
/// or a board that did not move): corners within `tolerance_px` on average. Returns, for each
/// view, the index of the earlier view it repeats, or −1.
std::vector<int> RepeatedViews(const std::vector<ViewObservations>& views, double tolerance_px = 0.5);

/// The detected points of `detection` paired with their board positions.
ViewObservations ObservationsFromDetection(const std::string& name, const BoardSpec& board,
                                           const BoardDetection& detection);

/// The perspective terms (h31, h32) of the board-to-image homography normalized by h33 (1/mm):
/// their signs say which board edge is nearer the camera (h31 > 0: the right edge, h32 > 0: the
/// bottom one). Empty when the view has fewer than 4 points or no homography.
std::optional<Eigen::Vector2d> BoardPerspective(const ViewObservations& view);

/// Standard deviations of the intrinsics (0 for fixed parameters).
struct IntrinsicsStd {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 5> distortion{0, 0, 0, 0, 0};
};

struct CameraCalibration {
  geometry::PinholeCamera camera;
  IntrinsicsStd std;
  DistortionModel model = DistortionModel::kK1K2P1P2;
  bool fixed_aspect_ratio = false, fixed_principal_point = false;  ///< as calibrated
  std::vector<geometry::Rigid3> camera_from_board;  ///< per view
  std::vector<std::string> view_names;
  double rms_px = 0;
  std::vector<double> view_rms_px;
  /// residuals[view][point] = projected − observed, px.
  std::vector<std::vector<Eigen::Vector2d>> residuals;
  int observations = 0;   ///< points used
  double sigma_px = 0;    ///< residual std per coordinate, sqrt(SSR / (2N − p))
};

/// Calibrates one device of `width` x `height` pixels from >= options.min_views views. Bad input
/// (too few views, too few points in a view, degenerate poses, points outside the image) fails with
/// a message naming the view.
base::StatusOr<CameraCalibration> CalibrateCamera(const std::vector<ViewObservations>& views, int width, int height,
                                                  const CameraCalibrationOptions& options,
                                                  base::JobContext* job = nullptr);

/// Re-solves with the same views minus `drop` (indices into `views`).
std::vector<ViewObservations> WithoutViews(const std::vector<ViewObservations>& views, const std::vector<int>& drop);

struct ModelComparison {
  DistortionModel model;
  double rms_px = 0;
  std::array<double, 5> distortion{};
  std::array<double, 5> distortion_std{};
  /// Largest std/|value| over the model's free coefficients: above ~0.5 a term is not determined.
  double worst_relative_std = 0;
};

/// Calibrates with every model from none to full and reports RMS and coefficient uncertainties;
/// `recommended` gets the simplest model whose coefficients are all determined (relative std < 0.5)
/// and whose RMS is within 5% of the best RMS.
base::StatusOr<std::vector<ModelComparison>> CompareDistortionModels(const std::vector<ViewObservations>& views,
                                                                      int width, int height,
                                                                      CameraCalibrationOptions options,
                                                                      DistortionModel* recommended);

/// Two devices that observed the same board poses: `views_a[i]` and `views_b[i]` are view i as
/// seen by device a and b (points matched by object position).
struct StereoCalibrationOptions {
  bool fix_intrinsics = true;  ///< as OpenCV's CALIB_FIX_INTRINSIC; false refines both devices too
  int max_iterations = 100;
  /// max_iterations in [1, 100000]; `why` names the field.
  bool Check(std::string* why) const;
};

struct StereoCalibration {
  geometry::Rigid3 b_from_a;
  double rms_px = 0;  ///< over both devices' points (OpenCV's stereoCalibrate convention)
  std::vector<double> view_rms_px;
  /// std of the translation (mm) and rotation (deg, per angle-axis component)
  Eigen::Vector3d translation_std = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_std_deg = Eigen::Vector3d::Zero();
  geometry::PinholeCamera a, b;  ///< the intrinsics used (refined when not fixed)
  std::vector<geometry::Rigid3> a_from_board;
};

base::StatusOr<StereoCalibration> CalibrateStereo(const CameraCalibration& a, const std::vector<ViewObservations>& views_a,
                                                  const CameraCalibration& b, const std::vector<ViewObservations>& views_b,
                                                  const StereoCalibrationOptions& options, base::JobContext* job = nullptr);

}  // namespace fringe::calib
