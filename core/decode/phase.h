#pragma once
// Wrapped phase, bias I', modulation I'', data modulation γ and texture from N-step
// phase-shifted images (phase_shifting.md §1).
//
// For I_k = I' + I''·cos(φ + δ_k):
//   uniform δ_k (N ≥ 3):   φ = atan2(−Σ I_k sin δ_k, Σ I_k cos δ_k),  I'' = (2/N)·|Σ I_k e^{iδ_k}|
//   three-step α = 2π/3:   φ = atan2(√3 (I1 − I3), 2 I2 − I1 − I3)      (the source's closed form)
//   three-step, general α: φ = atan{[(1 − cos α)/sin α] (I1 − I3)/(2I2 − I1 − I3)}
//   non-uniform δ_k:       least squares for (I', I'' cos φ, I'' sin φ)
// One kernel computes all of them: the per-pixel least-squares solution with the 3×N
// pseudo-inverse precomputed, which reduces exactly to each closed form above (tests check that)
// at the cost of the closed form itself (three multiply-adds per frame and pixel).
// γ = I''/I'; texture without fringes = I' + I''. φ is in [0, 2π).
//
//   PhaseMaps m;
//   Status s = ComputeWrappedPhase({i1, i2, i3}, group.ShiftsOrDefault(), {}, &m);

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/base/status.h"

namespace fringe::decode {

struct PhaseMaps {
  cv::Mat phase;       ///< CV_32F wrapped phase in [0, 2π)
  cv::Mat bias;        ///< CV_32F I' in camera DN
  cv::Mat modulation;  ///< CV_32F I'' in camera DN
  cv::Mat valid;       ///< CV_8U 255 where no frame saturated and I'' passes the thresholds
};

struct PhaseOptions {
  /// DN at or above which a pixel counts as saturated; ≤ 0 means the type's maximum
  /// (255 for CV_8U, 65535 for CV_16U; float inputs are never saturated).
  double saturation_level = 0;
  /// Validity thresholds for `valid`: I'' ≥ min_modulation (DN) and I''/I' ≥ min_gamma.
  double min_modulation = 0;
  double min_gamma = 0;
  /// Compute bias/modulation/valid too (phase alone is faster).
  bool all_maps = true;
  bool Check(std::string* why) const;
};

/// The uniform shifts δ_k = 2π (k − (N−1)/2)/N.
std::vector<double> UniformShifts(int steps);

/// Images: N single-channel CV_8U, CV_16U or CV_32F of equal size and type; `shifts` has N
/// entries. Returns kBadInput naming the frame for a mismatch (programmer-facing callers that
/// have already validated get no other failure).
base::Status ComputeWrappedPhase(const std::vector<cv::Mat>& images,
                                 const std::vector<double>& shifts, const PhaseOptions& options,
                                 PhaseMaps* out);

/// Simple per-pixel reference (std::atan2, double precision, cv::Mat::at) for differential tests.
void ComputeWrappedPhaseReference(const std::vector<cv::Mat>& images,
                                  const std::vector<double>& shifts, PhaseMaps* out);

/// Data modulation γ = I''/I' (0 where I' ≤ 0).
cv::Mat DataModulation(const PhaseMaps& maps);
/// Texture without fringes I' + I'' (phase_shifting.md §1, ch. 4).
cv::Mat Texture(const PhaseMaps& maps);

}  // namespace fringe::decode
