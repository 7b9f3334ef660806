#include "core/decode/decoder.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/base/parallel.h"
#include "core/decode/fast_math.h"
#include "core/decode/graycode.h"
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
  std::vector<cv::Mat> colour;  ///< the BGR captures when they were colour (not rgb_packed)
};

// I' + I'' of each camera channel of a colour-captured phase set (B, G, R), undoing the camera's
// channel mixing with `compensation`.
void ColourTexture(const std::vector<cv::Mat>& bgr, const std::vector<double>& shifts,
                   const ColourCompensation* compensation, cv::Mat* out) {
  const int n = static_cast<int>(bgr.size());
  std::vector<double> c(n), s(n);
  for (int k = 0; k < n; ++k) c[k] = std::cos(shifts[k]), s[k] = std::sin(shifts[k]);
  const cv::Size size = bgr[0].size();
  out->create(size, CV_32FC3);
  cv::Matx33d inverse = cv::Matx33d::eye();
  cv::Vec3d black(0, 0, 0);
  if (compensation) inverse = compensation->mixing.inv(), black = compensation->black;
  base::ParallelForRows(size.height, [&](int r0, int r1) {
    std::vector<double> sum(3), re(3), im(3);
    for (int y = r0; y < r1; ++y) {
      cv::Vec3f* o = out->ptr<cv::Vec3f>(y);
      for (int x = 0; x < size.width; ++x) {
        std::fill(sum.begin(), sum.end(), 0.0);
        std::fill(re.begin(), re.end(), 0.0);
        std::fill(im.begin(), im.end(), 0.0);
        for (int k = 0; k < n; ++k) {
          for (int ch = 0; ch < 3; ++ch) {
            const double v = bgr[k].depth() == CV_16U ? bgr[k].ptr<cv::Vec3w>(y)[x][ch] : bgr[k].ptr<cv::Vec3b>(y)[x][ch];
            sum[ch] += v;
            re[ch] += v * c[k];
            im[ch] += v * s[k];
          }
        }
        cv::Vec3d rgb;  // camera R, G, B
        for (int ch = 0; ch < 3; ++ch)
          rgb[2 - ch] = sum[ch] / n + 2.0 / n * std::hypot(re[ch], im[ch]);
        if (compensation) rgb = inverse * (rgb - black);
        o[x] = cv::Vec3f(static_cast<float>(rgb[2]), static_cast<float>(rgb[1]), static_cast<float>(rgb[0]));
      }
    }
  });
}

// A Gray code alone (no phase-shift set, or DecodeOptions::gray_code_only): each pixel is decoded
// with a confidence per bit and labelled by `options.gray` (graycode.h: P, Q, or the MRF M1/M2);
// the coordinate is the centre of the labelled stripe, u = s·w + (w − 1)/2 for stripe s of width w.
// Without inverses each bit is thresholded at the mean of the all-white and all-black frames,
// which the sequence must then have.
Status DecodeGrayOnly(const PatternSequence& seq, const GroupFrames& gray, const cv::Mat& white, const cv::Mat& black,
                      const DecodeOptions& opt, float scale, DirectionMaps* out, cv::Mat* mask) {
  const PatternGroup& g = *gray.group;
  const char* dir_name = DirectionName(g.direction);
  const bool flats = !white.empty() && !black.empty();
  if (!g.inverse && !flats)
    return Status::BadInput(std::string("Gray code of the ") + dir_name +
                            " fringes has no inverses, so the sequence needs a white and a black frame to threshold it");
  const cv::Size size = gray.frames[0].size();
  const int extent = seq.Extent(g.direction);
  const long stripes = static_cast<long>(std::ceil(extent / g.stripe_px - 1e-9));
  GrayBits bits;
  Status st = DecodeGrayBits(gray.frames, g.bits, g.inverse, g.inverse ? cv::Mat() : white,
                             g.inverse ? cv::Mat() : black, stripes, opt.gray, 255.0 * scale, &bits);
  if (!st.ok()) return st.WithContext(std::string(dir_name) + " Gray code");
  cv::Mat position;
  GrayDecodeSummary& sum = out->gray;
  sum = GrayDecodeSummary{};
  FRINGE_RETURN_IF_ERROR(LabelGrayCode(bits, opt.gray, &position, &sum.label));
  sum.used = true;
  sum.labeling = opt.gray.labeling;
  sum.bits = g.bits;
  sum.rho = bits.rho;
  sum.rho_estimated = bits.rho_estimated;
  sum.required_bits = bits.required_bits;
  sum.pixels = bits.pixels;
  sum.lit = bits.lit;
  sum.sites = bits.site_count;
  sum.confident_fraction = bits.lit > 0 ? static_cast<double>(bits.confident_total) / (static_cast<double>(bits.lit) * g.bits) : 0;
  out->confident_bits = bits.confident_bits;
  out->coordinate.create(size, CV_32F);
  if (opt.gray.refine_edges) {
    // Along the camera's rows for vertical stripes, its columns for horizontal ones.
    RefineStripeEdges(bits, position, g.stripe_px, g.direction == Direction::kVertical, &out->coordinate,
                      &sum.refined);
  }
  std::atomic<long> labelled{0};
  base::ParallelForRows(size.height, [&](int r0, int r1) {
    long n = 0;
    for (int y = r0; y < r1; ++y) {
      const int* s = position.ptr<int>(y);
      float* u = out->coordinate.ptr<float>(y);
      uint8_t* k = mask->ptr<uint8_t>(y);
      for (int x = 0; x < size.width; ++x) {
        const double c = opt.gray.refine_edges ? u[x] : s[x] * g.stripe_px + 0.5 * (g.stripe_px - 1);
        const bool ok = s[x] >= 0 && c >= -0.5 && c <= extent - 0.5;
        u[x] = ok ? static_cast<float>(c) : NAN;
        if (!ok) k[x] = 0;
        n += ok;
      }
    }
    labelled += n;
  });
  sum.labelled = labelled.load();
  sum.unmatched = sum.pixels - sum.labelled;
  out->present = true;
  out->pitch_px = g.stripe_px;
  out->unwrap = UnwrapMethod::kGrayCode;
  out->absolute_method = AbsoluteMethod::kCue;
  out->relative = false;
  out->wrapped.release();
  out->absolute.release();
  out->sets.clear();
  out->regions.release();
  out->region_count = 0;
  out->unwrap_failed.release();
  out->failed_pixels = 0;
  out->report = AbsoluteReport{};
  // I' and I'' (the texture) come from the same pass over the frames as the bits.
  out->bias = bits.bias;
  out->modulation = bits.modulation;
  return Status::Ok();
}

const GroupFrames* FindGroup(const std::vector<GroupFrames>& groups, Direction dir) {
  for (const auto& g : groups)
    if (g.group->direction == dir) return &g;
  return nullptr;
}

// Pixels left out only for lying near a cut (`candidates`: they passed the derivative and the
// curvature checks) come back where they continue a region smoothly: from a neighbour p and the
// next pixel p2 beyond it, both unwrapped in one region, the pixel's phase unwrapped next to p
// must lie within `tolerance` rad of the line through p2 and p (a mixed pixel, a blend of two
// surfaces, does not). A pixel that two regions would take is left out. `passes` rings inwards
// from the unwrapped pixels (restored pixels then serve as p).
void RestoreNearCuts(const cv::Mat& wrapped, const cv::Mat& candidates, double tolerance, int passes,
                     cv::Mat* unwrapped, cv::Mat* regions) {
  const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  for (int pass = 0; pass < passes; ++pass) {
    const cv::Mat u0 = unwrapped->clone(), r0 = regions->clone();
    std::atomic<long> restored{0};
    base::ParallelForRows(wrapped.rows, [&](int y0, int y1) {
      long count = 0;
      for (int y = y0; y < y1; ++y) {
        const uint8_t* c = candidates.ptr<uint8_t>(y);
        for (int x = 0; x < wrapped.cols; ++x) {
          if (!c[x] || r0.at<int>(y, x) >= 0 || !std::isfinite(wrapped.at<float>(y, x))) continue;
          int region = -1;
          bool ambiguous = false;
          double value = NAN, best = tolerance;
          for (int d = 0; d < 4; ++d) {
            const int x1 = x + dx[d], y1p = y + dy[d], x2 = x + 2 * dx[d], y2 = y + 2 * dy[d];
            if (x2 < 0 || y2 < 0 || x2 >= wrapped.cols || y2 >= wrapped.rows) continue;
            const int ra = r0.at<int>(y1p, x1);
            if (ra < 0 || r0.at<int>(y2, x2) != ra) continue;
            const double up = u0.at<float>(y1p, x1), up2 = u0.at<float>(y2, x2);
            const double step = std::remainder(static_cast<double>(wrapped.at<float>(y, x)) - wrapped.at<float>(y1p, x1), 2 * M_PI);
            const double mine = up + step, off = std::abs(mine - (2 * up - up2));
            if (!(off <= tolerance)) continue;
            if (region >= 0 && region != ra) ambiguous = true;
            if (off <= best || region < 0) region = region < 0 ? ra : region, best = std::min(best, off), value = mine;
          }
          if (region < 0 || ambiguous) continue;
          unwrapped->at<float>(y, x) = static_cast<float>(value);
          regions->at<int>(y, x) = region;
          ++count;
        }
      }
      restored += count;
    });
    if (restored == 0) break;
  }
}

Status DecodeDirection(const PatternSequence& seq, Direction dir, std::vector<GroupFrames>& sets,
                       const std::vector<GroupFrames>& grays, const std::vector<GroupFrames>& line_sets,
                       const DecodeOptions& opt, float scale, DirectionMaps* out, cv::Mat* mask) {
  // Coarse to fine.
  std::sort(sets.begin(), sets.end(), [](const GroupFrames& a, const GroupFrames& b) {
    return a.group->pitch_px > b.group->pitch_px;
  });
  const int extent = seq.Extent(dir);
  const char* dir_name = DirectionName(dir);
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
  const GroupFrames* gray = FindGroup(grays, dir);
  const GroupFrames* lines = FindGroup(line_sets, dir);
  const bool has_temporal = sets.front().group->pitch_px >= extent - 1e-9;
  const bool has_gray = gray && sets.size() == 1;
  const bool has_cue = (has_temporal && sets.size() > 1) || has_gray;

  UnwrapMethod unwrap = opt.unwrap;
  if (unwrap == UnwrapMethod::kAuto)
    unwrap = has_temporal ? UnwrapMethod::kTemporal : has_gray ? UnwrapMethod::kGrayCode : UnwrapMethod::kQualityGuided;
  const std::string side = std::string(dir_name) + " fringes";
  if (unwrap == UnwrapMethod::kTemporal && !has_temporal)
    return Status::Unsupported("--unwrap temporal: the " + side + " have no 1-period cue set (pitch = projector " +
                               (dir == Direction::kVertical ? "width" : "height") +
                               "); use --unwrap quality for one fringe set");
  if (unwrap == UnwrapMethod::kGrayCode && !has_gray)
    return Status::Unsupported("--unwrap gray: the " + side + " have no Gray code (or more than one phase set)");
  const bool spatial = unwrap == UnwrapMethod::kQualityGuided || unwrap == UnwrapMethod::kRaster;
  if (!spatial && opt.absolute != AbsoluteMethod::kAuto && opt.absolute != AbsoluteMethod::kCue)
    return Status::InvalidArgument(std::string("--absolute ") + AbsoluteMethodName(opt.absolute) +
                                   " needs spatial unwrapping (--unwrap quality or raster); --unwrap " +
                                   UnwrapMethodName(unwrap) + " is absolute through the cue");
  out->unwrap = unwrap;
  out->relative = false;
  out->report = AbsoluteReport{};
  out->regions.release();
  out->region_count = 0;
  out->failed_pixels = 0;
  out->unwrap_failed.release();

  // The cue's absolute phase (temporal or Gray code), when the sets have one and it is wanted.
  auto cue_absolute = [&](cv::Mat* absolute) -> Status {
    if (has_temporal) {
      // The coarsest set spans the projector in one period, so its phase is absolute.
      if (sets.size() == 1) {
        maps.front().phase.copyTo(*absolute);
        return Status::Ok();
      }
      cv::Mat previous = maps.front().phase;
      for (size_t i = 1; i < sets.size(); ++i) {
        cv::Mat next = i + 1 == sets.size() ? *absolute : cv::Mat();
        UnwrapTemporal(previous, sets[i - 1].group->pitch_px / sets[i].group->pitch_px, maps[i].phase,
                       opt.max_unwrap_residual, &next);
        if (i + 1 == sets.size()) *absolute = next;
        previous = next;
      }
      return Status::Ok();
    }
    if (!gray || sets.size() != 1) {
      return Status::Unsupported("cannot unwrap the " + side + ": add a 1-period cue set (pitch = projector " +
                                 (dir == Direction::kVertical ? "width" : "height") +
                                 ") or a Gray code for a single phase set, or unwrap spatially (--unwrap quality)");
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
    UnwrapWithGrayCode(maps.back().phase, stripe, absolute);
    return Status::Ok();
  };

  cv::Mat& absolute = out->absolute;
  AbsoluteReport& report = out->report;
  if (!spatial) {
    FRINGE_RETURN_IF_ERROR(cue_absolute(&absolute));
    out->absolute_method = AbsoluteMethod::kCue;
    report.method = AbsoluteMethod::kCue;
  } else {
    const PhaseMaps& fm = maps.back();
    SpatialUnwrapOptions so = opt.spatial;
    so.method = unwrap == UnwrapMethod::kRaster ? SpatialMethod::kRaster : SpatialMethod::kQualityGuided;
    cv::Mat domain, near_cut;
    if (so.method == SpatialMethod::kQualityGuided) {
      // Valid pixels, cut at discontinuities: there the derivative is far above any fringe slope.
      const cv::Mat q = PhaseDerivativeQuality(fm.phase, *mask);
      domain = *mask & (q <= opt.max_phase_derivative);  // NaN compares false: invalid stays out
      // A depth edge can jump by nearly a whole fringe, which no derivative shows; the change of
      // slope across it does (jump lines are such changes by design, so not for them).
      if (opt.max_phase_curvature > 0 && !finest.HasJumps())
        domain &= ~(PhaseCurvature(fm.phase, domain) > opt.max_phase_curvature);
      if (opt.edge_erosion_px > 0) {
        const cv::Mat cut = *mask & ~domain;
        cv::Mat near;
        const int k = 2 * opt.edge_erosion_px + 1;
        cv::dilate(cut, near, cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(k, k)));
        near_cut = domain & near;
        domain &= ~near;
      }
    }
    // Raster: an empty mask, every pixel with a phase is on its path.
    SpatialUnwrapResult sr;
    FRINGE_RETURN_IF_ERROR(UnwrapSpatial(fm.phase, domain, so, &sr).WithContext(
        std::string("spatial unwrapping (") + UnwrapMethodName(unwrap) + ") of the " + side));
    // The pixels near a cut that continue their surface smoothly come back (the erosion is for
    // mixed pixels, and most pixels near a depth edge are not).
    if (!near_cut.empty() && opt.max_phase_curvature > 0)
      RestoreNearCuts(fm.phase, near_cut, opt.max_phase_curvature, opt.edge_erosion_px, &sr.unwrapped, &sr.regions);
    cv::Mat relative = sr.unwrapped;
    relative.setTo(NAN, *mask == 0);
    out->regions = sr.regions;
    out->region_count = static_cast<int>(sr.region_list.size());
    out->unwrap_failed = sr.failed & *mask;
    out->failed_pixels = cv::countNonZero(out->unwrap_failed);

    // Which reference fixes each region's 2π·k.
    const bool has_markers = finest.HasMarkers(), has_jumps = finest.HasJumps(), has_lines = lines != nullptr;
    AbsoluteMethod method = opt.absolute;
    if (method == AbsoluteMethod::kAuto) {
      if (has_markers && opt.rig) method = AbsoluteMethod::kMarkers;
      else if (has_jumps) method = AbsoluteMethod::kPhaseJump;
      else if (has_lines) method = AbsoluteMethod::kCenterline;
      else if (has_cue) method = AbsoluteMethod::kCue;
      else method = AbsoluteMethod::kNone;
      if (has_markers && !opt.rig)
        report.notes.push_back("the " + side + " carry markers, but without a calibration (the rig) they cannot be "
                               "placed on their epipolar curves; " +
                               (method == AbsoluteMethod::kNone ? std::string("the phase stays relative")
                                                                : std::string("using ") + AbsoluteMethodName(method)));
    }
    report.method = method;
    out->absolute_method = method;
    std::vector<TurnVote> votes;
    int min_votes = opt.references.min_line_votes;
    const std::string what = std::string("--absolute ") + AbsoluteMethodName(method) + ": ";
    switch (method) {
      case AbsoluteMethod::kNone:
        break;
      case AbsoluteMethod::kCue: {
        if (!has_cue)
          return Status::Unsupported(what + "the " + side + " have no cue (a 1-period set or a Gray code)");
        cv::Mat cue;
        FRINGE_RETURN_IF_ERROR(cue_absolute(&cue));
        CueVotes(cue, relative, &votes);
        break;
      }
      case AbsoluteMethod::kMarkers:
        if (!has_markers)
          return Status::Unsupported(what + "sequence.json describes no markers in the finest " + side + " set");
        if (!opt.rig)
          return Status::Unsupported(what + "the markers are searched along their epipolar curves, which needs the "
                                            "calibration of the camera and projector (--calib)");
        FRINGE_RETURN_IF_ERROR(MarkerVotes(DataModulation(fm), fm.phase, relative, *mask, finest, *opt.rig,
                                           opt.references, &votes, &report));
        min_votes = 1;
        break;
      case AbsoluteMethod::kPhaseJump:
        if (!has_jumps)
          return Status::Unsupported(what + "sequence.json describes no jump_positions_px in the finest " + side + " set");
        PhaseJumpVotes(fm.phase, relative, *mask, finest, opt.references, &votes, &report);
        break;
      case AbsoluteMethod::kCenterline:
        if (!has_lines)
          return Status::Unsupported(what + "sequence.json describes no reference-line image (a \"lines\" set) for the " + side);
        LineVotes(lines->frames[0], fm.bias, fm.modulation, fm.phase, relative, *mask, *lines->group, finest,
                  opt.references, &votes, &report);
        break;
      case AbsoluteMethod::kAuto: break;
    }
    if (method == AbsoluteMethod::kNone) {
      relative.copyTo(absolute);
      out->relative = true;
    } else {
      Status resolved = ResolveRegionTurns(relative, out->regions, out->region_count, votes, min_votes,
                                           opt.references.min_vote_share, &report, &absolute);
      if (method == AbsoluteMethod::kMarkers) ReseedSplitRegions(fm.phase, fm.modulation, relative, out->regions, votes, opt.edge_erosion_px, &report, &absolute, &resolved);
      FRINGE_RETURN_IF_ERROR(resolved);
      if (has_jumps) RemovePhaseJumps(finest, &absolute, opt.max_phase_derivative, &maps.back().modulation);
    }
  }
  out->present = true;
  out->pitch_px = finest.pitch_px;
  out->wrapped = maps.back().phase;
  out->modulation = maps.back().modulation;
  out->bias = maps.back().bias;
  if (out->relative) {
    // An unknown shift: no projector range to check against.
    out->coordinate.create(absolute.size(), CV_32F);
    absolute.convertTo(out->coordinate, CV_32F, finest.pitch_px / (2.0 * M_PI));
  } else {
    PhaseToProjectorCoordinate(absolute, finest.pitch_px, extent, &out->coordinate);
  }
  return Status::Ok();
}

}  // namespace

bool HasAbsoluteReference(const PatternSequence& seq) {
  for (auto dir : {Direction::kVertical, Direction::kHorizontal}) {
    bool phase = false, reference = false;
    for (const auto& g : seq.groups) {
      if (g.direction != dir) continue;
      if (g.type == GroupType::kPhaseShift) {
        phase = true;
        reference |= g.HasJumps() || g.HasMarkers() || g.pitch_px >= seq.Extent(dir) - 1e-9;
      }
      reference |= g.type == GroupType::kGrayCode || g.type == GroupType::kLines;
    }
    if (phase && !reference) return false;
  }
  return true;
}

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
  if (!(max_phase_derivative > 0)) return fail("max_phase_derivative: must be > 0");
  if (edge_erosion_px < 0 || edge_erosion_px > 16) return fail("edge_erosion_px: must be in [0, 16]");
  std::string inner;
  if (colour && !colour->Check(&inner)) {
    if (why) *why = "colour: " + inner;
    return false;
  }
  if (!gray.Check(&inner)) {
    if (why) *why = "gray: " + inner;
    return false;
  }
  if (!spatial.Check(&inner) || !references.Check(&inner)) {
    if (why) *why = inner;
    return false;
  }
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
  std::vector<GroupFrames> phase_v, phase_h, grays, line_sets;
  cv::Mat white, black;  // the first all-white and all-black frames, if any
  size_t next = 0;
  for (const auto& g : seq.groups) {
    GroupFrames gf;
    gf.group = &g;
    if (g.rgb_packed && g.files.size() == 1) {
      const cv::Mat& colour = frames[next++];
      if (colour.channels() != 3)
        return Status::BadInput("frame " + std::to_string(next - 1) + ": rgb_packed set needs a colour image");
      SplitRgbPacked(colour, opt.colour ? &*opt.colour : nullptr, opt.saturation_level, &gf.frames);
    } else {
      for (int k = 0; k < g.FrameCount(); ++k) {
        cv::Mat f = frames[next++];
        if (f.channels() == 3) {
          if (g.type == GroupType::kPhaseShift && !g.rgb_packed) gf.colour.push_back(f);
          // A pixel with one channel clipped is saturated, though its grey may not be: it is
          // made full scale so that the saturation test drops it.
          const double full = f.depth() == CV_16U ? 65535.0 : 255.0;
          const double level = opt.saturation_level > 0 ? std::min(opt.saturation_level, full) : full;
          std::vector<cv::Mat> channels;
          cv::split(f, channels);
          const cv::Mat clipped = cv::max(cv::max(channels[0], channels[1]), channels[2]) >= level;
          cv::cvtColor(f, f, cv::COLOR_BGR2GRAY);
          f.setTo(cv::Scalar(full), clipped);
        }
        else if (f.channels() != 1)
          return Status::BadInput("frame " + std::to_string(next - 1) + ": unsupported channel count");
        gf.frames.push_back(f);
      }
      if (g.rgb_packed && g.channel_order != "rgb") {
        // Three grey captures in the projector's channel order: put them in R, G, B order.
        std::vector<cv::Mat> ordered(3);
        for (int k = 0; k < 3; ++k) ordered[g.channel_order[k] == 'r' ? 0 : g.channel_order[k] == 'g' ? 1 : 2] = gf.frames[k];
        gf.frames = ordered;
      }
    }
    if (g.type == GroupType::kPhaseShift) {
      (g.direction == Direction::kVertical ? phase_v : phase_h).push_back(gf);
    } else if (g.type == GroupType::kGrayCode) {
      grays.push_back(gf);
    } else if (g.type == GroupType::kLines) {
      line_sets.push_back(gf);
    } else if (g.type == GroupType::kWhite && white.empty() && !gf.frames.empty()) {
      white = gf.frames[0];
    } else if (g.type == GroupType::kBlack && black.empty() && !gf.frames.empty()) {
      black = gf.frames[0];
    }
  }
  if (opt.gray_code_only) {
    if (grays.empty()) return Status::BadInput("Gray-code decoding: the sequence has no gray_code group");
    phase_v.clear();
    phase_h.clear();
  }
  const bool gray_only = phase_v.empty() && phase_h.empty();
  if (gray_only && grays.empty()) return Status::BadInput("sequence has no phase-shift set and no Gray code");

  result->vertical.present = result->horizontal.present = false;
  result->full_scale = depth == CV_16U ? 65535.0 : 255.0;
  result->mask.create(size, CV_8U);
  result->mask.setTo(255);
  if (gray_only) {
    for (const GroupFrames& g : grays) {
      DirectionMaps* d = g.group->direction == Direction::kVertical ? &result->vertical : &result->horizontal;
      if (d->present) continue;  // the first Gray code of a direction
      FRINGE_RETURN_IF_ERROR(DecodeGrayOnly(seq, g, white, black, opt, scale, d, &result->mask));
    }
  }
  if (!phase_v.empty())
    FRINGE_RETURN_IF_ERROR(DecodeDirection(seq, Direction::kVertical, phase_v, grays, line_sets, opt, scale,
                                           &result->vertical, &result->mask));
  if (!phase_h.empty())
    FRINGE_RETURN_IF_ERROR(DecodeDirection(seq, Direction::kHorizontal, phase_h, grays, line_sets, opt, scale,
                                           &result->horizontal, &result->mask));
  const DirectionMaps& main = result->vertical.present ? result->vertical : result->horizontal;
  {
    const std::vector<GroupFrames>& sets = result->vertical.present ? phase_v : phase_h;
    if (!sets.empty() && !sets.back().colour.empty() && sets.back().colour.size() == sets.back().frames.size()) {
      const GroupFrames& fine = sets.back();
      const PatternGroup& g = *fine.group;
      ColourTexture(fine.colour, g.shifts_rad.empty() ? UniformShifts(g.steps) : g.shifts_rad,
                    opt.colour ? &*opt.colour : nullptr, &result->colour_texture);
    } else {
      result->colour_texture.release();
    }
  }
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
