#pragma once
// A pattern design: the few choices a user makes (how fringe orders are resolved, steps, periods,
// directions) from which the full PatternSequence for a projector follows. The studio's pattern
// panel edits one, `fringe scan --pattern DESIGN` takes its text form, and both build the same
// sequence through MakeSequence(), so a studio scan can be reproduced from the command line.
//
// Text form: "KIND:steps=N:periods=P:dirs=D", fields after KIND optional and in any order, e.g.
//   "cue"                              fringes + a 1-period cue, 3 steps, 16 periods, vertical
//   "gray:steps=4:periods=32:dirs=vh"  fringes + Gray code, both directions
//   "markers"                          3 images: fringes with embedded markers (ReferenceMarkers)
//   "graycode:dirs=vh"                 Gray code alone, columns and rows (2 × 2 × 10 images at 1024×768)
// A JSON object with the same keys is accepted too: {"kind":"gray","steps":4,"periods":32,"dirs":"vh"}.
//
//   auto d = PatternDesign::Parse("three:steps=4:periods=25");
//   PatternSequence seq = d->MakeSequence(1024, 768);

#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/patterns/sequence.h"

namespace fringe::patterns {

/// How the fringe order of the fine set is found.
enum class UnwrapCue {
  kOnePeriod,       ///< "cue": a second N-step set with one period across the projector
  kThreeFrequency,  ///< "three": three sets, 1, ~sqrt(P) and P periods (hierarchical unwrapping)
  kGrayCode,        ///< "gray": Gray code at half-period resolution, with inverses
  // One fringe set, unwrapped spatially (phase_shifting.md §2–3):
  kMarkers,         ///< "markers": a grid of crosshair markers in the fringes (needs the calibration)
  kPhaseJump,       ///< "jump": the fringes jump 30° at three reference lines
  kLines,           ///< "lines": one more image with three reference lines (the centerline and two)
  kSingle,          ///< "single": the fringes alone; relative, unless --absolute none is accepted
  /// "graycode": no fringes, a Gray code of 1-pixel stripes with inverses per direction, decoded
  /// alone (graycode_mrf.md: per-pixel confidence and the MRF; `steps` and `periods` unused)
  kGrayOnly,
};

/// One row of the table the studio's combo box and the CLI's --help are built from.
struct UnwrapCueInfo {
  UnwrapCue cue;
  const char* name;   ///< the name in the text form, project files and settings
  const char* label;  ///< what the studio shows
  const char* help;   ///< tooltip / --help text
};
const std::vector<UnwrapCueInfo>& UnwrapCues();
const char* UnwrapCueName(UnwrapCue c);

/// Reference lines for a set of `pitch` on `extent` px: the centre and one on each side
/// (n + 1/3) periods away, n ≈ a fifth of the periods, so their fringe phases differ by 2π/3.
std::vector<double> ReferenceLinePositions(int extent, double pitch);
/// 20 crosshairs on a 5 × 4 grid over the projector, each column 4.5 % of the height lower than
/// the one before so that no two share an epipolar band.
std::vector<Marker> ReferenceMarkers(int width, int height);

struct PatternDesign {
  UnwrapCue cue = UnwrapCue::kOnePeriod;
  int steps = 3;      ///< phase steps per fringe set, in [3, 12]
  int periods = 16;   ///< fringe periods across the projector (pitch = extent / periods), in [2, 128]
  bool vertical = true;     ///< vertical fringes (encode the projector column)
  bool horizontal = false;  ///< horizontal fringes (encode the projector row)

  bool Check(std::string* why) const;
  /// The sequence for a projector of `width` x `height`, frames named frame_NNN.png.
  /// Throws InternalError when Check() fails (callers check first).
  PatternSequence MakeSequence(int width, int height) const;
  /// "gray:steps=4:periods=32:dirs=vh" (every field written).
  std::string ToString() const;
  std::string ToJson() const;
  /// Parses the text form or a JSON object; errors name the field ("periods: must be in [2, 128]").
  static base::StatusOr<PatternDesign> Parse(const std::string& text);
  /// A one-line description of the text form for --help.
  static std::string Syntax();
  bool operator==(const PatternDesign& o) const {
    return cue == o.cue && steps == o.steps && periods == o.periods && vertical == o.vertical &&
           horizontal == o.horizontal;
  }
};

}  // namespace fringe::patterns
