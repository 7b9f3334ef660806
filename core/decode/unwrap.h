#pragma once
// Absolute phase: temporal (multi-frequency) and Gray-code-assisted unwrapping, and the mapping
// of absolute phase to projector coordinates (phase_shifting.md §2–3).
//
// Temporal, one step from a coarser absolute phase Φc (pitch pc) to a finer wrapped phase ψf
// (pitch pf): Φf = ψf + 2π·round((Φc·pc/pf − ψf)/2π). With a 1-period cue Φc = ψc.
// Gray code: stripe index s (stripes of pitch/2) gives the coarse phase π(s + ½), which is within
// π/2 of the truth even when s is off by one at a stripe edge; Φ = ψ + 2π·round((π(s+½) − ψ)/2π).

#include <opencv2/core.hpp>

#include <vector>

#include "core/base/status.h"

namespace fringe::decode {

/// One temporal step. `coarse_absolute` and `fine_wrapped` are CV_32F of equal size; `ratio` is
/// pc/pf (> 1). Pixels where |Φc·ratio − Φf| exceeds `max_residual` (radians) become NaN, as do
/// NaN inputs. Output CV_32F.
void UnwrapTemporal(const cv::Mat& coarse_absolute, double ratio, const cv::Mat& fine_wrapped,
                    double max_residual, cv::Mat* fine_absolute);

/// Decodes a Gray code with inverses: `images` = bit0, ~bit0, bit1, ~bit1, … (MSB first).
/// A pixel is valid where all but at most one |bit − inverse| ≥ `min_contrast` (DN): at a stripe
/// edge one bit is ambiguous by construction. Output: CV_32S stripe index (−1 where invalid).
base::Status DecodeGrayCode(const std::vector<cv::Mat>& images, int bits, bool inverse,
                            double min_contrast, const cv::Mat& threshold, cv::Mat* stripe);

/// Gray-code-assisted unwrapping with stripes of pitch/2 (see above). NaN where stripe < 0.
void UnwrapWithGrayCode(const cv::Mat& wrapped, const cv::Mat& stripe, cv::Mat* absolute);

/// u = Φ·pitch/(2π); NaN where Φ is NaN or u falls outside [−0.5, extent − 0.5].
void PhaseToProjectorCoordinate(const cv::Mat& absolute, double pitch_px, int extent,
                                cv::Mat* coordinate);

}  // namespace fringe::decode
