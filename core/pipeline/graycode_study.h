#pragma once
// The Gray-code degradation study of Tardif & Roy (graycode_mrf.md §7) on the virtual scanner:
// the planes-gray scene seen by a row of cameras on one baseline; every capture degraded by a
// contrast reduction K % and noise σ; each camera's x and y codes labelled by P, Q, M1 and M2;
// camera 0 matched in the others through their inverse projector maps (decode/inverse_map.h).
// Metrics per (K, method), against the simulation's truth:
//   code_error_px       mean ‖(u, v) − (u, v)_true‖ in projector pixels over camera-0 pixels
//                       labelled in both directions (the stripe centre against the exact coordinate;
//                       a perfect decode gives ≈ 0.38, the mean distance to a pixel's centre);
//   disparity_error_px  mean |D − D_true| over the pixels with a recovered disparity, D the
//                       baseline-normalised disparity averaged over the cameras (to the farthest
//                       camera's baseline) and D_true = f·b/Z;
//   recovered_pixels    camera-0 pixels with a recovered disparity.
// And the code error of M1 and M2 against ξ at one K.

#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/decode/graycode.h"

namespace fringe::pipeline {

struct GrayStudyOptions {
  std::vector<double> contrast_reductions = {0, 10, 20, 30, 40, 50, 60};  ///< K, percent
  double noise_sigma = 5;       ///< σ in 8-bit DN, added after the contrast reduction
  int cameras = 4;              ///< camera 0 and cameras − 1 others on the baseline (2..8)
  double baseline_mm = 20;      ///< spacing of the cameras
  /// Sensor crop (0 = the full 1008×1018) and the pixel pitch factor: 0.5 halves the focal length,
  /// so a camera pixel sees two projector pixels (ρ ≈ 0.5).
  int width = 0, height = 0;
  double pixel_scale = 1.0;
  std::vector<double> xis = {0, 0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2, 6.4, 12.8, 25.6};
  double xi_contrast_reduction = 40;  ///< K of the ξ sweep
  decode::GrayCodeOptions gray;       ///< K_c, K_r, ρ, ε, ξ of M2, ICM (labeling is set per method)
  double round_trip_px = 1.0;         ///< the round-trip check's threshold (projector pixels)
  uint64_t seed = 1;
  bool Check(std::string* why) const;
};

struct GrayStudyRow {
  double contrast_reduction = 0;
  std::string method;  ///< P, Q, M1, M2
  double code_error_px = 0;
  double disparity_error_px = 0;
  long recovered_pixels = 0;
  long labelled_pixels = 0;   ///< camera-0 pixels labelled in both directions
  double confident_fraction = 0;  ///< camera 0, both directions
  int icm_iterations = 0;     ///< camera 0, the larger of the two directions
  double ms = 0;              ///< labelling time, camera 0, both directions
};

struct GrayXiRow {
  double xi = 0;
  std::string method;  ///< M1, M2
  double code_error_px = 0;
};

struct GrayStudy {
  std::vector<GrayStudyRow> rows;
  std::vector<GrayXiRow> xi_rows;
  double rho = 0;  ///< camera 0's estimated ρ (x code) at K = 0
};

base::Status RunGrayCodeStudy(const GrayStudyOptions& options, GrayStudy* study, base::JobContext* job = nullptr);

/// results.csv (K,method,code_error_px,disparity_error_px,recovered_pixels), xi.csv
/// (xi,method,code_error_px) and the plots code_error.png, disparity_error.png, recovered_pixels.png,
/// xi.png; every file written atomically, the folder created.
base::Status WriteGrayCodeStudy(const GrayStudy& study, const std::string& dir);

}  // namespace fringe::pipeline
