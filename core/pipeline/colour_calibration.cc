#include "core/pipeline/colour_calibration.h"

#include "core/sim/renderer.h"

#include <cmath>

#include "core/geometry/calibration_io.h"

namespace fringe::pipeline {
using base::Status;
using patterns::GroupType;
using patterns::PatternGroup;
using patterns::PatternSequence;

PatternSequence ColourCalibrationSequence(const PatternSequence& fringes) {
  PatternSequence s = fringes;
  s.groups.clear();
  for (const char* channel : {"rgb", "r", "g", "b"}) {
    PatternGroup g;
    g.type = GroupType::kFlat;
    g.level = std::string(channel) == "rgb" ? 0.0 : 1.0;
    g.channel = channel;
    s.groups.push_back(g);
  }
  for (const auto& g : fringes.groups)
    if (g.rgb_packed) s.groups.push_back(g);
  s.NameFiles("colour_");
  s.groups.back().files.resize(1);
  return s;
}

namespace {

// The periodic error of a decode of the colour shot (one direction).
base::StatusOr<double> PeriodicError(const PatternSequence& shot, const cv::Mat& frame, decode::DecodeOptions o,
                                     const decode::ColourCompensation* comp) {
  o.unwrap = decode::UnwrapMethod::kQualityGuided;
  o.absolute = shot.groups[0].HasJumps() ? decode::AbsoluteMethod::kPhaseJump : decode::AbsoluteMethod::kNone;
  if (comp) o.colour = *comp;
  else o.colour.reset();
  decode::DecodeResult r;
  FRINGE_RETURN_IF_ERROR(decode::DecodeSequence(shot, {frame}, o, &r));
  const decode::DirectionMaps& d = r.vertical.present ? r.vertical : r.horizontal;
  // One region's relative phase is smooth too; take the largest.
  cv::Mat where = r.mask.clone();
  if (d.relative && !d.regions.empty()) where &= (d.regions == 0);
  return decode::PeriodicPhaseError(d.absolute, d.wrapped, where);
}

}  // namespace

base::StatusOr<ColourCalibration> CalibrateColour(const PatternSequence& seq, const std::vector<cv::Mat>& frames,
                                                  const decode::DecodeOptions& options) {
  std::string why;
  if (!seq.Check(&why)) return Status::BadInput("sequence: " + why);
  // Which capture is which.
  int black = -1, channel[3] = {-1, -1, -1}, shot = -1, shot_group = -1;
  int next = 0;
  for (size_t i = 0; i < seq.groups.size(); ++i) {
    const PatternGroup& g = seq.groups[i];
    const int count = g.rgb_packed && g.files.size() == 1 ? 1 : g.FrameCount();
    if (g.type == GroupType::kBlack || (g.type == GroupType::kFlat && g.channel == "rgb" && g.level == 0)) black = next;
    if (g.type == GroupType::kFlat && g.level == 1) {
      if (g.channel == "r") channel[0] = next;
      if (g.channel == "g") channel[1] = next;
      if (g.channel == "b") channel[2] = next;
    }
    if (g.rgb_packed && count == 1) shot = next, shot_group = static_cast<int>(i);
    next += count;
  }
  if (static_cast<int>(frames.size()) != next)
    return Status::BadInput("colour calibration: the sequence describes " + std::to_string(next) + " captures, got " +
                            std::to_string(frames.size()));
  const char* names[3] = {"red", "green", "blue"};
  if (black < 0) return Status::BadInput("colour calibration: no black frame (a flat group at level 0)");
  for (int p = 0; p < 3; ++p)
    if (channel[p] < 0)
      return Status::BadInput(std::string("colour calibration: no full ") + names[p] + " frame (a flat group with "
                              "level 1 and channel \"" + "rgb"[p] + "\")");
  if (shot < 0) return Status::BadInput("colour calibration: no colour shot of an rgb_packed 3-step set (one file)");
  for (int f : {black, channel[0], channel[1], channel[2], shot})
    if (frames[f].channels() != 3)
      return Status::BadInput("colour calibration: capture " + std::to_string(f) +
                              " is not a colour image (a colour camera is needed; a mono camera sees no crosstalk)");
  const cv::Size size = frames[black].size();
  for (int f : {channel[0], channel[1], channel[2], shot})
    if (frames[f].size() != size) return Status::BadInput("colour calibration: capture " + std::to_string(f) + " differs in size");

  const double full = frames[black].depth() == CV_16U ? 65535.0 : 255.0;
  std::vector<cv::Mat> f64(4);
  frames[black].convertTo(f64[0], CV_64FC3);
  for (int p = 0; p < 3; ++p) frames[channel[p]].convertTo(f64[p + 1], CV_64FC3);
  // Lit pixels: every channel flat well above black and none saturated.
  cv::Matx33d m = cv::Matx33d::zeros();
  cv::Vec3d black_sum(0, 0, 0);
  int n = 0;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const cv::Vec3d b = f64[0].at<cv::Vec3d>(y, x);
      bool ok = true;
      cv::Vec3d col[3];
      for (int p = 0; p < 3 && ok; ++p) {
        const cv::Vec3d c = f64[p + 1].at<cv::Vec3d>(y, x);
        if (c[0] >= full || c[1] >= full || c[2] >= full) ok = false;
        col[p] = cv::Vec3d(c[2], c[1], c[0]) - cv::Vec3d(b[2], b[1], b[0]);  // camera R, G, B
        if (col[p][p] < 0.1 * full) ok = false;
      }
      if (!ok) continue;
      for (int p = 0; p < 3; ++p)
        for (int c = 0; c < 3; ++c) m(c, p) += col[p][c];
      black_sum += cv::Vec3d(b[2], b[1], b[0]);
      ++n;
    }
  }
  if (n < 1000)
    return Status::NoSignal("colour calibration: " + std::to_string(n) +
                            " pixels where red, green and blue each light the target (need 1000; is it lit, white, "
                            "not saturated?)");
  m *= 1.0 / n;
  const double diag = std::max({m(0, 0), m(1, 1), m(2, 2)});
  ColourCalibration out;
  out.compensation.mixing = m * (1.0 / diag);
  out.compensation.black = black_sum * (1.0 / n);
  out.pixels = n;
  if (!out.compensation.Check(&why)) return Status::NoSignal("colour calibration: " + why);
  PatternSequence one;
  one.projector_width = seq.projector_width;
  one.projector_height = seq.projector_height;
  one.offset = seq.offset;
  one.amplitude = seq.amplitude;
  one.precompensation = seq.precompensation;
  one.groups = {seq.groups[shot_group]};
  auto before = PeriodicError(one, frames[shot], options, nullptr);
  if (!before.ok()) return before.status().WithContext("colour calibration, the check without compensation");
  auto after = PeriodicError(one, frames[shot], options, &out.compensation);
  if (!after.ok()) return after.status().WithContext("colour calibration, the check with compensation");
  out.periodic_phase_error_before_rad = *before;
  out.periodic_phase_error_after_rad = *after;
  return out;
}

Status WriteColourCalibration(const std::string& path, const ColourCalibration& c) {
  return geometry::WriteStorage(path, [&](cv::FileStorage& fs) {
    fs << "colour_mixing" << cv::Mat(c.compensation.mixing);
    fs << "colour_black" << cv::Mat(c.compensation.black);
    fs << "pixels" << c.pixels;
    fs << "periodic_phase_error_before_rad" << c.periodic_phase_error_before_rad;
    fs << "periodic_phase_error_after_rad" << c.periodic_phase_error_after_rad;
  });
}

base::StatusOr<decode::ColourCompensation> ReadColourCalibration(const std::string& path) {
  decode::ColourCompensation c;
  Status st = geometry::ReadStorage(path, [&](const cv::FileNode& root) -> Status {
    cv::Mat m, b;
    if (root["colour_mixing"].empty()) return Status::BadInput("colour_mixing: missing (not a colour calibration)");
    FRINGE_RETURN_IF_ERROR(geometry::ReadMatrixNode(root, "colour_mixing", 3, 3, &m, ""));
    FRINGE_RETURN_IF_ERROR(geometry::ReadMatrixNode(root, "colour_black", 0, 0, &b, ""));
    if (b.total() != 3) return Status::BadInput("colour_black: must have 3 values");
    for (int i = 0; i < 9; ++i) c.mixing.val[i] = m.at<double>(i / 3, i % 3);
    for (int i = 0; i < 3; ++i) c.black[i] = b.at<double>(i);
    std::string why;
    if (!c.Check(&why)) return Status::BadInput(why);
    return Status::Ok();
  });
  if (!st.ok()) return st.WithContext(path);
  return c;
}

base::StatusOr<ColourCalibrationSet> RenderVirtualColourCalibration(const sim::Scenario& scenario) {
  if (!scenario.render.colour_camera)
    return base::Status::InvalidArgument("calibrate colour: preset '" + scenario.name +
                                         "' has a mono camera; use a colour one (plane500-rgb)");
  bool packed = false;
  for (const auto& g : scenario.sequence.groups) packed |= g.rgb_packed;
  if (!packed)
    return base::Status::InvalidArgument("calibrate colour: preset '" + scenario.name + "' has no rgb_packed fringe set");
  ColourCalibrationSet set;
  set.sequence = ColourCalibrationSequence(scenario.sequence);
  sim::VirtualRig rig(scenario.rig, scenario.scene, scenario.render);
  int frame = 0;
  for (size_t g = 0; g < set.sequence.groups.size(); ++g) {
    if (set.sequence.groups[g].rgb_packed) {
      set.frames.push_back(rig.RenderRgbPacked(set.sequence, static_cast<int>(g)));
      frame += set.sequence.groups[g].FrameCount();
    } else {
      set.frames.push_back(rig.RenderFrame(set.sequence, frame++));
    }
  }
  return set;
}

}  // namespace fringe::pipeline
