#pragma once
// Gamma / response calibration (phase_shifting.md §10 and the calibration issue): project a ramp
// of uniform grey levels, measure the camera's mean response over the pixels the projector lights,
// fit the projector's transfer curve, and build the LUT that pre-compensates fringe patterns so the
// projected intensity is linear in the pattern value. A non-linear projector bends the sinusoids
// and gives N-step phase a periodic error (at N times the fringe frequency for N steps);
// `ResidualPhaseError` measures it on a flat surface before and after.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/base/status.h"

namespace fringe::calib {

struct ResponseCurve {
  std::vector<double> levels;    ///< projector drive levels, 0..1, increasing
  std::vector<double> response;  ///< mean camera response at each level (DN)
  int pixels = 0;                ///< pixels averaged (lit by the projector, unsaturated)
};

struct ResponseOptions {
  /// Pixels whose response between the darkest and brightest level is below this (8-bit DN; x257
  /// for 16-bit) are not lit by the projector and are ignored.
  double min_range_dn = 20;
  /// Pixels reaching this fraction of full scale at any level are saturated and ignored.
  double saturation = 0.98;
};

/// `captures[i]` is the camera image for drive level `levels[i]` (same size and type).
base::StatusOr<ResponseCurve> MeasureResponse(const std::vector<cv::Mat>& captures, const std::vector<double>& levels,
                                              const ResponseOptions& options = {});

struct GammaCalibration {
  double gamma = 1;        ///< best power-law exponent: response ∝ level^gamma
  double fit_rms = 0;      ///< RMS of the power law against the normalized response (0..1)
  std::vector<double> levels, normalized;  ///< the measured transfer curve, normalized to 0..1
  /// Pre-compensation LUT (patterns::PatternSequence::precompensation): the drive level for each
  /// of `lut.size()` evenly spaced wanted outputs, from the measured curve (monotone, interpolated).
  std::vector<double> lut;
};

/// Fails with kNoSignal when the response does not increase with the drive level.
base::StatusOr<GammaCalibration> FitGamma(const ResponseCurve& curve, int lut_size = 256);

struct PhaseErrorReport {
  double rms_rad = 0;   ///< RMS of the residual after a smooth per-row fit (unwrapping errors excluded)
  double peak_rad = 0;  ///< largest |residual| among those
  int rows = 0;         ///< rows used
  /// Pixels off by more than π: wrong fringe orders (a bent 1-period cue unwraps wrongly).
  double unwrap_error_fraction = 0;
};

/// The periodic phase error on a flat, smoothly varying surface: every row of the absolute phase
/// (valid where `mask` != 0) is fitted by a cubic polynomial in x, refitted without the pixels off
/// by more than π (counted as unwrapping errors); the remaining residuals' RMS is the error (noise
/// plus the periodic error gamma causes). Needs rows with ≥ 50 valid pixels.
base::StatusOr<PhaseErrorReport> ResidualPhaseError(const cv::Mat& absolute_phase, const cv::Mat& mask);

}  // namespace fringe::calib
