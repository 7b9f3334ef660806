#pragma once
// Projected pattern sets and the PatternSequence that records exactly what was projected, in order.
//
// Fringe model (phase_shifting.md §1): frame k of an N-step set shows
//   I_k(u) = offset + amplitude · cos(φ(u) + δ_k),  φ(u) = 2π u / pitch,
//   δ_k = 2π (k − (N−1)/2) / N   (N = 3: −2π/3, 0, +2π/3, the source's α = 2π/3)
// in units of the projector's full scale; u is the projector pixel coordinate across the fringes
// (column for vertical fringes, row for horizontal ones), pixel centres at integers.
// Gray-code sets encode stripe index floor(u / stripe_px) in reflected binary, most significant
// bit first, each bit followed by its inverse when `inverse` is set.
//
// References for absolute phase from one fringe set (phase_shifting.md §3), described in
// sequence.json so that a decoder knows what to look for:
//   phase jumps  a phase-shift set with `jump_positions_px` [u_0 < u_1 < …] shows
//                φ(u) = 2πu/pitch + jump_rad · #{j : u ≥ u_j}   (jump_rad default 30° = π/6);
//                the decoded absolute phase is 2πu/pitch again (the jumps removed).
//   markers      a phase-shift set with `markers` [{"u", "v", "shape"}]: inside a marker's
//                footprint the fringe is I = (offset + δ) + (amplitude − δ)·cos(…), δ =
//                `marker_delta`: the maximum is unchanged (the texture I' + I'' hides the marker),
//                the data modulation γ drops. Shapes (projector pixels, centred on (u, v)):
//                "short" 1 × 20, "long" 5 × 60, "cross" two 3 × 21 bars.
//   lines        a "lines" set: one frame, black with `width_px` wide white lines at
//                `positions_px` across the fringe direction (one line at the centre: the
//                source's centerline image).
// Each jump line and each reference line is recognised by the fringe phase at it, so their
// positions must differ in phase modulo 2π (Check() asks for 0.3 rad); markers are told apart
// by the calibrated rig (the epipolar curve through each).
//
//   auto seq = PatternSequence::MultiFrequency(1024, 768, Direction::kVertical, {64, 1024}, 3);
//   cv::Mat img = seq.Render(0, 8);   // what the projector shows for frame 0

#include <opencv2/core.hpp>

#include <cmath>

#include <string>
#include <vector>

#include "core/base/status.h"

namespace fringe::patterns {

enum class Direction {
  kVertical,    ///< vertical fringes (vary along columns): encode the projector column u
  kHorizontal,  ///< horizontal fringes: encode the projector row v
};
enum class GroupType { kPhaseShift, kGrayCode, kWhite, kBlack, kFlat, kLines };
enum class MarkerShape { kShort, kLong, kCross };

const char* DirectionName(Direction d);
const char* GroupTypeName(GroupType t);
const char* MarkerShapeName(MarkerShape s);  ///< "short", "long", "cross"

/// A marker embedded in a phase-shift set (see above).
struct Marker {
  double u = 0, v = 0;  ///< centre, projector pixels
  MarkerShape shape = MarkerShape::kCross;
  /// Whether projector pixel (pu, pv) lies inside the footprint.
  bool Contains(double pu, double pv) const;
  /// Half extents of the footprint (projector pixels) along u and v.
  double HalfWidth() const;
  double HalfHeight() const;
};

/// One set of frames decoded together (e.g. the three frames of a 3-step set).
struct PatternGroup {
  GroupType type = GroupType::kPhaseShift;
  Direction direction = Direction::kVertical;
  double pitch_px = 64;  ///< phase shift: fringe period in projector pixels (> 2)
  int steps = 3;         ///< phase shift: number of frames N (≥ 3)
  std::vector<double> shifts_rad;  ///< phase shift: δ_k; empty = the uniform default above
  double stripe_px = 32;  ///< Gray code: width of one code stripe in projector pixels
  int bits = 5;           ///< Gray code: number of bits (frames without inverses)
  bool inverse = true;    ///< Gray code: each bit followed by its inverse
  bool rgb_packed = false;  ///< phase shift with 3 steps packed into R, G, B of one image
  /// rgb_packed with three grey captures (a mono camera, the projector showing its channels in
  /// turn): which projector channel each capture holds, in capture order ("rgb", "gbr", …).
  std::string channel_order = "rgb";
  double level = 0.5;       ///< flat: the uniform drive level 0..1 (gamma ramps)
  /// flat: the projector channel lit, "rgb" (white, default), "r", "g" or "b" (colour calibration)
  std::string channel = "rgb";
  std::vector<double> jump_positions_px;  ///< phase shift: phase-jump lines u_j (ascending)
  double jump_rad = M_PI / 6;             ///< phase shift: the jump at each line (30°)
  std::vector<Marker> markers;            ///< phase shift: embedded markers
  double marker_delta = 0.15;             ///< phase shift: δ of the markers, fraction of full scale
  /// phase shift, visibility-modulated (phase_shifting.md §9): > 0 modulates the fringe visibility
  /// along the other projector axis w as a triangle wave of this period (projector pixels):
  /// I_k = [I' + δI(w)] + [I'' − δI(w)] cos(φ + δ_k), δI(w) = visibility_depth · I'' · tri(w / T_v),
  /// tri rising 0 → 1 → 0 over a period, so the maximum I' + I'' stays constant and the data
  /// modulation γ = (I'' − δI)/(I' + δI) names w within half a period.
  double visibility_period_px = 0;
  double visibility_depth = 0.5;  ///< δI at the triangle's peak, fraction of I'' (0, 0.95]
  std::vector<double> positions_px;       ///< lines: line centres across the fringe direction
  double width_px = 2;                    ///< lines: line width in projector pixels
  std::vector<std::string> files;  ///< capture file of each frame, relative to sequence.json

  int FrameCount() const;
  double Shift(int k) const;  ///< δ_k
  /// The projector's (R, G, B) drive levels (0..1) of frame k of this set, before the sequence's
  /// pre-compensation: an rgb_packed set shows all three steps at once (k ignored), a flat frame
  /// its channel, every other frame grey.
  cv::Vec3d EvaluateRgb(int k, double u, double offset, double amplitude, double w = 0) const;
  /// Projector intensity (0..1) of frame k at coordinate u across the fringes (u for vertical
  /// sets, v for horizontal ones); `w` is the other coordinate (only markers depend on it).
  double Evaluate(int k, double u, double offset, double amplitude, double w = 0) const;
  /// The fringe phase the set shows at u: 2πu/pitch plus the jumps at and before u.
  double PatternPhase(double u) const;
  /// Frames of this set vary along one projector axis only (no markers).
  bool OneDimensional() const { return markers.empty() && !VisibilityModulated(); }
  bool VisibilityModulated() const { return type == GroupType::kPhaseShift && visibility_period_px > 0; }
  /// δI / I'' at w (0 without modulation): visibility_depth · tri(w / T_v).
  double VisibilityDip(double w) const;
  /// Whether the set carries an absolute-phase reference (jump lines or markers).
  bool HasJumps() const { return !jump_positions_px.empty(); }
  bool HasMarkers() const { return !markers.empty(); }
  bool Check(int projector_extent, std::string* why) const;
};

/// Reference to frame `index` within group `group` of a sequence.
struct FrameRef {
  int group = 0;
  int index = 0;
};

class PatternSequence {
 public:
  int projector_width = 1024;
  int projector_height = 768;
  double offset = 0.5;     ///< mean level, fraction of full scale
  double amplitude = 0.5;  ///< fringe amplitude, fraction of full scale (offset ± amplitude in [0,1])
  /// Gamma pre-compensation (calib/gamma.h): the drive level for N evenly spaced wanted output
  /// levels over [0, 1], applied to every frame's value (linear interpolation). Empty = none.
  std::vector<double> precompensation;
  std::vector<PatternGroup> groups;

  /// A pattern value (0..1) after the pre-compensation LUT, if any.
  double Precompensate(double value) const;

  /// N-step sets at the given pitches (e.g. {64, 1024}: 16 periods + a 1-period cue on 1024 px).
  static PatternSequence MultiFrequency(int width, int height, Direction direction,
                                        const std::vector<double>& pitches_px, int steps);
  /// Appends the sets of `MultiFrequency` for another direction (eight-image style scans).
  void AddMultiFrequency(Direction direction, const std::vector<double>& pitches_px, int steps);
  /// Appends one N-step set.
  void AddPhaseShift(Direction direction, double pitch_px, int steps);
  /// Appends a Gray code that resolves the fringe order of `pitch_px` fringes at half-period
  /// resolution (stripe = pitch/2), enough bits to cover the projector, with inverses.
  void AddGrayCodeForPitch(Direction direction, double pitch_px);
  /// Appends `n` flat frames at drive levels 0, 1/(n−1), …, 1 (a ramp for gamma calibration).
  void AddRamp(int n);
  /// Appends a plain Gray code with `stripe_px`-wide stripes.
  void AddGrayCode(Direction direction, double stripe_px, bool inverse);

  int FrameCount() const;
  FrameRef Frame(int frame_index) const;  ///< throws InternalError when out of range
  int Extent(Direction d) const { return d == Direction::kVertical ? projector_width : projector_height; }

  /// Value (0..1) that the projector shows at continuous projector pixel (u, v) for a frame.
  /// For fringes this is the band-limited continuous pattern (the sinusoid itself), which is what
  /// a projector with a smooth optical response shows; Gray code is nearest-pixel.
  double Evaluate(int frame_index, double u, double v) const;
  /// The frame as an image: CV_8UC1 (bit_depth 8) or CV_16UC1 (bit_depth 16), rounded.
  cv::Mat Render(int frame_index, int bit_depth = 8) const;
  /// The three steps of an rgb_packed group as one CV_8UC3 image (R = I1, G = I2, B = I3; OpenCV
  /// stores it as BGR).
  cv::Mat RenderRgbPacked(int group_index) const;

  bool Check(std::string* why) const;

  std::string ToJson() const;
  /// Parses sequence.json text; errors name the field ("groups[1].steps: must be ≥ 3").
  static base::StatusOr<PatternSequence> FromJson(const std::string& text);
  static base::StatusOr<PatternSequence> Load(const std::string& path);
  base::Status Save(const std::string& path) const;

  /// Fills in files as "<prefix>NNN.png" for every frame in order.
  void NameFiles(const std::string& prefix = "frame_", const std::string& ext = ".png");
};

}  // namespace fringe::patterns
