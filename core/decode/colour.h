#pragma once
// Colour single shot (phase_shifting.md §10): the three steps of a 3-step set packed in R, G, B
// of one pattern and captured in one colour image. A colour camera's channels mix the
// projector's: camera c = Σ_p M(c, p)·projector p + black_c, with per-channel gains on the
// diagonal (imbalance: green strongest) and crosstalk off it (strong G–R and G–B, weak R–B).
// Compensation inverts that: projector p = (M⁻¹ (camera − black))_p. Without it the three
// steps carry each other's fringes and the phase error repeats with the fringe (2nd and 3rd
// harmonics of the phase).
//
//   ColourCompensation c = ...;                    // from pipeline::CalibrateColour
//   std::vector<cv::Mat> steps;
//   SplitRgbPacked(bgr, &c, &steps);               // I1, I2, I3 as CV_32F

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/base/status.h"

namespace fringe::decode {

struct ColourCompensation {
  cv::Matx33d mixing = cv::Matx33d::eye();  ///< camera (R, G, B) from projector (R, G, B)
  cv::Vec3d black{0, 0, 0};                 ///< camera R, G, B with the projector black (DN)
  /// `mixing` finite and well conditioned (σ_max/σ_min < 1e4), black finite.
  bool Check(std::string* why) const;
};

/// A BGR capture (8/16-bit) of an rgb_packed set → the projector's R, G, B images (CV_32F, DN of
/// the strongest channel), compensated when `compensation` is given, else the camera channels
/// as they are. Pixels with a saturated camera channel (at `saturation`, ≤ 0 = the type's
/// maximum) become NaN.
void SplitRgbPacked(const cv::Mat& bgr, const ColourCompensation* compensation, double saturation,
                    std::vector<cv::Mat>* rgb);

/// The part of the phase error that repeats with the fringe, on a smooth surface: `smooth` is a
/// continuous phase map of it (absolute, or one region's relative phase; NaN = invalid), `pattern`
/// the wrapped phase the pattern showed there. A 3rd-order polynomial in the pixel coordinates is
/// fitted to `smooth` (every 4th pixel of `mask`), then the residual to the first three harmonics
/// of `pattern`; the result is their RMS amplitude, sqrt(Σ (a_k² + b_k²)/2) in rad — noise and the
/// surface's shape are not in it. kNoSignal with fewer than 1000 pixels.
base::StatusOr<double> PeriodicPhaseError(const cv::Mat& smooth, const cv::Mat& pattern, const cv::Mat& mask);

}  // namespace fringe::decode
