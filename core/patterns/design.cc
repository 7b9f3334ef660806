#include "core/patterns/design.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/base/check.h"

namespace fringe::patterns {
using base::Status;

const std::vector<UnwrapCueInfo>& UnwrapCues() {
  static const std::vector<UnwrapCueInfo> table = {
      {UnwrapCue::kOnePeriod, "cue", "Fringes + 1-period cue",
       "two N-step sets: the fringes and one period across the projector, which gives each fringe its order"},
      {UnwrapCue::kThreeFrequency, "three", "Three frequencies",
       "three N-step sets (1, about sqrt(periods) and periods periods): hierarchical unwrapping, robust for "
       "many periods"},
      {UnwrapCue::kGrayCode, "gray", "Fringes + Gray code",
       "the fringes plus a Gray code with inverses at half-period stripes: fringe orders from binary patterns"},
      {UnwrapCue::kMarkers, "markers", "3 images: embedded markers",
       "one N-step set with crosshair markers of lowered modulation; unwrapped spatially, each region made "
       "absolute by the markers found along their epipolar curves (needs the calibration)"},
      {UnwrapCue::kPhaseJump, "jump", "3 images: 30° phase-jump lines",
       "one N-step set whose phase jumps by 30 degrees at three reference lines; unwrapped spatially, each "
       "region made absolute by the lines detected in it"},
      {UnwrapCue::kLines, "lines", "Fringes + reference-line image",
       "one N-step set and an image with three reference lines (the centre line and two more); unwrapped "
       "spatially, each region made absolute by the lines in it"},
      {UnwrapCue::kSingle, "single", "Fringes alone (relative)",
       "one N-step set, unwrapped spatially: the shape is known up to a whole number of fringes per region, "
       "so scans need --absolute none (for moving objects, or a reference added later)"},
      {UnwrapCue::kGrayOnly, "graycode", "Gray code alone",
       "no fringes: a Gray code of 1-pixel stripes with inverses (2 x 10 images per direction at 1024 px), each "
       "pixel decoded with a confidence per bit and the uncertain bits filled by the MRF (Tardif & Roy); robust "
       "to low contrast and to camera pixels that see several projector pixels"},
  };
  return table;
}

const char* UnwrapCueName(UnwrapCue c) {
  for (const auto& i : UnwrapCues())
    if (i.cue == c) return i.name;
  return "?";
}

std::vector<double> ReferenceLinePositions(int extent, double pitch) {
  const double centre = 0.5 * (extent - 1);
  const double n = std::max(1.0, std::round(0.2 * extent / pitch));
  const double side = (n + 1.0 / 3.0) * pitch;
  std::vector<double> out;
  if (centre - side > 1) out.push_back(centre - side);
  out.push_back(centre);
  if (centre + side < extent - 2) out.push_back(centre + side);
  return out;
}

std::vector<Marker> ReferenceMarkers(int width, int height) {
  std::vector<Marker> out;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 4; ++j) {
      Marker m;
      m.u = std::round(width * (0.15 + 0.175 * i));
      m.v = std::round(height * (0.1 + 0.22 * j + 0.045 * i));
      m.shape = MarkerShape::kCross;
      out.push_back(m);
    }
  }
  return out;
}

bool PatternDesign::Check(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (steps < 3 || steps > 12) return fail("steps: must be in [3, 12]");
  if (periods < 2 || periods > 128) return fail("periods: must be in [2, 128]");
  if (!vertical && !horizontal) return fail("dirs: at least one of v (vertical) and h (horizontal)");
  return true;
}

PatternSequence PatternDesign::MakeSequence(int width, int height) const {
  std::string why;
  FRINGE_CHECK_MSG(Check(&why), why);
  PatternSequence s;
  s.projector_width = width;
  s.projector_height = height;
  std::vector<Direction> dirs;
  if (vertical) dirs.push_back(Direction::kVertical);
  if (horizontal) dirs.push_back(Direction::kHorizontal);
  for (auto d : dirs) {
    const double extent = s.Extent(d);
    switch (cue) {
      case UnwrapCue::kGrayCode:
        s.AddPhaseShift(d, extent / periods, steps);
        s.AddGrayCodeForPitch(d, extent / periods);
        break;
      case UnwrapCue::kThreeFrequency: {
        const double mid = std::max(2.0, std::round(std::sqrt(static_cast<double>(periods))));
        s.AddMultiFrequency(d, {extent, extent / mid, extent / periods}, steps);
        break;
      }
      case UnwrapCue::kOnePeriod: s.AddMultiFrequency(d, {extent / periods, extent}, steps); break;
      case UnwrapCue::kSingle: s.AddPhaseShift(d, extent / periods, steps); break;
      case UnwrapCue::kMarkers:
        s.AddPhaseShift(d, extent / periods, steps);
        s.groups.back().markers = ReferenceMarkers(width, height);
        break;
      case UnwrapCue::kPhaseJump:
        s.AddPhaseShift(d, extent / periods, steps);
        s.groups.back().jump_positions_px = ReferenceLinePositions(static_cast<int>(extent), extent / periods);
        break;
      case UnwrapCue::kGrayOnly: s.AddGrayCode(d, 1, true); break;
      case UnwrapCue::kLines: {
        s.AddPhaseShift(d, extent / periods, steps);
        PatternGroup lines;
        lines.type = GroupType::kLines;
        lines.direction = d;
        lines.positions_px = ReferenceLinePositions(static_cast<int>(extent), extent / periods);
        s.groups.push_back(lines);
        break;
      }
    }
  }
  s.NameFiles();
  return s;
}

std::string PatternDesign::ToString() const {
  std::string dirs = std::string(vertical ? "v" : "") + (horizontal ? "h" : "");
  return std::string(UnwrapCueName(cue)) + ":steps=" + std::to_string(steps) + ":periods=" +
         std::to_string(periods) + ":dirs=" + dirs;
}

std::string PatternDesign::ToJson() const {
  nlohmann::json j = {{"kind", UnwrapCueName(cue)},
                      {"steps", steps},
                      {"periods", periods},
                      {"dirs", std::string(vertical ? "v" : "") + (horizontal ? "h" : "")}};
  return j.dump();
}

std::string PatternDesign::Syntax() {
  std::string kinds;
  for (const auto& i : UnwrapCues()) kinds += std::string(kinds.empty() ? "" : "|") + i.name;
  return kinds + "[:steps=N][:periods=P][:dirs=v|h|vh], e.g. gray:steps=4:periods=32:dirs=v";
}

namespace {

Status SetField(PatternDesign* d, const std::string& key, const std::string& value) {
  auto integer = [&](int* out) {
    size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != value.size()) return Status::BadInput(key + ": '" + value + "' is not an integer");
    *out = v;
    return Status::Ok();
  };
  if (key == "kind") {
    for (const auto& i : UnwrapCues())
      if (value == i.name) {
        d->cue = i.cue;
        return Status::Ok();
      }
    return Status::BadInput("kind: unknown '" + value + "' (" + PatternDesign::Syntax() + ")");
  }
  if (key == "steps") return integer(&d->steps);
  if (key == "periods") return integer(&d->periods);
  if (key == "dirs") {
    if (value.empty() || value.find_first_not_of("vh") != std::string::npos)
      return Status::BadInput("dirs: '" + value + "' (use v, h or vh)");
    d->vertical = value.find('v') != std::string::npos;
    d->horizontal = value.find('h') != std::string::npos;
    return Status::Ok();
  }
  return Status::BadInput("unknown field '" + key + "' (" + PatternDesign::Syntax() + ")");
}

}  // namespace

base::StatusOr<PatternDesign> PatternDesign::Parse(const std::string& text) {
  PatternDesign d;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return Status::BadInput("pattern design: empty (" + Syntax() + ")");
  if (text[first] == '{') {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      return Status::BadInput(std::string("pattern design: not valid JSON: ") + e.what());
    }
    if (!j.is_object()) return Status::BadInput("pattern design: JSON must be an object");
    for (const auto& [key, v] : j.items()) {
      std::string value;
      if (v.is_string()) value = v.get<std::string>();
      else if (v.is_number_integer()) value = std::to_string(v.get<long long>());
      else return Status::BadInput("pattern design: " + key + ": must be a string or an integer");
      Status s = SetField(&d, key, value);
      if (!s.ok()) return Status::BadInput("pattern design: " + s.message());
    }
  } else {
    size_t pos = 0;
    bool kind_done = false;
    while (pos <= text.size()) {
      const size_t colon = std::min(text.find(':', pos), text.size());
      const std::string part = text.substr(pos, colon - pos);
      pos = colon + 1;
      Status s;
      if (!kind_done) {
        s = SetField(&d, "kind", part);
        kind_done = true;
      } else {
        const size_t eq = part.find('=');
        if (eq == std::string::npos) s = Status::BadInput("'" + part + "': expected key=value (" + Syntax() + ")");
        else s = SetField(&d, part.substr(0, eq), part.substr(eq + 1));
      }
      if (!s.ok()) return Status::BadInput("pattern design '" + text + "': " + s.message());
      if (colon == text.size()) break;
    }
  }
  std::string why;
  if (!d.Check(&why)) return Status::BadInput("pattern design '" + text + "': " + why);
  return d;
}

}  // namespace fringe::patterns
