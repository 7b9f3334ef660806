#pragma once
// Decodes a whole capture set described by a PatternSequence into projector coordinates.
//
// For each fringe direction present: wrapped phase of every phase-shift set, then the absolute
// phase of the finest set, then u^p (or v^p) = Φ·pitch/2π. The fringe order comes from
//   temporal  the coarser sets, coarse to fine, when the coarsest has a single period;
//   gray      the Gray code of that direction;
//   quality / raster  the finest set alone, unwrapped spatially (spatial_unwrap.h), each region
//             then made absolute by a reference (absolute_phase.h): the sets' cue, markers, the
//             reference-line image ("centerline") or phase-jump lines — or left relative
//             (`absolute = kNone`: an unknown 2π·k per region, DirectionMaps::relative).
// `auto` picks temporal, else gray, else quality; and for spatial unwrapping markers, else phase
// jumps, else the reference-line image, else the cue, else none — whatever sequence.json
// describes. Raster, the scan-line baseline, follows every pixel with a phase (it has no notion
// of validity on its path); quality-guided unwrapping floods the valid pixels, cut where the
// phase derivative exceeds `max_phase_derivative` or its second difference exceeds
// `max_phase_curvature` (a discontinuity, even one of nearly a whole fringe), and
// `edge_erosion_px` around such cuts (mixed pixels), region by region; an eroded pixel comes
// back afterwards where its phase continues a region smoothly (within max_phase_curvature of the
// line through its two neighbours on that side, and no other region would take it).
// A pixel is valid when, in every set used, I'' ≥ min_modulation, γ ≥ min_gamma, no frame is
// saturated, the temporal unwrapping is self-consistent, the Gray code has contrast, and (spatial)
// its region was unwrapped and resolved.

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/base/status.h"
#include <optional>

#include "core/decode/absolute_phase.h"
#include "core/decode/colour.h"
#include "core/decode/graycode.h"
#include "core/decode/phase.h"
#include "core/decode/spatial_unwrap.h"
#include "core/geometry/calibration_io.h"
#include "core/patterns/sequence.h"

namespace fringe::decode {

struct DecodeOptions {
  /// Minimum modulation I'' in 8-bit DN (scaled ×257 for 16-bit captures). Range ≥ 0.
  double min_modulation = 4.0;
  /// Minimum data modulation γ = I''/I' (0..1).
  double min_gamma = 0.08;
  /// Saturation level in the capture's DN; ≤ 0 = the type's maximum.
  double saturation_level = 0;
  /// Largest accepted disagreement between a coarse prediction and the unwrapped fine phase (rad).
  double max_unwrap_residual = 1.2;
  /// Minimum |bit − inverse| in 8-bit DN for a Gray-code bit to count (scaled for 16-bit).
  double gray_min_contrast = 4.0;
  /// Below this fraction of usable pixels the decode fails with "no fringe contrast".
  double min_valid_fraction = 0.005;
  UnwrapMethod unwrap = UnwrapMethod::kAuto;
  AbsoluteMethod absolute = AbsoluteMethod::kAuto;
  /// Spatial unwrapping (its `method` follows `unwrap`).
  SpatialUnwrapOptions spatial;
  /// Quality-guided: a phase derivative Q above this (rad/pixel) is a discontinuity, not fringe.
  double max_phase_derivative = 1.0;
  /// Quality-guided: a wrapped second difference above this (rad) is a depth edge; 0 = off.
  /// (Not applied to sets with phase-jump lines, which are such edges by design.)
  double max_phase_curvature = 0.3;
  /// Quality-guided: pixels this close (px along a row or column) to a cut discontinuity are left
  /// out too. They are mixed pixels (the lens blurs both surfaces into them): at a depth edge of
  /// nearly a whole fringe their phase sits between the two and either fringe order can be wrong.
  /// Those that continue one side smoothly are restored after unwrapping (max_phase_curvature > 0).
  int edge_erosion_px = 1;
  ReferenceOptions references;
  /// The calibrated rig: markers are searched along their epipolar curves in it.
  std::optional<geometry::RigCalibration> rig;
  /// Colour single shot: separates the camera's mixed channels (`fringe calibrate colour`).
  std::optional<ColourCompensation> colour;
  /// Decode the Gray codes alone, ignoring any phase-shift sets (`--method graycode`).
  bool gray_code_only = false;
  /// How a Gray code alone is decoded and labelled (graycode.h: confidence model, MRF, ρ).
  GrayCodeOptions gray;
  bool Check(std::string* why) const;
};

/// What decoding a Gray code alone found (graycode.h).
struct GrayDecodeSummary {
  bool used = false;
  GrayLabeling labeling = GrayLabeling::kM1;
  int bits = 0;
  double rho = 0;              ///< camera pixels per projector stripe the validity rule used
  bool rho_estimated = false;
  int required_bits = 0;       ///< confident bits a pixel needed to take part
  long pixels = 0, lit = 0;    ///< camera pixels; those with contrast above K_r
  long sites = 0;              ///< pixels that took part (enough confident bits)
  long labelled = 0;           ///< pixels given a stripe
  long unmatched = 0;          ///< pixels left without one (never guessed)
  long refined = 0;            ///< pixels placed between stripe edges (the rest: stripe centres)
  double confident_fraction = 0;  ///< confident bits / (bits × lit pixels)
  GrayLabelReport label;       ///< ICM iterations and energy (M1, M2)
};

/// Result for one fringe direction.
struct DirectionMaps {
  bool present = false;
  double pitch_px = 0;   ///< pitch of the finest set
  cv::Mat wrapped;       ///< CV_32F finest wrapped phase, [0, 2π)
  cv::Mat absolute;      ///< CV_32F absolute phase (NaN invalid)
  cv::Mat coordinate;    ///< CV_32F projector coordinate u^p or v^p in pixels (NaN invalid)
  cv::Mat modulation;    ///< CV_32F I'' of the finest set (DN)
  cv::Mat bias;          ///< CV_32F I' of the finest set (DN)
  std::vector<PhaseMaps> sets;  ///< maps of every phase-shift set, coarse to fine
  UnwrapMethod unwrap = UnwrapMethod::kAuto;        ///< the method used
  AbsoluteMethod absolute_method = AbsoluteMethod::kAuto;  ///< the reference used (kNone: relative)
  /// The phase is relative: each region has an unknown 2π·k (and coordinate an unknown shift).
  bool relative = false;
  cv::Mat regions;         ///< CV_32S spatial regions (−1 none), empty for temporal/gray
  int region_count = 0;
  cv::Mat unwrap_failed;   ///< CV_8U 255 where the phase was valid but was not unwrapped
  int failed_pixels = 0;
  AbsoluteReport report;   ///< references found, regions resolved, notes
  /// A Gray code alone: CV_8U confident bits per pixel (the decode-quality map) and the summary.
  cv::Mat confident_bits;
  GrayDecodeSummary gray;
};

struct DecodeResult {
  DirectionMaps vertical;    ///< vertical fringes: projector column u^p
  DirectionMaps horizontal;  ///< horizontal fringes: projector row v^p
  cv::Mat mask;              ///< CV_8U 255 = usable for triangulation
  cv::Mat texture;           ///< CV_32F I' + I'' (fringe-free image, DN)
  /// CV_32FC3 B, G, R texture I' + I'' per camera channel, when the finest set of the main
  /// direction was captured in colour (not an rgb_packed shot); empty otherwise. With
  /// DecodeOptions::colour the camera's channel mixing is undone (M⁻¹(texture − black)), which
  /// gives the surface's colour under the projector's white.
  cv::Mat colour_texture;
  cv::Mat gamma;             ///< CV_32F data modulation of the finest set
  cv::Mat quality;           ///< CV_32F per-pixel quality in [0, 1] (γ, 0 where masked)
  double valid_fraction = 0;
  double full_scale = 255;   ///< the captures' full-scale DN
};

/// Whether every fringe direction of `sequence` can be made absolute: a cue (a 1-period set or a
/// Gray code), jump lines, markers or a reference-line image. Without, a decode is relative.
bool HasAbsoluteReference(const patterns::PatternSequence& sequence);

/// Decoding again into the same `result` reuses its buffers (no reallocation at a fixed size);
/// on failure `result` holds no usable maps.
/// `frames` are the captures in sequence order (sequence.FrameCount() of them), single channel
/// 8/16-bit (colour images are converted to grey and give the colour texture; an rgb_packed set
/// may give one colour image). Without a phase-shift set, a Gray code alone gives the centre of
/// each decoded stripe as the coordinate (`wrapped`, `absolute` and `sets` stay empty).
/// Fails with kBadInput for wrong counts/sizes/types (naming the frame), kNoSignal with
/// "no fringe contrast: X% of pixels usable" when too few pixels pass the mask, kUnsupported when
/// a direction's sets cannot be unwrapped (no 1-period cue and no Gray code).
base::Status DecodeSequence(const patterns::PatternSequence& sequence,
                            const std::vector<cv::Mat>& frames, const DecodeOptions& options,
                            DecodeResult* result);

}  // namespace fringe::decode
