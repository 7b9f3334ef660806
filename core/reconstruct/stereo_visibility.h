#pragma once
// Two cameras with the visibility-modulated pattern (phase_shifting.md §9): one 3-image set of
// vertical fringes whose visibility is a triangle wave down the projector rows, with 30° jump
// lines for the absolute phase. Each camera decodes one absolute phase (u^p) and the data
// modulation γ, which names the projector row within half a visibility period.
//
// Matching a left pixel (phase Φ, modulation γ):
//   1. the equal-phase curve in the right camera: on each right row, the sub-pixel column where
//      the right phase equals Φ (rows are searched by bisection: u^p grows along a row; where it
//      folds back behind an occluding edge, each run is searched and the crossing nearest the
//      epipolar curve taken). The row where the epipolar curve crosses it is found by secant
//      steps from the previous pixel's match, else from a coarse scan of the rows (the first
//      pixels of a row whose match lies where the guess row has no phase);
//   2. the epipolar strip: the rows within ± epipolar_band_px / 2 of where the left pixel's
//      epipolar curve crosses that equal-phase curve. The strip must stay narrower than half a
//      visibility period in camera rows, where γ is monotonic;
//   3. γ picks the row: the cost (epipolar distance / σ_e)² + ((γ_r − γ) / σ_γ)², minimised over
//      the strip's rows and refined to a sub-row by a parabola.
// A match is kept when |γ_r − γ| ≤ max_gamma_difference, when the right position matched back
// the same way (right to left) lands within max_back_match_px of the left pixel — where the
// right camera sees an occluder lit by the same projector column it does not — and when the two
// rays (each camera's nonlinear model) pass within max_ray_gap_mm; the point is the rays'
// midpoint (left camera frame).
// The projector's gamma and pattern errors change Φ and γ alike in both cameras, so they cancel.

#include "core/reconstruct/stereo_phase.h"

namespace fringe::reconstruct {

struct StereoVisibilityOptions {
  double epipolar_band_px = 4.0;      ///< full height of the strip searched (right rows)
  double sigma_epipolar_px = 0.5;     ///< weight of the epipolar distance in the cost
  double sigma_gamma = 0.03;          ///< weight of the γ difference in the cost
  double max_gamma_difference = 0.1;  ///< a match whose γ differs more is refused
  double max_ray_gap_mm = 2.0;
  /// The right match, matched back to the left camera, must land this close to the left pixel.
  /// Its spread is the two cameras' phase noise (about a pixel in the rows of low visibility);
  /// a match across an occlusion lands many pixels away.
  double max_back_match_px = 1.5;
  bool Check(std::string* why) const;
};

/// `left`/`right`: decodes with vertical fringes (absolute u^p) and their γ maps; `stereo` as for
/// TriangulateStereoPhase. Fails with kBadInput for captures without an absolute vertical phase or
/// sizes unlike the calibration's, and kNoSignal when no left pixel finds a match.
base::Status TriangulateStereoVisibility(const decode::DecodeResult& left, const decode::DecodeResult& right,
                                         const geometry::RigCalibration& stereo, const StereoVisibilityOptions& options,
                                         geometry::PointCloud* cloud, StereoPhaseReport* report,
                                         const StereoRays* rays = nullptr);

}  // namespace fringe::reconstruct
