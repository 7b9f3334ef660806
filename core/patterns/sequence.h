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
//   auto seq = PatternSequence::MultiFrequency(1024, 768, Direction::kVertical, {64, 1024}, 3);
//   cv::Mat img = seq.Render(0, 8);   // what the projector shows for frame 0

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/base/status.h"

namespace fringe::patterns {

enum class Direction {
  kVertical,    ///< vertical fringes (vary along columns): encode the projector column u
  kHorizontal,  ///< horizontal fringes: encode the projector row v
};
enum class GroupType { kPhaseShift, kGrayCode, kWhite, kBlack, kFlat };

const char* DirectionName(Direction d);
const char* GroupTypeName(GroupType t);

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
  double level = 0.5;       ///< flat: the uniform drive level 0..1 (gamma ramps)
  std::vector<std::string> files;  ///< capture file of each frame, relative to sequence.json

  int FrameCount() const;
  double Shift(int k) const;  ///< δ_k
  /// Projector intensity (0..1, before offset/amplitude for fringes) of frame k at coordinate u.
  double Evaluate(int k, double u, double offset, double amplitude) const;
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
