#pragma once
// Absolute phase from one fringe set (phase_shifting.md §3): spatial unwrapping leaves each
// region of the map known up to 2π·k of its own; a reference whose projector coordinate is known
// fixes k. Every reference gives votes (camera pixel, the pattern phase it must have, the relative
// phase it has): k = round((P_reference − P_relative)/2π), and each region takes the k most of
// its votes agree on.
//
//   lines       reference-line image (the source's centerline, or several lines): a pixel is on a
//               line where the line frame L, normalised to the fringes' range,
//               r = (L − (I' − I''))/(2I''), exceeds 0.5 and is largest across the line (along
//               the phase gradient); the line is named by the wrapped phase there (lines differ
//               in phase by construction, see sequence.h).
//   phase jumps the fringes jump by jump_rad (30°) at known u: along the phase gradient, a pixel
//               whose two-pixel phase difference exceeds the local slope by jump_rad (±40 %) while
//               both sides are smooth is on a jump line; the phase just before the jump names the
//               line. The jumps are removed from the absolute phase afterwards (pixels whose phase
//               falls inside a jump straddle it and are dropped).
//   markers     δI markers lower γ but not the phase. For each marker the epipolar curve of its
//               projector centre is followed through the camera model (curved under distortion)
//               from `depth_min_mm` to `depth_max_mm` (projector depth, half-pixel steps); at each
//               point the marker's footprint is projected at that depth and scored by the γ dip
//               1 − mean γ(footprint)/mean γ(ring around it); only points whose wrapped phase
//               matches the marker's are candidates. The best candidate is the marker if its dip
//               is ≥ `marker_min_dip` and ≥ `marker_min_ratio` × the best elsewhere on the curve.
//   cue         a temporally (or Gray-code) unwrapped map of the same set: every pixel votes.
//
//   AbsoluteReport report;
//   Status s = ResolveRegionTurns(relative, regions, votes, options, &report, &absolute);

#include <opencv2/core.hpp>

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/calibration_io.h"
#include "core/patterns/sequence.h"

namespace fringe::decode {

/// How the fringe order of the finest set is found (`--unwrap`).
enum class UnwrapMethod { kAuto, kTemporal, kGrayCode, kQualityGuided, kRaster };
/// Where the absolute offset of a spatially unwrapped map comes from (`--absolute`).
enum class AbsoluteMethod { kAuto, kCue, kMarkers, kCenterline, kPhaseJump, kNone };

const char* UnwrapMethodName(UnwrapMethod m);      ///< auto, temporal, gray, quality, raster
const char* AbsoluteMethodName(AbsoluteMethod m);  ///< auto, cue, markers, centerline, phase-jump, none
/// Parses a name above; false for anything else.
bool ParseUnwrapMethod(const std::string& name, UnwrapMethod* out);
bool ParseAbsoluteMethod(const std::string& name, AbsoluteMethod* out);
/// "auto|temporal|gray|quality|raster" and "auto|cue|markers|centerline|phase-jump|none".
std::string UnwrapMethodNames();
std::string AbsoluteMethodNames();

struct ReferenceOptions {
  double line_tolerance_rad = 0.3;  ///< |phase at a found line − the line's phase| accepted
  int min_line_votes = 20;          ///< line/jump pixels a region needs to take an offset from them
  double min_vote_share = 0.7;      ///< share of a region's votes the chosen k must have
  double marker_min_dip = 0.12;     ///< γ dip a marker must show
  double marker_min_ratio = 1.5;    ///< best dip / best dip elsewhere on the epipolar curve
  double depth_min_mm = 150;        ///< epipolar search range (projector depth)
  double depth_max_mm = 3000;
  cv::Rect search_window;           ///< camera pixels searched for references (empty = all)
  bool Check(std::string* why) const;
};

/// One reference found (or, for markers, looked for).
struct ReferenceHit {
  std::string what;         ///< "marker 3 (cross at projector 620, 275)", "line 1 (u = 511.5)"
  bool found = false;
  cv::Point2f pixel{-1, -1};  ///< camera pixel (markers; a line's first pixel)
  int pixels = 0;           ///< line/jump pixels found (markers: 1)
  double score = 0;         ///< markers: the γ dip
  std::string why;          ///< when not found: what was searched
};

struct RegionTurns {
  int pixels = 0;
  int votes = 0;      ///< votes in the region
  int agreeing = 0;   ///< votes for the chosen k
  int turns = 0;      ///< k added (2π·k)
  bool resolved = false;
};

struct AbsoluteReport {
  AbsoluteMethod method = AbsoluteMethod::kNone;
  std::vector<ReferenceHit> references;
  std::vector<RegionTurns> regions;  ///< per region of the spatial unwrapping
  int resolved_regions = 0;
  long unresolved_pixels = 0;  ///< unwrapped pixels in regions no reference reached
  std::vector<std::string> notes;  ///< warnings worth printing (markers not found, …)
};

/// A vote: at `pixel` the pattern phase must be `reference` where the relative map says `relative`.
struct TurnVote {
  cv::Point pixel;
  double reference = 0;
  double relative = 0;
};

/// Votes from a reference-line frame (`lines` group of `fine`'s direction).
void LineVotes(const cv::Mat& lines_frame, const cv::Mat& bias, const cv::Mat& modulation,
               const cv::Mat& wrapped, const cv::Mat& relative, const cv::Mat& valid,
               const patterns::PatternGroup& lines, const patterns::PatternGroup& fine,
               const ReferenceOptions& options, std::vector<TurnVote>* votes, AbsoluteReport* report);

/// Votes from the phase-jump lines of `fine` (its jump_positions_px).
void PhaseJumpVotes(const cv::Mat& wrapped, const cv::Mat& relative, const cv::Mat& valid,
                    const patterns::PatternGroup& fine, const ReferenceOptions& options,
                    std::vector<TurnVote>* votes, AbsoluteReport* report);

/// Votes from the markers of `fine`, each searched along its epipolar curve in `rig`.
/// `gamma` is the set's data modulation. Fails (kNoSignal) when no marker is found, naming what
/// was searched.
base::Status MarkerVotes(const cv::Mat& gamma, const cv::Mat& wrapped, const cv::Mat& relative,
                         const cv::Mat& valid, const patterns::PatternGroup& fine,
                         const geometry::RigCalibration& rig, const ReferenceOptions& options,
                         std::vector<TurnVote>* votes, AbsoluteReport* report);

/// Votes from an absolute map of the same set (every pixel finite in both).
void CueVotes(const cv::Mat& absolute, const cv::Mat& relative, std::vector<TurnVote>* votes);

/// Each region of `regions` (CV_32S, −1 = none; `region_count` regions) takes the k its votes
/// agree on; `pattern_phase` = relative + 2πk there, NaN in unresolved regions. kNoSignal when no
/// region could be resolved. `min_votes`: votes a region needs.
base::Status ResolveRegionTurns(const cv::Mat& relative, const cv::Mat& regions, int region_count,
                                const std::vector<TurnVote>& votes, int min_votes, double min_share,
                                AbsoluteReport* report, cv::Mat* pattern_phase);

/// No turn (CutTurnLabels' output outside its area).
constexpr int kNoTurn = std::numeric_limits<int>::min();

/// Seeded segmentation of an area into parts of one turn each: every vote in `area` (CV_8U)
/// names a turn k = round((reference − relative)/2π) and imposes it on the pixels the graph
/// connects to it inside the square of `seed_radius` around it (where seeds of different turns
/// meet, neither is imposed). The other pixels take the turns that minimise the sum, over
/// 4-neighbour pairs of different turns, of exp(−(c/c0)²), c the larger `cost` of the two and c0
/// twice its median over the area (Potts; pairs whose relative phases differ by more than π are
/// not linked). The parts meet along the cheapest closed line between seeds of different turns:
/// through high cost where there is some, straight across where there is none. Minimised by
/// α-expansion (Boykov, Veksler & Zabih 2001) with OpenCV's max-flow, coarse to fine (the
/// pixels of 8×8 blocks joined by links ≥ 0.5 first, then a band of 8 px around where the turns
/// meet, pixel by pixel). `turns`: CV_32S, kNoTurn outside the area (or where relative is NaN);
/// `labels` (optional): the number of distinct turns voted.
void CutTurnLabels(const cv::Mat& relative, const cv::Mat& area, const cv::Mat& cost,
                   const std::vector<TurnVote>& votes, int seed_radius, cv::Mat* turns, int* labels = nullptr);

/// After ResolveRegionTurns with markers: a region whose markers disagree holds an edge the
/// flood crossed unseen (a depth step of nearly whole fringes). It is cut into parts of one turn
/// each (CutTurnLabels with the cost Q + 2·PhaseCurvature + 6·LogModulationStep and 24-pixel
/// seeds), its pixels written into `pattern_phase` except those within `edge_erosion_px` of where
/// two turns meet (mixed pixels of the edge), its report entry marked resolved with a note, and
/// `resolved` set to Ok when anything was filled.
void ReseedSplitRegions(const cv::Mat& wrapped, const cv::Mat& modulation, const cv::Mat& relative,
                        const cv::Mat& regions, const std::vector<TurnVote>& votes, int edge_erosion_px,
                        AbsoluteReport* report, cv::Mat* pattern_phase, base::Status* resolved);

/// Absolute phase 2πu/pitch from the pattern phase of a set with jump lines. A pixel whose phase
/// lies inside a jump straddles its line (the lens and the projector's pixels blend the two
/// sides): its phase is taken from its neighbours across the line, linearly, where a pixel on
/// each side lies within 4 px along the row or the column and the phase between them grows by at
/// most `max_derivative` rad per pixel (a smooth surface); otherwise it is NaN. `modulation`
/// (optional, the set's I'') is taken from the same neighbours there: the blend of the two sides'
/// phasors lowers it.
void RemovePhaseJumps(const patterns::PatternGroup& fine, cv::Mat* phase, double max_derivative = 1.0,
                      cv::Mat* modulation = nullptr);

}  // namespace fringe::decode
