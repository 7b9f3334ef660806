#include "core/decode/decoder.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/base/parallel.h"
#include "core/decode/phase.h"
#include "core/decode/unwrap.h"

namespace fringe::decode {
namespace {

using base::Status;
using patterns::Direction;
using patterns::GroupType;
using patterns::PatternGroup;
using patterns::PatternSequence;

struct GroupFrames {
  const PatternGroup* group = nullptr;
  std::vector<cv::Mat> frames;
};

Status DecodeDirection(const PatternSequence& seq, Direction dir, std::vector<GroupFrames>& sets,
                       const std::vector<GroupFrames>& grays, const DecodeOptions& opt,
                       float scale, DirectionMaps* out, cv::Mat* mask) {
  // Coarse to fine.
  std::sort(sets.begin(), sets.end(), [](const GroupFrames& a, const GroupFrames& b) {
    return a.group->pitch_px > b.group->pitch_px;
  });
  const int extent = seq.Extent(dir);
  const double min_mod = opt.min_modulation * scale;
  PhaseOptions popt;
  popt.saturation_level = opt.saturation_level;
  popt.min_modulation = min_mod;
  popt.min_gamma = opt.min_gamma;
  // Buffers are reused from the previous decode into the same result (real-time loops).
  std::vector<PhaseMaps>& maps = out->sets;
  maps.resize(sets.size());
  for (size_t i = 0; i < sets.size(); ++i) {
    const PatternGroup& g = *sets[i].group;
    std::vector<double> shifts = g.shifts_rad.empty() ? UniformShifts(g.steps) : g.shifts_rad;
    FRINGE_RETURN_IF_ERROR(ComputeWrappedPhase(sets[i].frames, shifts, popt, &maps[i]));
    cv::bitwise_and(*mask, maps[i].valid, *mask);
  }
  const PatternGroup& finest = *sets.back().group;
  cv::Mat& absolute = out->absolute;
  if (sets.front().group->pitch_px >= extent - 1e-9) {
    // Temporal: the coarsest set spans the projector in one period, so its phase is absolute.
    if (sets.size() == 1) {
      maps.front().phase.copyTo(absolute);
    }
    cv::Mat previous = maps.front().phase;
    for (size_t i = 1; i < sets.size(); ++i) {
      cv::Mat next = i + 1 == sets.size() ? absolute : cv::Mat();
      UnwrapTemporal(previous, sets[i - 1].group->pitch_px / sets[i].group->pitch_px,
                     maps[i].phase, opt.max_unwrap_residual, &next);
      if (i + 1 == sets.size()) absolute = next;
      previous = next;
    }
  } else {
    const GroupFrames* gray = nullptr;
    for (const auto& g : grays)
      if (g.group->direction == dir) gray = &g;
    if (!gray || sets.size() != 1) {
      return Status::Unsupported(std::string("cannot unwrap the ") + DirectionName(dir) +
                                 " fringes: add a 1-period cue set (pitch = projector " +
                                 (dir == Direction::kVertical ? "width" : "height") +
                                 ") or a Gray code for a single phase set");
    }
    if (std::abs(gray->group->stripe_px * 2.0 - finest.pitch_px) > 1e-6) {
      return Status::BadInput("Gray code stripe_px (" + std::to_string(gray->group->stripe_px) +
                              ") must be half the fringe pitch (" + std::to_string(finest.pitch_px) +
                              ") for Gray-code-assisted unwrapping");
    }
    cv::Mat stripe, threshold;
    if (!gray->group->inverse) threshold = maps.back().bias;
    FRINGE_RETURN_IF_ERROR(DecodeGrayCode(gray->frames, gray->group->bits, gray->group->inverse,
                                          opt.gray_min_contrast * scale, threshold, &stripe));
    UnwrapWithGrayCode(maps.back().phase, stripe, &absolute);
  }
  out->present = true;
  out->pitch_px = finest.pitch_px;
  out->wrapped = maps.back().phase;
  out->modulation = maps.back().modulation;
  out->bias = maps.back().bias;
  PhaseToProjectorCoordinate(absolute, finest.pitch_px, extent, &out->coordinate);
  return Status::Ok();
}

}  // namespace

bool DecodeOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(min_modulation >= 0)) return fail("min_modulation: must be >= 0");
  if (!(min_gamma >= 0 && min_gamma <= 1)) return fail("min_gamma: must be in [0, 1]");
  if (!(max_unwrap_residual > 0 && max_unwrap_residual <= M_PI))
    return fail("max_unwrap_residual: must be in (0, pi]");
  if (!(gray_min_contrast >= 0)) return fail("gray_min_contrast: must be >= 0");
  if (!(min_valid_fraction >= 0 && min_valid_fraction <= 1))
    return fail("min_valid_fraction: must be in [0, 1]");
  return true;
}

namespace {
Status DecodeInto(const PatternSequence& seq, const std::vector<cv::Mat>& frames,
                  const DecodeOptions& opt, DecodeResult* result);
}  // namespace

Status DecodeSequence(const PatternSequence& seq, const std::vector<cv::Mat>& frames,
                      const DecodeOptions& opt, DecodeResult* result) {
  Status s = DecodeInto(seq, frames, opt, result);
  if (!s.ok()) {
    result->vertical.present = result->horizontal.present = false;
    result->valid_fraction = 0;
  }
  return s;
}

namespace {
Status DecodeInto(const PatternSequence& seq, const std::vector<cv::Mat>& frames,
                  const DecodeOptions& opt, DecodeResult* result) {
  std::string why;
  if (!opt.Check(&why)) return Status::InvalidArgument("decode options: " + why);
  if (!seq.Check(&why)) return Status::BadInput("sequence: " + why);
  // An rgb_packed set may arrive as one colour frame: count what the captures must hold.
  int expected = 0;
  for (const auto& g : seq.groups) expected += (g.rgb_packed && g.files.size() == 1) ? 1 : g.FrameCount();
  if (static_cast<int>(frames.size()) < expected)
    return Status::BadInput("the sequence needs " + std::to_string(expected) + " images, got " +
                            std::to_string(frames.size()));
  if (static_cast<int>(frames.size()) > expected)
    return Status::BadInput("the sequence needs " + std::to_string(expected) + " images, got " +
                            std::to_string(frames.size()) + " (extra images)");
  const cv::Size size = frames[0].size();
  const int depth = frames[0].depth();
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].empty()) return Status::BadInput("frame " + std::to_string(i) + ": empty image");
    if (frames[i].size() != size)
      return Status::BadInput("frame " + std::to_string(i) + ": size " +
                              std::to_string(frames[i].cols) + "x" + std::to_string(frames[i].rows) +
                              " differs from frame 0 (" + std::to_string(size.width) + "x" +
                              std::to_string(size.height) + ")");
    if (frames[i].depth() != depth)
      return Status::BadInput("frame " + std::to_string(i) + ": bit depth differs from frame 0");
  }
  if (depth != CV_8U && depth != CV_16U)
    return Status::BadInput("captures must be 8-bit or 16-bit images");
  const float scale = depth == CV_16U ? 257.0f : 1.0f;
  result->full_scale = depth == CV_16U ? 65535.0 : 255.0;

  // Split frames into sets (grey conversion for colour frames).
  std::vector<GroupFrames> phase_v, phase_h, grays;
  size_t next = 0;
  for (const auto& g : seq.groups) {
    GroupFrames gf;
    gf.group = &g;
    if (g.rgb_packed && g.files.size() == 1) {
      const cv::Mat& colour = frames[next++];
      if (colour.channels() != 3)
        return Status::BadInput("frame " + std::to_string(next - 1) + ": rgb_packed set needs a colour image");
      std::vector<cv::Mat> bgr;
      cv::split(colour, bgr);
      gf.frames = {bgr[2], bgr[1], bgr[0]};
    } else {
      for (int k = 0; k < g.FrameCount(); ++k) {
        cv::Mat f = frames[next++];
        if (f.channels() == 3) cv::cvtColor(f, f, cv::COLOR_BGR2GRAY);
        else if (f.channels() != 1)
          return Status::BadInput("frame " + std::to_string(next - 1) + ": unsupported channel count");
        gf.frames.push_back(f);
      }
    }
    if (g.type == GroupType::kPhaseShift) {
      (g.direction == Direction::kVertical ? phase_v : phase_h).push_back(gf);
    } else if (g.type == GroupType::kGrayCode) {
      grays.push_back(gf);
    }
  }
  if (phase_v.empty() && phase_h.empty()) return Status::BadInput("sequence has no phase-shift set");

  result->vertical.present = result->horizontal.present = false;
  result->full_scale = depth == CV_16U ? 65535.0 : 255.0;
  result->mask.create(size, CV_8U);
  result->mask.setTo(255);
  if (!phase_v.empty())
    FRINGE_RETURN_IF_ERROR(DecodeDirection(seq, Direction::kVertical, phase_v, grays, opt, scale,
                                           &result->vertical, &result->mask));
  if (!phase_h.empty())
    FRINGE_RETURN_IF_ERROR(DecodeDirection(seq, Direction::kHorizontal, phase_h, grays, opt, scale,
                                           &result->horizontal, &result->mask));
  const DirectionMaps& main = result->vertical.present ? result->vertical : result->horizontal;
  result->texture.create(size, CV_32F);
  result->gamma.create(size, CV_32F);
  result->quality.create(size, CV_32F);
  // One pass: texture I' + I'', γ, quality, and the final mask (every present coordinate finite).
  std::atomic<long> usable{0};
  base::ParallelForRows(size.height, [&](int r0, int r1) {
    long count = 0;
    for (int y = r0; y < r1; ++y) {
      uint8_t* m = result->mask.ptr<uint8_t>(y);
      const float* b = main.bias.ptr<float>(y);
      const float* md = main.modulation.ptr<float>(y);
      float* t = result->texture.ptr<float>(y);
      float* g = result->gamma.ptr<float>(y);
      float* q = result->quality.ptr<float>(y);
      const float* u = result->vertical.present ? result->vertical.coordinate.ptr<float>(y) : nullptr;
      const float* v = result->horizontal.present ? result->horizontal.coordinate.ptr<float>(y) : nullptr;
      for (int x = 0; x < size.width; ++x) {
        bool ok = m[x] != 0;
        if (u && !std::isfinite(u[x])) ok = false;
        if (v && !std::isfinite(v[x])) ok = false;
        const float gamma = b[x] > 0 ? md[x] / b[x] : 0.0f;
        t[x] = b[x] + md[x];
        g[x] = gamma;
        m[x] = ok ? 255 : 0;
        q[x] = ok ? std::min(1.0f, gamma) : 0.0f;
        count += ok;
      }
    }
    usable += count;
  });
  result->valid_fraction = static_cast<double>(usable.load()) / static_cast<double>(size.area());
  if (result->valid_fraction < opt.min_valid_fraction) {
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "no fringe contrast: %.2f%% of pixels usable (need modulation >= %.1f DN, "
                  "gamma >= %.2f, no saturation)",
                  100.0 * result->valid_fraction, opt.min_modulation * scale, opt.min_gamma);
    return Status::NoSignal(buf);
  }
  return Status::Ok();
}

}  // namespace

}  // namespace fringe::decode
