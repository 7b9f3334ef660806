#pragma once
// The inverse projector map C⁻¹ (projector pixel → camera position) and camera–camera matching
// through the projector (graycode_mrf.md §6).
//
// C⁻¹: every 2×2 patch of camera pixels whose four projector positions are known is a quad in the
// projector image. The homography from the camera's unit square to that quad (closed form) is
// inverted at every integer projector pixel inside the quad: the camera position there, sub-pixel
// by construction. A quad is skipped when an edge or diagonal is longer than `max_edge_px` (it
// straddles a depth discontinuity) or it is degenerate (area below `min_area_px2`, not convex);
// a projector pixel inside several quads gets their mean.
// Matching: camera-0 pixel β with projector position C_0(β) matches C_i⁻¹(C_0(β)) in camera i,
// kept only when camera i decodes (nearest pixel) a position within `round_trip_px` of C_0(β).
// Disparity of n cameras on one baseline, rescaled to camera j's baseline and averaged:
//   D_0j(β) = (1/n') Σ_i (b_j / b_i)·‖β − C_i⁻¹(C_0(β))‖ over the n' cameras whose match was kept.

#include <opencv2/core.hpp>

#include <vector>

#include "core/base/status.h"

namespace fringe::decode {

struct InverseMapOptions {
  double max_edge_px = 0;       ///< 0 = 4 × the median quad edge + 1 projector pixel
  double min_area_px2 = 1e-3;   ///< smaller quads are degenerate
  /// Threads building the map: 0 = OpenCV's pool; 1 = the calling thread alone (for callers that
  /// build two maps at once, one per thread: no partial maps to merge).
  int threads = 0;
  bool Check(std::string* why) const;
};

struct InverseMapReport {
  long quads = 0;             ///< patches with four known corners
  long discontinuous = 0;     ///< skipped: straddling a discontinuity
  long degenerate = 0;        ///< skipped: degenerate or not convex
  long filled = 0;            ///< projector pixels given a camera position
  double max_edge_px = 0;     ///< the threshold used
};

/// `u`, `v`: CV_32F projector column and row per camera pixel (NaN unknown). `inverse`: CV_32FC2
/// camera (x, y) per projector pixel, `projector` in size, NaN where none.
base::Status InverseProjectorMap(const cv::Mat& u, const cv::Mat& v, cv::Size projector,
                                 const InverseMapOptions& options, cv::Mat* inverse, InverseMapReport* report);

/// Camera position at projector (pu, pv): bilinear over the projector pixels of non-zero weight
/// when all of them are known, else (with `nearest_fallback`) the nearest one. False when none is.
bool LookupInverseMap(const cv::Mat& inverse, double pu, double pv, cv::Point2f* out, bool nearest_fallback = true);

struct MatchReport {
  long candidates = 0;    ///< camera-0 pixels with a projector position
  long no_inverse = 0;    ///< … whose projector pixel camera i never saw
  long round_trip = 0;    ///< … rejected by the round-trip check
  long matched = 0;
};

/// Matches of camera 0's pixels in camera i: `match` CV_32FC2 camera-i (x, y) per camera-0 pixel
/// (NaN unmatched). `u0`, `v0` camera 0's projector positions; `inverse_i`, `u_i`, `v_i` camera i's.
base::Status MatchThroughProjector(const cv::Mat& u0, const cv::Mat& v0, const cv::Mat& inverse_i,
                                   const cv::Mat& u_i, const cv::Mat& v_i, double round_trip_px, cv::Mat* match,
                                   MatchReport* report);

/// The baseline-normalised mean disparity D_0j (CV_32F, NaN where no camera matched) from the
/// matches of cameras i = 1..n (`baselines[i]` = distance from camera 0) rescaled to `target_baseline`.
base::Status AverageDisparity(const std::vector<cv::Mat>& matches, const std::vector<double>& baselines,
                              double target_baseline, cv::Mat* disparity);

}  // namespace fringe::decode
