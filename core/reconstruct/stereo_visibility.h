#pragma once
// Two cameras with the visibility-modulated pattern (phase_shifting.md §9): one 3-image set of
// vertical fringes whose visibility is a triangle wave down the projector rows, with 30° jump
// lines for the absolute phase. Each camera decodes one absolute phase (u^p) and the data
// modulation γ, which names the projector row within half a visibility period.
//
// The matching runs on the pair's rectification (StereoRectification, made with the rays): each
// camera's phase and γ are resampled once per pair into its rectified view, where a row of one
// view is the same epipolar line in the other. Matching a left pixel (phase Φ, modulation γ) at
// its rectified row y₀:
//   1. the epipolar strip: the right rows within ± epipolar_band_px / 2 of y₀. It must stay
//      narrower than half a visibility period in camera rows, where γ is monotonic;
//   2. on each, the equal-phase curve: the sub-pixel column where the row's phase equals Φ (rows
//      are searched by bisection, or a few steps from the row's last search: u^p grows along a
//      row; where it folds back behind an occluding edge, each run is searched and the crossing
//      whose γ is nearest taken; a value within half a pixel beyond a run's end counts);
//   3. γ picks the row: the cost (distance to y₀ / σ_e)² + ((γ_r − γ) / σ_γ)², minimised over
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
  /// Full height of the strip searched (right rows): 3 px, the rows within ±1.5 px of the epipolar
  /// line (3 or 4 rows; the source searches 3–5). It must exceed twice the calibration's epipolar
  /// error (a good stereo calibration: ≤ 0.3 px).
  double epipolar_band_px = 3.0;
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
/// TriangulateStereoPhase. `rays` (optional): MakeStereoRays of `stereo`, with its rectification,
/// made once per rig (else made here). Fails with kBadInput for captures without an absolute
/// vertical phase, sizes unlike the calibration's, or cameras that cannot be rectified (a
/// baseline along their optical axes), and kNoSignal when no left pixel finds a match.
/// report->off_epipolar stays 0: the strip is the band.
base::Status TriangulateStereoVisibility(const decode::DecodeResult& left, const decode::DecodeResult& right,
                                         const geometry::StereoPair& stereo, const StereoVisibilityOptions& options,
                                         geometry::PointCloud* cloud, StereoPhaseReport* report,
                                         const StereoRays* rays = nullptr);

}  // namespace fringe::reconstruct
