#pragma once
// `fringe calibrate colour`: measures how a colour camera mixes the projector's channels (the
// 3×3 crosstalk matrix with the channel gains on its diagonal, phase_shifting.md §10), and how
// much periodic phase error the compensation removes on a flat target.
//
// The capture set (ColourCalibrationSequence): black, full red, full green, full blue, then one
// colour shot of an rgb_packed 3-step set. Column p of the matrix is the camera's mean response
// to projector channel p alone, black subtracted, over the lit pixels of a flat target, scaled so
// that the largest diagonal entry is 1. The check decodes the colour shot with and without the
// compensation (spatially unwrapped; absolute when the set has jump lines) and reports the
// periodic phase error of each (decode/colour.h, PeriodicPhaseError).
//
//   auto r = CalibrateColour(sequence, frames, {});
//   WriteColourCalibration("colour.yaml", *r);      // fringe scan/reconstruct --colour-calib

#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/decode/decoder.h"
#include "core/patterns/sequence.h"
#include "core/sim/presets.h"

namespace fringe::pipeline {

struct ColourCalibration {
  decode::ColourCompensation compensation;
  double periodic_phase_error_before_rad = 0;
  double periodic_phase_error_after_rad = 0;
  int pixels = 0;  ///< lit pixels the matrix was measured on
};

/// Black, red, green, blue (full level) flats, then `fringes` (an rgb_packed set, one file).
patterns::PatternSequence ColourCalibrationSequence(const patterns::PatternSequence& fringes);

/// The calibration set the virtual scanner's colour camera captures for `scenario` (a colour
/// camera and an rgb_packed fringe set, else kInvalidArgument naming what it lacks):
/// ColourCalibrationSequence of its sequence and the frames rendered in its order.
struct ColourCalibrationSet {
  patterns::PatternSequence sequence;
  std::vector<cv::Mat> frames;
};
base::StatusOr<ColourCalibrationSet> RenderVirtualColourCalibration(const sim::Scenario& scenario);

/// `frames` in `sequence` order (colour captures; the rgb_packed set as one image). Errors name
/// what is missing (a channel flat, the colour shot) or wrong (grey captures, no lit pixels).
base::StatusOr<ColourCalibration> CalibrateColour(const patterns::PatternSequence& sequence,
                                                  const std::vector<cv::Mat>& frames,
                                                  const decode::DecodeOptions& options = {});

/// YAML: mixing (3×3, camera rows × projector columns), black, and the phase check.
base::Status WriteColourCalibration(const std::string& path, const ColourCalibration& c);
base::StatusOr<decode::ColourCompensation> ReadColourCalibration(const std::string& path);

}  // namespace fringe::pipeline
