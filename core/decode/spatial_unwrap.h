#pragma once
// Spatial unwrapping of one wrapped phase map (phase_shifting.md §2): no second fringe set, so
// the result is relative — each connected region is known up to one 2π·k of its own.
//
// Quality-guided flood fill (the source's method, ch. 5):
//   quality  Q = sqrt(Δu² + Δv²), Δu (Δv) the larger |wrapped difference| to the left/right
//            (upper/lower) valid neighbour; high Q = low quality. Only valid neighbours count, so
//            a pixel beside a shadow is judged by the side it has. Q ∈ [0, π√2].
//   queue    `bins` buckets over [0, π√2] (default 256: a bucket is 0.017 rad wide, below the
//            noise of any usable phase map, so the order within a bucket does not matter);
//            each bucket is a stack, the lowest non-empty bucket is served next.
//   start    per region, `reference` when it lies in the region, else the region's
//            best-quality pixel (ties: the one nearest the image centre). Its wrapped phase is
//            its unwrapped phase.
//   step     φ_nb = ψ_nb + 2π·round((φ_cur − ψ_nb)/2π) for each 4-neighbour not yet unwrapped.
// Pixels at steps and outlines have high Q and are reached last, so an error there stays there.
//
// Raster (scan-line, the baseline): the start pixel's column is unwrapped top and bottom from
// it, then every row left and right from that column, each pixel from the previous valid one on
// its path. Invalid pixels are skipped, not stopped at — which is what carries an error across
// a step or a shadow into the rest of the row.
//
// Regions are the 4-connected components of the valid pixels (finite phase, mask ≠ 0), each
// unwrapped from its own start, so each has its own unknown 2π·k. Regions smaller than
// `min_region_pixels` are not unwrapped. The chosen region is the one holding `reference`, else
// the largest; with `all_regions` false only it is unwrapped (one reference point can fix the
// offset of one region only). Raster has one path through every valid pixel whatever the
// regions; it ignores `all_regions` but not `min_region_pixels`.
//
//   SpatialUnwrapResult r;
//   Status s = UnwrapSpatial(wrapped, mask, {}, &r);   // r.unwrapped: relative phase

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/base/status.h"

namespace fringe::decode {

enum class SpatialMethod { kQualityGuided, kRaster };
const char* SpatialMethodName(SpatialMethod m);  ///< "quality", "raster"

struct SpatialUnwrapOptions {
  SpatialMethod method = SpatialMethod::kQualityGuided;
  int bins = 256;                ///< quality buckets (quality-guided), [1, 65536]
  int min_region_pixels = 64;    ///< smaller regions stay NaN (and count as failed)
  cv::Point reference{-1, -1};   ///< start pixel; (−1, −1): each region's best pixel
  bool all_regions = true;       ///< unwrap every region (else only the chosen one)
  bool Check(std::string* why) const;
};

struct UnwrapRegion {
  int pixels = 0;
  cv::Point start{-1, -1};  ///< where unwrapping started (its wrapped phase kept)
  bool unwrapped = false;   ///< false: too small, or not chosen
};

struct SpatialUnwrapResult {
  cv::Mat unwrapped;  ///< CV_32F relative phase, NaN where not unwrapped
  cv::Mat quality;    ///< CV_32F Q (high = bad), NaN where invalid
  cv::Mat regions;    ///< CV_32S index into `region_list`, −1 where invalid
  cv::Mat failed;     ///< CV_8U 255 where the phase was valid but got no unwrapped value
  std::vector<UnwrapRegion> region_list;  ///< largest first
  int chosen = -1;                        ///< the region holding `reference`, else the largest (0)
  int failed_pixels = 0;
  int unwrapped_pixels = 0;
};

/// The phase-derivative quality map (see above); invalid pixels are NaN.
cv::Mat PhaseDerivativeQuality(const cv::Mat& wrapped, const cv::Mat& valid);

/// The larger |wrapped second difference| along x and y (0 where a neighbour is missing, NaN
/// outside `valid`): near zero on any smooth surface, the jump itself at a depth edge.
cv::Mat PhaseCurvature(const cv::Mat& wrapped, const cv::Mat& valid);

/// The largest |ln I''(p) − ln I''(q)| over the valid 4-neighbours q (0 alone, NaN outside
/// `valid`): where the modulation steps, as it does from one surface to another.
cv::Mat LogModulationStep(const cv::Mat& modulation, const cv::Mat& valid);

/// `wrapped`: CV_32F (NaN = invalid); `mask`: empty or CV_8U of the same size (0 = invalid).
/// kBadInput names what is wrong with the inputs or options. kNoSignal: no valid pixel, a
/// reference pixel without valid phase, or (unless all_regions) a chosen region smaller than
/// min_region_pixels.
base::Status UnwrapSpatial(const cv::Mat& wrapped, const cv::Mat& mask, const SpatialUnwrapOptions& options,
                           SpatialUnwrapResult* out);

/// How a relative phase agrees with a reference phase (the temporal decode, the truth) up to one
/// whole number of turns per region.
struct TurnAgreement {
  int compared = 0;   ///< pixels finite in both (and in `where`)
  int agreeing = 0;   ///< of those, within half a turn of reference − offset of their region
  double worst_agreeing_rad = 0;  ///< largest |error| among the agreeing pixels
  double Fraction() const { return compared ? double(agreeing) / compared : 0; }
};

/// Per region of `regions` (CV_32S labels ≥ 0, or empty for one region), the offset is the median
/// of reference − relative rounded to whole turns. `where`: empty or CV_8U (0 = skip).
TurnAgreement CompareUpToTurns(const cv::Mat& relative, const cv::Mat& reference, const cv::Mat& regions,
                               const cv::Mat& where);

}  // namespace fringe::decode
