#pragma once
// "The projector captures images" (phase_shifting.md §4, Zhang–Huang): absolute phase in both
// directions gives every camera pixel its projector pixel (u, v); board corners found in the
// camera image are carried into the projector through a *local homography* fitted to the decoded
// pixels around each corner — sub-pixel and robust where nearest-pixel lookup is neither.
#include <opencv2/core.hpp>
#include <string>

#include "core/base/status.h"
#include "core/calib/camera_calibration.h"

namespace fringe::calib {

enum class HomographyEstimator { kLeastSquares, kRansac, kLmeds };

bool ParseHomographyEstimator(const std::string& name, HomographyEstimator* e);

struct CornerMappingOptions {
  int window_px = 10;  ///< half size of the square window around each corner (SLStudio: 10)
  HomographyEstimator estimator = HomographyEstimator::kLmeds;
  double ransac_threshold_px = 1.0;  ///< projector pixels, for kRansac
  /// Valid decoded pixels needed in a window (of (2·window+1)²) to map its corner.
  int min_pixels = 40;
  /// The projector's image: a corner mapped outside it (calib::InsideImage, the rule the
  /// calibration applies to every point) is dropped. 0 x 0: not checked.
  cv::Size projector;
  bool Check(std::string* why) const;
};

struct CornerMappingReport {
  int mapped = 0;
  int dropped = 0;  ///< corners with too few valid pixels around them (shadow, board edge)
  int outside = 0;  ///< corners that mapped outside the projector's image (counted in `dropped` too)
};

/// `u`, `v`: CV_32F projector column / row per camera pixel (NaN or mask 0 = not decoded).
/// Returns the view with projector pixels as image points (only the mapped corners).
base::StatusOr<ViewObservations> MapCornersToProjector(const ViewObservations& camera_view, const cv::Mat& u,
                                                       const cv::Mat& v, const cv::Mat& mask,
                                                       const CornerMappingOptions& options,
                                                       CornerMappingReport* report = nullptr);

}  // namespace fringe::calib
