#include "core/patterns/sequence.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/base/numbers.h"
#include "core/base/structure_check.h"
#include "core/base/atomic_file.h"
#include "core/base/check.h"
#include "core/base/parallel.h"

namespace fringe::patterns {
namespace {

using base::Status;
using nlohmann::json;

inline unsigned GrayOf(unsigned n) { return n ^ (n >> 1); }

}  // namespace

const char* DirectionName(Direction d) {
  return d == Direction::kVertical ? "vertical" : "horizontal";
}

const char* GroupTypeName(GroupType t) {
  switch (t) {
    case GroupType::kPhaseShift: return "phase_shift";
    case GroupType::kGrayCode: return "gray_code";
    case GroupType::kWhite: return "white";
    case GroupType::kBlack: return "black";
    case GroupType::kFlat: return "flat";
    case GroupType::kLines: return "lines";
  }
  return "?";
}

const char* MarkerShapeName(MarkerShape s) {
  switch (s) {
    case MarkerShape::kShort: return "short";
    case MarkerShape::kLong: return "long";
    case MarkerShape::kCross: return "cross";
  }
  return "?";
}

double Marker::HalfWidth() const {
  switch (shape) {
    case MarkerShape::kShort: return 0.5;
    case MarkerShape::kLong: return 2.5;
    case MarkerShape::kCross: return 10.5;
  }
  return 0;
}

double Marker::HalfHeight() const {
  switch (shape) {
    case MarkerShape::kShort: return 10;
    case MarkerShape::kLong: return 30;
    case MarkerShape::kCross: return 10.5;
  }
  return 0;
}

bool Marker::Contains(double pu, double pv) const {
  // Nearest projector pixel, as the projector shows it.
  const double du = std::abs(std::floor(pu + 0.5) - std::floor(u + 0.5));
  const double dv = std::abs(std::floor(pv + 0.5) - std::floor(v + 0.5));
  if (shape == MarkerShape::kCross) return (du <= 1 && dv <= 10) || (dv <= 1 && du <= 10);
  return du < HalfWidth() && dv < HalfHeight();
}

int PatternGroup::FrameCount() const {
  switch (type) {
    case GroupType::kPhaseShift: return steps;
    case GroupType::kGrayCode: return inverse ? 2 * bits : bits;
    case GroupType::kWhite:
    case GroupType::kBlack:
    case GroupType::kFlat:
    case GroupType::kLines: return 1;
  }
  return 0;
}

double PatternGroup::Shift(int k) const {
  if (!shifts_rad.empty()) return shifts_rad[k];
  return 2.0 * M_PI * (k - 0.5 * (steps - 1)) / steps;
}

cv::Vec3d PatternGroup::EvaluateRgb(int k, double u, double offset, double amplitude, double w) const {
  if (type == GroupType::kPhaseShift && rgb_packed)
    return {Evaluate(0, u, offset, amplitude, w), Evaluate(1, u, offset, amplitude, w), Evaluate(2, u, offset, amplitude, w)};
  const double v = Evaluate(k, u, offset, amplitude, w);
  if (type == GroupType::kFlat && channel != "rgb")
    return {channel == "r" ? v : 0.0, channel == "g" ? v : 0.0, channel == "b" ? v : 0.0};
  return {v, v, v};
}

double PatternGroup::VisibilityDip(double w) const {
  if (!(visibility_period_px > 0)) return 0;
  const double t = w / visibility_period_px;
  const double f = t - std::floor(t);
  return visibility_depth * (1.0 - std::abs(2.0 * f - 1.0));
}

double PatternGroup::PatternPhase(double u) const {
  double phase = 2.0 * M_PI * u / pitch_px;
  for (double j : jump_positions_px)
    if (u >= j) phase += jump_rad;
  return phase;
}

double PatternGroup::Evaluate(int k, double u, double offset, double amplitude, double w) const {
  switch (type) {
    case GroupType::kPhaseShift: {
      double o = offset, a = amplitude;
      if (!markers.empty()) {
        const bool vertical = direction == Direction::kVertical;
        for (const Marker& m : markers) {
          if (m.Contains(vertical ? u : w, vertical ? w : u)) {
            o += marker_delta;
            a -= marker_delta;
            break;
          }
        }
      }
      if (visibility_period_px > 0) {
        const double d = VisibilityDip(w) * a;
        o += d;
        a -= d;
      }
      return o + a * std::cos(PatternPhase(u) + Shift(k));
    }
    case GroupType::kLines: {
      for (double c : positions_px)
        if (std::abs(u - c) < 0.5 * width_px) return offset + amplitude;
      return offset - amplitude;
    }
    case GroupType::kGrayCode: {
      const int bit = inverse ? k / 2 : k;
      const bool inverted = inverse && (k % 2 == 1);
      const double pixel = std::floor(u + 0.5);  // nearest projector pixel
      const long stripe = static_cast<long>(std::floor((pixel + 0.5) / stripe_px));
      const unsigned code = GrayOf(static_cast<unsigned>(std::max(stripe, 0L)));
      bool on = (code >> (bits - 1 - bit)) & 1u;
      if (inverted) on = !on;
      return on ? offset + amplitude : offset - amplitude;
    }
    case GroupType::kWhite: return offset + amplitude;
    case GroupType::kBlack: return offset - amplitude;
    case GroupType::kFlat: return level;
  }
  return 0;
}

bool PatternGroup::Check(int extent, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (type == GroupType::kPhaseShift) {
    if (steps < 3) return fail("steps: must be >= 3, got " + std::to_string(steps));
    // A finite pitch, at most a million pixels (periods of 1e-320 give an infinite one, whose
    // fringes would only be found "without contrast").
    if (!(pitch_px > 2.0 && pitch_px <= 1e6))
      return fail("pitch_px: must be more than 2 and at most 1e6 projector pixels, got " + base::ShortNumber(pitch_px));
    if (!shifts_rad.empty() && static_cast<int>(shifts_rad.size()) != steps)
      return fail("shifts_rad: has " + std::to_string(shifts_rad.size()) + " values, steps is " +
                  std::to_string(steps));
    if (rgb_packed && steps != 3) return fail("rgb_packed: needs steps = 3");
    if (visibility_period_px != 0) {
      if (!(visibility_period_px >= 8)) return fail("visibility_period_px: must be >= 8 projector pixels (or 0: none)");
      if (!(visibility_depth > 0 && visibility_depth <= 0.95)) return fail("visibility_depth: must be in (0, 0.95]");
      if (!markers.empty()) return fail("visibility_period_px: a visibility-modulated set cannot carry markers");
    }
    if (rgb_packed) {
      std::string sorted = channel_order;
      std::sort(sorted.begin(), sorted.end());
      if (sorted != "bgr") return fail("channel_order: '" + channel_order + "' must name r, g and b once each (e.g. rgb, gbr)");
    }
    // The shifts must separate offset, cos and sin: the normal matrix of [1, cos δ, sin δ] is regular.
    double m[3][3] = {};
    for (int k = 0; k < steps; ++k) {
      const double d = Shift(k);
      if (!std::isfinite(d)) return fail("shifts_rad: not finite");
      const double r[3] = {1.0, std::cos(d), std::sin(d)};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) m[a][b] += r[a] * r[b];
    }
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if (!(det > 1e-6 * steps * steps * steps))
      return fail("shifts_rad: the shifts do not determine the phase (they must differ, e.g. 2πk/N)");
    if (!jump_positions_px.empty()) {
      // Positive only: a backward jump would repeat phases and make the jump lines ambiguous.
      if (!(jump_rad >= 0.1 && jump_rad <= 1.5))
        return fail("jump_rad: must be within [0.1, 1.5] rad (30° = 0.5236)");
      if (jump_positions_px.size() > 64) return fail("jump_positions_px: at most 64 lines");
      std::vector<double> phases;
      for (size_t i = 0; i < jump_positions_px.size(); ++i) {
        const double j = jump_positions_px[i];
        if (!(j > 0 && j < extent))
          return fail("jump_positions_px: " + std::to_string(j) + " lies outside the projector (0, " +
                      std::to_string(extent) + ")");
        if (i > 0 && !(j > jump_positions_px[i - 1] + 2))
          return fail("jump_positions_px: must ascend, at least 2 px apart");
        phases.push_back(PatternPhase(j - 1e-9));
      }
      for (size_t a = 0; a < phases.size(); ++a)
        for (size_t b = a + 1; b < phases.size(); ++b)
          if (std::abs(std::remainder(phases[a] - phases[b], 2 * M_PI)) < 0.3)
            return fail("jump_positions_px: lines " + std::to_string(a) + " and " + std::to_string(b) +
                        " have the same fringe phase (within 0.3 rad), so they cannot be told apart");
    }
    if (!markers.empty()) {
      if (markers.size() > 256) return fail("markers: at most 256");
      if (!(marker_delta > 0 && marker_delta < 0.5))
        return fail("marker_delta: must be within (0, 0.5) of full scale");
      for (size_t i = 0; i < markers.size(); ++i) {
        const Marker& m = markers[i];
        if (!(std::isfinite(m.u) && std::isfinite(m.v) && m.u >= 0 && m.v >= 0))
          return fail("markers[" + std::to_string(i) + "]: centre must be a projector pixel");
      }
    }
  } else if (type == GroupType::kFlat) {
    if (channel != "rgb" && channel != "r" && channel != "g" && channel != "b")
      return fail("channel: '" + channel + "' (rgb, r, g or b)");
  } else if (type == GroupType::kLines) {
    if (positions_px.empty()) return fail("positions_px: needs at least one line");
    if (positions_px.size() > 64) return fail("positions_px: at most 64 lines");
    if (!(width_px >= 1 && width_px <= 64)) return fail("width_px: must be within [1, 64]");
    for (double c : positions_px)
      if (!(c >= 0 && c <= extent - 1))
        return fail("positions_px: " + std::to_string(c) + " lies outside the projector [0, " +
                    std::to_string(extent - 1) + "]");
  } else if (type == GroupType::kGrayCode) {
    if (bits < 1 || bits > 16) return fail("bits: must be in 1..16");
    if (!(stripe_px >= 1.0)) return fail("stripe_px: must be >= 1");
    if (std::ldexp(stripe_px, bits) < extent)
      return fail("bits: " + std::to_string(bits) + " bits of " + std::to_string(stripe_px) +
                  " px stripes do not cover " + std::to_string(extent) + " px");
    if (bits > 1 && std::ldexp(stripe_px, bits - 1) >= extent) {
      int need = 1;
      while (std::ldexp(stripe_px, need) < extent) ++need;
      char buf[200];
      std::snprintf(buf, sizeof(buf), "bits: %d bits of %g px stripes address %g px, but the projector's %d px need only "
                    "%d bits (more bits than the projector needs)", bits, stripe_px, std::ldexp(stripe_px, bits),
                    extent, need);
      return fail(buf);
    }
  }
  if (!files.empty() && static_cast<int>(files.size()) != FrameCount() &&
      !(rgb_packed && files.size() == 1)) {
    std::string what = "files: has " + std::to_string(files.size()) + " entries, the set has " +
                       std::to_string(FrameCount()) + " frames";
    if (type == GroupType::kGrayCode && inverse && static_cast<int>(files.size()) < FrameCount())
      what += " (" + std::to_string(bits) + " bits, each followed by its inverse: an inverse pattern is missing, "
              "or set \"inverse\": false)";
    return fail(what);
  }
  return true;
}

PatternSequence PatternSequence::MultiFrequency(int width, int height, Direction direction,
                                                const std::vector<double>& pitches, int steps) {
  PatternSequence s;
  s.projector_width = width;
  s.projector_height = height;
  s.AddMultiFrequency(direction, pitches, steps);
  return s;
}

void PatternSequence::AddMultiFrequency(Direction direction, const std::vector<double>& pitches,
                                        int steps) {
  for (double p : pitches) AddPhaseShift(direction, p, steps);
}

void PatternSequence::AddPhaseShift(Direction direction, double pitch_px, int steps) {
  PatternGroup g;
  g.type = GroupType::kPhaseShift;
  g.direction = direction;
  g.pitch_px = pitch_px;
  g.steps = steps;
  groups.push_back(g);
}

void PatternSequence::AddGrayCodeForPitch(Direction direction, double pitch_px) {
  PatternGroup g;
  g.type = GroupType::kGrayCode;
  g.direction = direction;
  g.stripe_px = pitch_px / 2.0;
  g.bits = 1;
  while (std::ldexp(g.stripe_px, g.bits) < Extent(direction)) ++g.bits;
  g.inverse = true;
  groups.push_back(g);
}

void PatternSequence::AddGrayCode(Direction direction, double stripe_px, bool inverse) {
  PatternGroup g;
  g.type = GroupType::kGrayCode;
  g.direction = direction;
  g.stripe_px = stripe_px;
  g.bits = 1;
  while (std::ldexp(stripe_px, g.bits) < Extent(direction)) ++g.bits;
  g.inverse = inverse;
  groups.push_back(g);
}

int PatternSequence::FrameCount() const {
  int n = 0;
  for (const auto& g : groups) n += g.FrameCount();
  return n;
}

FrameRef PatternSequence::Frame(int frame_index) const {
  int i = frame_index;
  for (size_t g = 0; g < groups.size(); ++g) {
    const int n = groups[g].FrameCount();
    if (i < n) return {static_cast<int>(g), i};
    i -= n;
  }
  FRINGE_CHECK_MSG(false, "frame index " << frame_index << " out of range " << FrameCount());
}

void PatternSequence::AddRamp(int n) {
  for (int i = 0; i < n; ++i) {
    PatternGroup g;
    g.type = GroupType::kFlat;
    g.level = n > 1 ? static_cast<double>(i) / (n - 1) : 1.0;
    groups.push_back(g);
  }
}

double PatternSequence::Precompensate(double value) const {
  const size_t n = precompensation.size();
  if (n < 2) return value;
  const double x = std::clamp(value, 0.0, 1.0) * static_cast<double>(n - 1);
  const size_t i = std::min(static_cast<size_t>(x), n - 2);
  const double t = x - static_cast<double>(i);
  return precompensation[i] + t * (precompensation[i + 1] - precompensation[i]);
}

double PatternSequence::Evaluate(int frame_index, double u, double v) const {
  const FrameRef f = Frame(frame_index);
  const PatternGroup& g = groups[f.group];
  const bool vertical = g.direction == Direction::kVertical;
  return Precompensate(g.Evaluate(f.index, vertical ? u : v, offset, amplitude, vertical ? v : u));
}

cv::Mat PatternSequence::Render(int frame_index, int bit_depth) const {
  FRINGE_CHECK(bit_depth == 8 || bit_depth == 16);
  const FrameRef f = Frame(frame_index);
  const PatternGroup& g = groups[f.group];
  const double scale = bit_depth == 8 ? 255.0 : 65535.0;
  if (!g.OneDimensional()) {
    cv::Mat img(projector_height, projector_width, bit_depth == 8 ? CV_8UC1 : CV_16UC1);
    for (int r = 0; r < projector_height; ++r) {
      for (int c = 0; c < projector_width; ++c) {
        const double value = std::clamp(Evaluate(frame_index, c, r), 0.0, 1.0) * scale;
        if (bit_depth == 8) img.ptr<uint8_t>(r)[c] = static_cast<uint8_t>(std::lround(value));
        else img.ptr<uint16_t>(r)[c] = static_cast<uint16_t>(std::lround(value));
      }
    }
    return img;
  }
  // The pattern varies along one axis: compute one line, then replicate.
  const int extent = Extent(g.direction);
  std::vector<double> line(extent);
  for (int i = 0; i < extent; ++i) {
    line[i] = std::clamp(Precompensate(g.Evaluate(f.index, i, offset, amplitude)), 0.0, 1.0) * scale;
  }
  cv::Mat img(projector_height, projector_width, bit_depth == 8 ? CV_8UC1 : CV_16UC1);
  for (int r = 0; r < projector_height; ++r) {
    for (int c = 0; c < projector_width; ++c) {
      const double value = line[g.direction == Direction::kVertical ? c : r];
      if (bit_depth == 8) {
        img.ptr<uint8_t>(r)[c] = static_cast<uint8_t>(std::lround(value));
      } else {
        img.ptr<uint16_t>(r)[c] = static_cast<uint16_t>(std::lround(value));
      }
    }
  }
  return img;
}

cv::Mat PatternSequence::RenderRgbPacked(int group_index) const {
  FRINGE_CHECK(group_index >= 0 && group_index < static_cast<int>(groups.size()));
  const PatternGroup& g = groups[group_index];
  FRINGE_CHECK(g.type == GroupType::kPhaseShift && g.steps == 3);
  int first = 0;
  for (int i = 0; i < group_index; ++i) first += groups[i].FrameCount();
  std::vector<cv::Mat> channels = {Render(first + 2), Render(first + 1), Render(first)};  // B,G,R
  cv::Mat out;
  cv::merge(channels, out);
  return out;
}

bool PatternSequence::Check(std::string* why) const {
  if (projector_width <= 0 || projector_height <= 0) {
    if (why) *why = "projector: width and height must be positive";
    return false;
  }
  if (offset - amplitude < -1e-9 || offset + amplitude > 1.0 + 1e-9 || amplitude <= 0) {
    if (why) *why = "pattern: offset ± amplitude must lie within [0, 1] with amplitude > 0";
    return false;
  }
  if (groups.empty()) {
    if (why) *why = "groups: empty";
    return false;
  }
  if (precompensation.size() == 1 || precompensation.size() > 65536) {
    if (why) *why = "pattern.precompensation: needs 2 to 65536 entries";
    return false;
  }
  for (size_t i = 0; i < precompensation.size(); ++i) {
    if (!(precompensation[i] >= 0 && precompensation[i] <= 1) || (i > 0 && precompensation[i] < precompensation[i - 1])) {
      if (why) *why = "pattern.precompensation: entries must be non-decreasing within [0, 1]";
      return false;
    }
  }
  for (size_t i = 0; i < groups.size(); ++i) {
    std::string w;
    if (!groups[i].Check(Extent(groups[i].direction), &w)) {
      if (why) *why = "groups[" + std::to_string(i) + "]." + w;
      return false;
    }
    const PatternGroup& g = groups[i];
    for (size_t m = 0; m < g.markers.size(); ++m) {
      if (g.markers[m].u > projector_width - 1 || g.markers[m].v > projector_height - 1) {
        if (why) *why = "groups[" + std::to_string(i) + "].markers[" + std::to_string(m) + "]: centre outside the projector";
        return false;
      }
    }
    if (g.type == GroupType::kLines) {
      // Lines are told apart by the phase of the finest fringe set of their direction.
      const PatternGroup* fine = nullptr;
      for (const auto& o : groups)
        if (o.type == GroupType::kPhaseShift && o.direction == g.direction && (!fine || o.pitch_px < fine->pitch_px))
          fine = &o;
      if (!fine) {
        if (why) *why = "groups[" + std::to_string(i) + "]: a lines set needs a phase-shift set of the same direction";
        return false;
      }
      for (size_t a = 0; a < g.positions_px.size(); ++a)
        for (size_t b = a + 1; b < g.positions_px.size(); ++b)
          if (std::abs(std::remainder(fine->PatternPhase(g.positions_px[a]) - fine->PatternPhase(g.positions_px[b]),
                                      2 * M_PI)) < 0.3) {
            if (why)
              *why = "groups[" + std::to_string(i) + "].positions_px: lines " + std::to_string(a) + " and " +
                     std::to_string(b) + " have the same fringe phase (within 0.3 rad), so they cannot be told apart";
            return false;
          }
    }
  }
  return true;
}

void PatternSequence::NameFiles(const std::string& prefix, const std::string& ext) {
  int n = 0;
  for (auto& g : groups) {
    g.files.clear();
    for (int k = 0; k < g.FrameCount(); ++k) {
      char buf[16];
      std::snprintf(buf, sizeof(buf), "%03d", n++);
      g.files.push_back(prefix + buf + ext);
    }
  }
}

std::string PatternSequence::ToJson() const {
  json j;
  j["format"] = "fringe-sequence";
  j["version"] = 1;
  j["projector"] = {{"width", projector_width}, {"height", projector_height}};
  j["pattern"] = {{"offset", offset}, {"amplitude", amplitude}};
  if (!precompensation.empty()) j["pattern"]["precompensation"] = precompensation;
  json gs = json::array();
  for (const auto& g : groups) {
    json o;
    o["type"] = GroupTypeName(g.type);
    if (g.type == GroupType::kPhaseShift || g.type == GroupType::kGrayCode || g.type == GroupType::kLines)
      o["direction"] = DirectionName(g.direction);
    if (g.type == GroupType::kPhaseShift) {
      o["pitch_px"] = g.pitch_px;
      o["steps"] = g.steps;
      if (!g.shifts_rad.empty()) o["shifts_rad"] = g.shifts_rad;
      if (g.rgb_packed) o["rgb_packed"] = true;
      if (g.rgb_packed && g.channel_order != "rgb") o["channel_order"] = g.channel_order;
      if (!g.jump_positions_px.empty()) {
        o["jump_positions_px"] = g.jump_positions_px;
        o["jump_rad"] = g.jump_rad;
      }
      if (g.visibility_period_px > 0) {
        o["visibility_period_px"] = g.visibility_period_px;
        o["visibility_depth"] = g.visibility_depth;
      }
      if (!g.markers.empty()) {
        json ms = json::array();
        for (const Marker& m : g.markers) ms.push_back({{"u", m.u}, {"v", m.v}, {"shape", MarkerShapeName(m.shape)}});
        o["markers"] = ms;
        o["marker_delta"] = g.marker_delta;
      }
    } else if (g.type == GroupType::kLines) {
      o["positions_px"] = g.positions_px;
      o["width_px"] = g.width_px;
    } else if (g.type == GroupType::kFlat) {
      o["level"] = g.level;
      if (g.channel != "rgb") o["channel"] = g.channel;
    } else if (g.type == GroupType::kGrayCode) {
      o["stripe_px"] = g.stripe_px;
      o["bits"] = g.bits;
      o["inverse"] = g.inverse;
    }
    o["files"] = g.files;
    gs.push_back(o);
  }
  j["groups"] = gs;
  return j.dump(2) + "\n";
}

namespace {

// A field with a bad value; FromJson turns it into kBadInput naming the field.
struct BadField : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An integer field, strictly: 3.7 is not 3, and 4294967299 is not 3.
int StrictInt(const json& v, long long lo, long long hi) {
  if (!v.is_number_integer()) throw BadField(v.is_number() ? "must be a whole number" : "expected an integer");
  const long long x = v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(hi)
                          ? hi + 1
                          : v.get<long long>();
  if (x < lo || x > hi) throw BadField("must be within [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(x);
}

double FiniteNumber(const json& v) {
  if (!v.is_number()) throw BadField("expected a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw BadField("must be finite");
  return x;
}

}  // namespace

base::StatusOr<PatternSequence> PatternSequence::FromJson(const std::string& text) {
  FRINGE_RETURN_IF_ERROR(base::CheckStructure("sequence", text, {16}));
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    // Syntax errors and numbers beyond double range (1e999) alike.
    return Status::BadInput(std::string("not valid JSON: ") + e.what());
  }
  PatternSequence s;
  std::string field;
  try {
    if (!j.is_object()) return Status::BadInput("top level: expected an object");
    field = "version";
    if (j.contains("version") && StrictInt(j["version"], 0, 1000) != 1)
      return Status::BadInput("version: only version 1 is supported");
    field = "projector";
    if (!j.contains("projector")) return Status::BadInput("projector: missing");
    field = "projector.width";
    s.projector_width = StrictInt(j.at("projector").at("width"), 1, 16384);
    field = "projector.height";
    s.projector_height = StrictInt(j.at("projector").at("height"), 1, 16384);
    if (j.contains("pattern")) {
      field = "pattern.offset";
      if (j["pattern"].contains("offset")) s.offset = FiniteNumber(j["pattern"]["offset"]);
      field = "pattern.amplitude";
      if (j["pattern"].contains("amplitude")) s.amplitude = FiniteNumber(j["pattern"]["amplitude"]);
      if (j["pattern"].contains("precompensation")) {
        field = "pattern.precompensation";
        const json& lut = j["pattern"]["precompensation"];
        if (!lut.is_array() || lut.size() > 65536) throw BadField("expected a list of at most 65536 numbers");
        for (const auto& v : lut) s.precompensation.push_back(FiniteNumber(v));
      }
    }
    field = "groups";
    if (!j.contains("groups") || !j["groups"].is_array())
      return Status::BadInput("groups: missing or not an array");
    if (j["groups"].size() > 1024) return Status::BadInput("groups: more than 1024 groups");
    for (size_t i = 0; i < j["groups"].size(); ++i) {
      const json& o = j["groups"][i];
      const std::string at = "groups[" + std::to_string(i) + "].";
      PatternGroup g;
      field = at + "type";
      const std::string type = o.at("type").get<std::string>();
      if (type == "phase_shift") g.type = GroupType::kPhaseShift;
      else if (type == "gray_code") g.type = GroupType::kGrayCode;
      else if (type == "white") g.type = GroupType::kWhite;
      else if (type == "black") g.type = GroupType::kBlack;
      else if (type == "lines") g.type = GroupType::kLines;
      else if (type == "flat") {
        g.type = GroupType::kFlat;
        field = at + "level";
        g.level = FiniteNumber(o.at("level"));
        if (!(g.level >= 0 && g.level <= 1)) return Status::BadInput(field + ": must be within [0, 1]");
        field = at + "channel";
        g.channel = o.value("channel", std::string("rgb"));
      } else {
        return Status::BadInput(field + ": unknown type '" + type + "' (phase_shift, gray_code, white, black, flat, lines)");
      }
      if (g.type == GroupType::kPhaseShift || g.type == GroupType::kGrayCode || g.type == GroupType::kLines) {
        field = at + "direction";
        const std::string dir = o.at("direction").get<std::string>();
        if (dir == "vertical") g.direction = Direction::kVertical;
        else if (dir == "horizontal") g.direction = Direction::kHorizontal;
        else return Status::BadInput(field + ": '" + dir + "' (vertical or horizontal)");
      }
      const int extent = g.direction == Direction::kVertical ? s.projector_width : s.projector_height;
      if (g.type == GroupType::kPhaseShift) {
        field = at + "steps";
        g.steps = StrictInt(o.at("steps"), 0, 1024);  // < 3 is named by Check
        if (o.contains("pitch_px")) {
          field = at + "pitch_px";
          g.pitch_px = FiniteNumber(o["pitch_px"]);
        } else if (o.contains("periods")) {
          field = at + "periods";
          const double periods = FiniteNumber(o["periods"]);
          if (!(periods > 0)) return Status::BadInput(field + ": must be > 0");
          g.pitch_px = extent / periods;
        } else {
          return Status::BadInput(at + "pitch_px: missing (or give periods)");
        }
        field = at + "shifts_rad";
        if (o.contains("shifts_rad")) {
          if (!o["shifts_rad"].is_array() || o["shifts_rad"].size() > 1024) throw BadField("expected a list of numbers");
          for (const auto& v : o["shifts_rad"]) g.shifts_rad.push_back(FiniteNumber(v));
        }
        field = at + "rgb_packed";
        g.rgb_packed = o.value("rgb_packed", false);
        field = at + "channel_order";
        g.channel_order = o.value("channel_order", std::string("rgb"));
        if (o.contains("jump_positions_px")) {
          field = at + "jump_positions_px";
          if (!o["jump_positions_px"].is_array() || o["jump_positions_px"].size() > 64)
            throw BadField("expected a list of at most 64 projector coordinates");
          for (const auto& v : o["jump_positions_px"]) g.jump_positions_px.push_back(FiniteNumber(v));
          field = at + "jump_rad";
          if (o.contains("jump_rad")) g.jump_rad = FiniteNumber(o["jump_rad"]);
        }
        if (o.contains("visibility_period_px")) {
          field = at + "visibility_period_px";
          g.visibility_period_px = FiniteNumber(o["visibility_period_px"]);
          field = at + "visibility_depth";
          if (o.contains("visibility_depth")) g.visibility_depth = FiniteNumber(o["visibility_depth"]);
        }
        if (o.contains("markers")) {
          field = at + "markers";
          if (!o["markers"].is_array() || o["markers"].size() > 256) throw BadField("expected a list of at most 256 markers");
          for (size_t m = 0; m < o["markers"].size(); ++m) {
            const json& mo = o["markers"][m];
            const std::string mat = at + "markers[" + std::to_string(m) + "].";
            Marker mk;
            field = mat + "u";
            mk.u = FiniteNumber(mo.at("u"));
            field = mat + "v";
            mk.v = FiniteNumber(mo.at("v"));
            field = mat + "shape";
            const std::string shape = mo.value("shape", std::string("cross"));
            if (shape == "short") mk.shape = MarkerShape::kShort;
            else if (shape == "long") mk.shape = MarkerShape::kLong;
            else if (shape == "cross") mk.shape = MarkerShape::kCross;
            else throw BadField("unknown shape '" + shape + "' (short, long, cross)");
            g.markers.push_back(mk);
          }
          field = at + "marker_delta";
          if (o.contains("marker_delta")) g.marker_delta = FiniteNumber(o["marker_delta"]);
        }
      } else if (g.type == GroupType::kGrayCode) {
        field = at + "stripe_px";
        g.stripe_px = o.contains("stripe_px") ? FiniteNumber(o["stripe_px"]) : 1.0;
        field = at + "bits";
        g.bits = StrictInt(o.at("bits"), 1, 24);
        field = at + "inverse";
        g.inverse = o.value("inverse", true);
      } else if (g.type == GroupType::kLines) {
        field = at + "positions_px";
        if (o.contains("positions_px")) {
          if (!o["positions_px"].is_array() || o["positions_px"].size() > 64)
            throw BadField("expected a list of at most 64 projector coordinates");
          for (const auto& v : o["positions_px"]) g.positions_px.push_back(FiniteNumber(v));
        } else {
          g.positions_px = {0.5 * (extent - 1)};  // the centerline
        }
        field = at + "width_px";
        if (o.contains("width_px")) g.width_px = FiniteNumber(o["width_px"]);
      }
      field = at + "files";
      if (o.contains("files")) {
        if (!o["files"].is_array() || o["files"].size() > 100000) throw BadField("expected a list of file names");
        g.files = o["files"].get<std::vector<std::string>>();
      }
      s.groups.push_back(g);
    }
  } catch (const BadField& e) {
    return Status::BadInput(field + ": " + e.what());
  } catch (const json::exception& e) {
    std::string what = e.what();
    if (e.id == 403) what = "missing";
    else if (e.id == 302) what = "wrong type";
    return Status::BadInput(field + ": " + what);
  }
  std::string why;
  if (!s.Check(&why)) return Status::BadInput(why);
  return s;
}

base::StatusOr<PatternSequence> PatternSequence::Load(const std::string& path) {
  auto text = base::ReadTextFile(path, 16u << 20);
  if (!text.ok()) return text.status();
  auto seq = FromJson(*text);
  if (!seq.ok()) return seq.status().WithContext(path);
  return seq;
}

base::Status PatternSequence::Save(const std::string& path) const {
  return base::WriteTextFileAtomically(path, ToJson());
}

}  // namespace fringe::patterns
