#pragma once
// Accuracy against ground truth and the flat-board report (phase_shifting.md §6).

#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/calibration_io.h"
#include "core/geometry/point_cloud.h"
#include "core/geometry/triangulation.h"
#include "core/sim/renderer.h"

namespace fringe::pipeline {

struct TruthEvaluationOptions {
  /// Truth pixels within this many pixels of a silhouette, shadow or depth jump are left out.
  int edge_margin_px = 0;
  /// A depth difference between 4-neighbours larger than this (mm) counts as a jump.
  double jump_mm = 2.0;
  /// A point whose |error| exceeds this (mm) is an outlier (a wrong fringe order is ≥ 10 mm).
  double outlier_mm = 1.0;
};

struct TruthEvaluation {
  /// Signed distance to the true surface (+ behind it): the error along the camera ray times the
  /// cosine between the ray and the true surface normal (first order in the error).
  double rms_mm = 0, mean_mm = 0, max_mm = 0;  ///< max is of |e|
  double rms_along_ray_mm = 0;  ///< RMS of the error measured along the camera ray
  double valid_fraction = 0;  ///< truth pixels with a point / truth pixels considered
  size_t points = 0;          ///< points compared
  size_t truth_pixels = 0;    ///< truth pixels considered
  size_t outside = 0;         ///< points that fall on no considered truth pixel
  size_t outliers = 0;        ///< compared points with |error| > outlier_mm
  double outlier_fraction = 0;  ///< outliers / points
  cv::Mat error_map;            ///< CV_32F signed error (mm) per truth pixel, NaN where no point
};

/// Each point is projected into the (exact) camera onto pixel (x, y); its error is its distance
/// from the true surface point seen at (x, y), along the ray and projected on the true normal.
base::StatusOr<TruthEvaluation> EvaluateAgainstTruth(const geometry::PointCloud& cloud,
                                                     const sim::GroundTruth& truth,
                                                     const geometry::PinholeCamera& camera,
                                                     const TruthEvaluationOptions& options);

struct PlaneEvaluation {
  geometry::Plane plane;
  double rms_mm = 0;
  double peak_to_peak_mm = 0;
  double mean_abs_mm = 0;
  size_t points = 0;
};

/// Least-squares plane and signed distances. Fails with kBadInput for < 3 or collinear points.
base::StatusOr<PlaneEvaluation> EvaluatePlane(const geometry::PointCloud& cloud);

/// The flat-board report of phase_shifting.md §6: the plane fit, a map of the signed error over the
/// board (rasterised in the plane's own coordinates, so any cloud works, organized or not) and a row
/// profile through it.
struct FlatBoardReport {
  PlaneEvaluation fit;
  cv::Mat error_map;    ///< CV_32F signed distance to the plane (mm) per cell, NaN where empty
  double cell_mm = 0;   ///< cell size of the map
  int profile_row = 0;  ///< the map row of the profile
  std::vector<float> row_profile;  ///< error_map's row `profile_row` (NaN where empty)
};

/// `map_width` cells across the board's longer side; `profile_row` < 0: the middle row.
base::StatusOr<FlatBoardReport> EvaluateFlatBoard(const geometry::PointCloud& cloud, int map_width = 800,
                                                  int profile_row = -1);

/// The error map in false colour (turbo, symmetric range ±range_mm, empty cells dark grey) with
/// a labelled colour bar; 8-bit BGR for imwrite.
cv::Mat ErrorMapImage(const cv::Mat& error_mm, double range_mm);

/// A flat board's maps as files, what `fringe evaluate --plane --error-maps DIR` writes:
/// `stem`_error.png (ErrorMapImage, ±range_mm; 0: 3 × the fit's RMS), `stem`_error.tiff (the mm
/// values) and `stem`_profile.csv (position_mm,error_mm along the profile row), atomically.
base::Status WriteFlatBoardMaps(const FlatBoardReport& report, const std::string& stem, double range_mm);

/// Several boards as one: the RMS over all their points, the largest peak-to-peak.
struct FlatBoardsSummary {
  double rms_mm = 0;
  double peak_to_peak_mm = 0;
  size_t points = 0;
};
FlatBoardsSummary CombineFlatBoards(const std::vector<FlatBoardReport>& boards);

}  // namespace fringe::pipeline
