#include "core/pipeline/options_schema.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/base/check.h"

namespace fringe::pipeline {
namespace {

using base::Status;

std::string Num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}
std::string Num(long long v) { return std::to_string(v); }
std::string Bool(bool v) { return v ? "true" : "false"; }

bool ParseDouble(const std::string& text, double* out) {
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, *out);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(*out);
}
bool ParseInt(const std::string& text, long long* out) {
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, *out);
  return r.ec == std::errc() && r.ptr == end;
}
bool ParseBool(const std::string& text, bool* out) {
  if (text == "true" || text == "1" || text == "on" || text == "yes") return *out = true, true;
  if (text == "false" || text == "0" || text == "off" || text == "no") return *out = false, true;
  return false;
}

// "X,Y,W,H" (empty: the whole image) and "X,Y" ("-1,-1": none).
bool ParseInts(const std::string& text, size_t n, std::vector<int>* out) {
  out->clear();
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    long long v = 0;
    if (!ParseInt(part, &v) || v < -1 || v > 1 << 20) return false;
    out->push_back(static_cast<int>(v));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out->size() == n;
}

// "a | b | c", "a, b, c" or "a|b|c" -> {a, b, c}.
std::vector<std::string> Names(const std::string& list, const char* = nullptr) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    const size_t b = cur.find_first_not_of(' '), e = cur.find_last_not_of(' ');
    if (b != std::string::npos) out.push_back(cur.substr(b, e - b + 1));
    cur.clear();
  };
  for (char c : list) {
    if (c == '|' || c == ',') flush();
    else cur += c;
  }
  flush();
  return out;
}

// Each option's accessors are captureless lambdas (function pointers) over one field.
#define FRINGE_NUM(FIELD)                                                                   \
  [](const ScanSettings& s) { return Num(s.FIELD); },                                       \
      [](const std::string& t, ScanSettings* s) {                                           \
        double v = 0;                                                                       \
        ParseDouble(t, &v);                                                                 \
        s->FIELD = static_cast<decltype(s->FIELD)>(v);                                      \
      }
#define FRINGE_INT(FIELD)                                                                   \
  [](const ScanSettings& s) { return Num(static_cast<long long>(s.FIELD)); },               \
      [](const std::string& t, ScanSettings* s) {                                           \
        long long v = 0;                                                                    \
        ParseInt(t, &v);                                                                    \
        s->FIELD = static_cast<decltype(s->FIELD)>(v);                                      \
      }
#define FRINGE_BOOL(FIELD)                                                                  \
  [](const ScanSettings& s) { return Bool(s.FIELD); },                                      \
      [](const std::string& t, ScanSettings* s) {                                           \
        bool v = false;                                                                     \
        ParseBool(t, &v);                                                                   \
        s->FIELD = v;                                                                       \
      }

std::vector<OptionSpec> MakeSchema() {
  using T = OptionType;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<OptionSpec> o;
  auto add = [&](OptionSpec spec) { o.push_back(std::move(spec)); };
  std::vector<std::string> methods;
  for (const auto& m : reconstruct::Methods()) methods.push_back(m.name);

  // --- decode: which pixels count ---
  add({"decode.min_modulation", "--min-modulation", "Min. modulation", T::kDouble, "decode", "DN", 0, 65535, {},
       "minimum modulation I'' (8-bit DN, scaled x257 for 16-bit frames)", FRINGE_NUM(scan.decode.min_modulation)});
  add({"decode.min_gamma", "--min-gamma", "Min. γ", T::kDouble, "decode", "", 0, 1, {},
       "minimum data modulation gamma = I''/I'", FRINGE_NUM(scan.decode.min_gamma)});
  add({"decode.saturation_level", "--saturation-level", "Saturation level", T::kDouble, "decode", "DN", 0, 65535, {},
       "pixels at or above this level in a frame are invalid (0: the frame type's maximum)",
       FRINGE_NUM(scan.decode.saturation_level)});
  add({"decode.min_valid_fraction", "--min-valid-fraction", "Min. valid fraction", T::kDouble, "decode", "", 0, 1, {},
       "below this fraction of usable pixels the decode fails with 'no fringe contrast'",
       FRINGE_NUM(scan.decode.min_valid_fraction)});
  add({"decode.gray_code_only", "--gray-code-only", "Gray code alone", T::kBool, "decode", "", 0, 0, {},
       "decode the Gray codes alone, ignoring any phase-shift sets", FRINGE_BOOL(scan.decode.gray_code_only)});

  // --- unwrap: fringe order and absolute phase ---
  add({"decode.unwrap", "--unwrap", "Unwrapping", T::kChoice, "unwrap", "", 0, 0, Names(decode::UnwrapMethodNames(), ", "),
       "fringe order (auto: temporal or gray when the sequence has a cue, else quality-guided spatial)",
       [](const ScanSettings& s) { return std::string(decode::UnwrapMethodName(s.scan.decode.unwrap)); },
       [](const std::string& t, ScanSettings* s) { decode::ParseUnwrapMethod(t, &s->scan.decode.unwrap); }});
  add({"decode.absolute", "--absolute", "Absolute phase", T::kChoice, "unwrap", "", 0, 0,
       Names(decode::AbsoluteMethodNames(), ", "),
       "absolute phase of spatially unwrapped fringes (auto: what the sequence describes; none: accept an unknown "
       "offset per region)",
       [](const ScanSettings& s) { return std::string(decode::AbsoluteMethodName(s.scan.decode.absolute)); },
       [](const std::string& t, ScanSettings* s) { decode::ParseAbsoluteMethod(t, &s->scan.decode.absolute); }});
  add({"decode.max_unwrap_residual", "--max-unwrap-residual", "Max. unwrap residual", T::kDouble, "unwrap", "rad", 0.01,
       3.14159, {}, "largest accepted coarse-to-fine disagreement in temporal unwrapping",
       FRINGE_NUM(scan.decode.max_unwrap_residual)});
  add({"decode.gray_min_contrast", "--gray-min-contrast", "Gray-code min. contrast", T::kDouble, "unwrap", "DN", 0, 65535,
       {}, "minimum |bit - inverse| for a Gray-code bit of a cue to count (8-bit DN, scaled for 16-bit)",
       FRINGE_NUM(scan.decode.gray_min_contrast)});
  add({"decode.max_phase_derivative", "--max-phase-derivative", "Max. phase derivative", T::kDouble, "unwrap", "rad/px",
       1e-6, 100, {}, "quality-guided: a phase derivative above this is a discontinuity, not fringe",
       FRINGE_NUM(scan.decode.max_phase_derivative)});
  add({"decode.max_phase_curvature", "--max-phase-curvature", "Max. phase curvature", T::kDouble, "unwrap", "rad", 0, 100,
       {}, "quality-guided: a wrapped second difference above this is a depth edge (0: off)",
       FRINGE_NUM(scan.decode.max_phase_curvature)});
  add({"decode.edge_erosion_px", "--edge-erosion", "Edge erosion", T::kInt, "unwrap", "px", 0, 16, {},
       "quality-guided: pixels this close to a cut discontinuity are left out (restored where they continue a region)",
       FRINGE_INT(scan.decode.edge_erosion_px)});
  add({"decode.spatial.bins", "--spatial-bins", "Quality buckets", T::kInt, "unwrap", "", 1, 65536, {},
       "quality-guided unwrapping: quality buckets", FRINGE_INT(scan.decode.spatial.bins)});
  add({"decode.spatial.min_region_pixels", "--min-region-pixels", "Min. region", T::kInt, "unwrap", "px", 1, 1 << 28, {},
       "spatial unwrapping: smaller regions stay invalid", FRINGE_INT(scan.decode.spatial.min_region_pixels)});
  add({"decode.spatial.all_regions", "--all-regions", "All regions", T::kBool, "unwrap", "", 0, 0, {},
       "spatial unwrapping: unwrap every region (false: only the one holding the start pixel, else the largest)",
       FRINGE_BOOL(scan.decode.spatial.all_regions)});
  add({"decode.spatial.reference", "--unwrap-start", "Unwrap start", T::kText, "unwrap", "px", 0, 0, {},
       "spatial unwrapping: start pixel X,Y (-1,-1: each region's best pixel)",
       [](const ScanSettings& s) {
         const cv::Point& p = s.scan.decode.spatial.reference;
         return std::to_string(p.x) + "," + std::to_string(p.y);
       },
       [](const std::string& t, ScanSettings* s) {
         std::vector<int> v;
         ParseInts(t, 2, &v);
         s->scan.decode.spatial.reference = cv::Point(v[0], v[1]);
       }});

  // --- references: markers, lines, phase jumps ---
  add({"decode.references.search_window", "--search-window", "Search window", T::kText, "references", "px", 0, 0, {},
       "camera region searched for markers and lines: X,Y,W,H (empty: the whole image)",
       [](const ScanSettings& s) {
         const cv::Rect& r = s.scan.decode.references.search_window;
         if (r.empty()) return std::string();
         return std::to_string(r.x) + "," + std::to_string(r.y) + "," + std::to_string(r.width) + "," +
                std::to_string(r.height);
       },
       [](const std::string& t, ScanSettings* s) {
         std::vector<int> v;
         s->scan.decode.references.search_window =
             t.empty() || !ParseInts(t, 4, &v) ? cv::Rect() : cv::Rect(v[0], v[1], v[2], v[3]);
       }});
  add({"decode.references.line_tolerance_rad", "--line-tolerance", "Line tolerance", T::kDouble, "references", "rad", 1e-6,
       3.14159, {}, "|phase at a found line - the line's phase| accepted",
       FRINGE_NUM(scan.decode.references.line_tolerance_rad)});
  add({"decode.references.min_line_votes", "--min-line-votes", "Min. line votes", T::kInt, "references", "px", 1, 1 << 24,
       {}, "line/jump pixels a region needs to take an offset from them",
       FRINGE_INT(scan.decode.references.min_line_votes)});
  add({"decode.references.min_vote_share", "--min-vote-share", "Min. vote share", T::kDouble, "references", "", 0.501, 1, {},
       "share of a region's votes its chosen fringe order must have", FRINGE_NUM(scan.decode.references.min_vote_share)});
  add({"decode.references.marker_min_dip", "--marker-min-dip", "Marker min. dip", T::kDouble, "references", "", 1e-6, 0.999999, {},
       "gamma dip a marker must show", FRINGE_NUM(scan.decode.references.marker_min_dip)});
  add({"decode.references.marker_min_ratio", "--marker-min-ratio", "Marker min. ratio", T::kDouble, "references", "", 1,
       1e6, {}, "a marker's dip / the best dip elsewhere on its epipolar curve",
       FRINGE_NUM(scan.decode.references.marker_min_ratio)});
  add({"decode.references.depth_min_mm", "--depth-min", "Marker search from", T::kDouble, "references", "mm", 1e-3, 1e7,
       {}, "marker search along epipolar curves: nearest projector depth",
       FRINGE_NUM(scan.decode.references.depth_min_mm)});
  add({"decode.references.depth_max_mm", "--depth-max", "Marker search to", T::kDouble, "references", "mm", 1e-3, 1e7, {},
       "marker search along epipolar curves: farthest projector depth", FRINGE_NUM(scan.decode.references.depth_max_mm)});

  // --- graycode: a Gray code alone (Tardif & Roy) ---
  add({"decode.gray.labeling", "--mrf", "Labelling", T::kChoice, "graycode", "", 0, 0, Names(decode::GrayLabelingNames(), ", "),
       "Gray code alone: none (raw codes, P), filter (5x5 low-pass, Q), m1 or m2 (the MRF with confidence model M1/M2)",
       [](const ScanSettings& s) { return std::string(decode::GrayLabelingName(s.scan.decode.gray.labeling)); },
       [](const std::string& t, ScanSettings* s) { decode::ParseGrayLabeling(t, &s->scan.decode.gray.labeling); }});
  add({"decode.gray.k_c", "--kc", "Confident bit k_c", T::kDouble, "graycode", "", 1e-6, 0.999999, {},
       "a bit is confident when |bit - inverse| > k_c x contrast", FRINGE_NUM(scan.decode.gray.k_c)});
  add({"decode.gray.k_r", "--kr", "Lit pixel k_r", T::kDouble, "graycode", "DN", 0, 254, {},
       "a pixel sees the projector when its contrast > k_r (8-bit DN, scaled for 16-bit)", FRINGE_NUM(scan.decode.gray.k_r)});
  add({"decode.gray.rho", "--rho", "ρ", T::kDouble, "graycode", "px", 0, 1e4, {},
       "camera pixels per projector stripe for the validity rule (0: estimated from the data)",
       FRINGE_NUM(scan.decode.gray.rho)});
  add({"decode.gray.margin", "--margin", "Margin ε", T::kInt, "graycode", "bits", 0, 4, {},
       "confident bits a pixel may lack beyond those rho cannot resolve", FRINGE_INT(scan.decode.gray.margin)});
  add({"decode.gray.xi", "--xi", "Smoothness ξ", T::kDouble, "graycode", "", 0, 1e6, {}, "MRF smoothness weight xi",
       FRINGE_NUM(scan.decode.gray.xi)});
  add({"decode.gray.smoothness", "--smoothness", "Smoothness", T::kChoice, "graycode", "", 0, 0, {"l1", "l2"},
       "MRF smoothness term",
       [](const ScanSettings& s) {
         return std::string(s.scan.decode.gray.smoothness == decode::GraySmoothness::kL2 ? "l2" : "l1");
       },
       [](const std::string& t, ScanSettings* s) {
         s->scan.decode.gray.smoothness = t == "l2" ? decode::GraySmoothness::kL2 : decode::GraySmoothness::kL1;
       }});
  add({"decode.gray.stall_iterations", "--mrf-stall", "ICM stall", T::kInt, "graycode", "", 1, 1000, {},
       "ICM stops after this many iterations without a lower energy", FRINGE_INT(scan.decode.gray.stall_iterations)});
  add({"decode.gray.max_iterations", "--mrf-iterations", "ICM iterations", T::kInt, "graycode", "", 1, 100000, {},
       "and in any case after this many", FRINGE_INT(scan.decode.gray.max_iterations)});
  add({"decode.gray.seed", "--mrf-seed", "ICM seed", T::kInt, "graycode", "", 0, 2147483647.0, {},
       "seed of ICM's random visiting order", FRINGE_INT(scan.decode.gray.seed)});
  add({"decode.gray.refine_edges", "--refine-edges", "Refine by stripe edges", T::kBool, "graycode", "", 0, 0, {},
       "refine each pixel inside its stripe from the stripe edges (false: the stripe's centre)",
       FRINGE_BOOL(scan.decode.gray.refine_edges)});

  // --- triangulation ---
  add({"triangulation.method", "--method", "Method", T::kChoice, "triangulation", "", 0, 0, methods,
       "triangulation method (reconstruct::Methods())",
       [](const ScanSettings& s) { return std::string(reconstruct::MethodName(s.scan.triangulation.method)); },
       [](const std::string& t, ScanSettings* s) { reconstruct::ParseMethod(t, &s->scan.triangulation.method); }});
  add({"triangulation.min_depth_mm", "--min-depth", "Min. depth", T::kDouble, "triangulation", "mm", 1e-6, 1e9, {},
       "points nearer than this are dropped", FRINGE_NUM(scan.triangulation.min_depth_mm)});
  add({"triangulation.max_depth_mm", "--max-depth", "Max. depth", T::kDouble, "triangulation", "mm", 1e-6, 1e9, {},
       "points farther than this are dropped", FRINGE_NUM(scan.triangulation.max_depth_mm)});
  add({"triangulation.compute_normals", "--normals", "Normals", T::kBool, "triangulation", "", 0, 0, {},
       "normals from the organized grid, facing the camera", FRINGE_BOOL(scan.triangulation.compute_normals)});
  add({"triangulation.normal_max_gap", "--normal-max-gap", "Normal max. gap", T::kDouble, "triangulation", "footprints",
       0, 1e6, {}, "normals only where the 4 grid neighbours lie within this many pixel footprints",
       FRINGE_NUM(scan.triangulation.normal_max_gap)});
  add({"triangulation.iterations", "--iterations", "Iterations", T::kInt, "triangulation", "", 1, 20, {},
       "iterative method: re-projections of v^p", FRINGE_INT(scan.triangulation.iterations)});

  // --- filter ---
  add({"filter.enabled", "--filter-outliers", "Remove outliers", T::kBool, "filter", "", 0, 0, {},
       "statistical outlier removal after triangulation", FRINGE_BOOL(scan.filter_outliers)});
  add({"filter.neighbours", "--outlier-neighbours", "Outlier neighbours", T::kInt, "filter", "", 1, 24, {},
       "k neighbours of the statistical outlier test", FRINGE_INT(scan.outliers.neighbours)});
  add({"filter.std_ratio", "--outlier-std-ratio", "Outlier σ ratio", T::kDouble, "filter", "", 1e-3, 1e6, {},
       "a point whose mean neighbour distance exceeds the mean by this many sigmas is removed",
       FRINGE_NUM(scan.outliers.std_ratio)});

  // --- mesh ---
  add({"mesh.enabled", "--make-mesh", "Mesh", T::kBool, "mesh", "", 0, 0, {}, "mesh the organized cloud",
       FRINGE_BOOL(scan.make_mesh)});
  add({"mesh.max_edge_factor", "--max-edge-factor", "Max. edge", T::kDouble, "mesh", "footprints", 1e-3, 1e6, {},
       "longest triangle edge in pixel footprints (Z/f): longer ones bridge a depth edge",
       FRINGE_NUM(scan.meshing.max_edge_factor)});
  add({"mesh.max_edge_mm", "--max-edge-mm", "Max. edge (mm)", T::kDouble, "mesh", "mm", 1e-6, 1e12, {},
       "and never longer than this", FRINGE_NUM(scan.meshing.max_edge_mm)});
  add({"mesh.focal_px", "--mesh-focal", "Focal length", T::kDouble, "mesh", "px", 0, 1e7, {},
       "focal length of the footprints (0: the calibration's)", FRINGE_NUM(scan.meshing.focal_px)});
  add({"mesh.drop_unused_vertices", "--drop-unused-vertices", "Drop unused vertices", T::kBool, "mesh", "", 0, 0, {},
       "leave out points no triangle uses", FRINGE_BOOL(scan.meshing.drop_unused_vertices)});

  // --- stereo: two cameras ---
  add({"stereo.phase.epipolar_band_px", "--phase-band", "Epipolar band (two phases)", T::kDouble, "stereo", "px", 0.1, 50,
       {}, "two phases: full width of the band searched around the epipolar curve",
       FRINGE_NUM(scan.stereo_phase.epipolar_band_px)});
  add({"stereo.phase.consistency_px", "--consistency", "Left-right check", T::kDouble, "stereo", "px", 1e-3, 20, {},
       "two phases: left-right round trip tolerance", FRINGE_NUM(scan.stereo_phase.consistency_px)});
  add({"stereo.phase.max_ray_gap_mm", "--max-ray-gap", "Max. ray gap", T::kDouble, "stereo", "mm", 1e-3, 1e4, {},
       "two phases: the two rays must pass this close", FRINGE_NUM(scan.stereo_phase.max_ray_gap_mm)});
  add({"stereo.phase.inverse_max_edge_px", "--inverse-max-edge", "Inverse map max. edge", T::kDouble, "stereo", "px", 0,
       1e4, {}, "inverse projector map: longest quad edge (0: 4 x the median + 1 projector pixel)",
       FRINGE_NUM(scan.stereo_phase.inverse.max_edge_px)});
  add({"stereo.phase.inverse_min_area_px2", "--inverse-min-area", "Inverse map min. area", T::kDouble, "stereo", "px²", 0,
       1e6, {}, "inverse projector map: smaller quads are degenerate", FRINGE_NUM(scan.stereo_phase.inverse.min_area_px2)});
  add({"stereo.visibility.epipolar_band_px", "--visibility-band", "Epipolar band (visibility)", T::kDouble, "stereo", "px",
       0.1, 50, {}, "visibility-modulated: full height of the strip searched",
       FRINGE_NUM(scan.stereo_visibility.epipolar_band_px)});
  add({"stereo.visibility.sigma_epipolar_px", "--sigma-epipolar", "σ epipolar", T::kDouble, "stereo", "px", 1e-6, 1e3, {},
       "visibility-modulated: weight of the epipolar distance in the cost",
       FRINGE_NUM(scan.stereo_visibility.sigma_epipolar_px)});
  add({"stereo.visibility.sigma_gamma", "--sigma-gamma", "σ γ", T::kDouble, "stereo", "", 1e-6, 10, {},
       "visibility-modulated: weight of the gamma difference in the cost", FRINGE_NUM(scan.stereo_visibility.sigma_gamma)});
  add({"stereo.visibility.max_gamma_difference", "--max-gamma-difference", "Max. γ difference", T::kDouble, "stereo", "",
       1e-6, 1, {}, "visibility-modulated: a match whose gamma differs more is refused",
       FRINGE_NUM(scan.stereo_visibility.max_gamma_difference)});
  add({"stereo.visibility.max_ray_gap_mm", "--visibility-max-ray-gap", "Max. ray gap (visibility)", T::kDouble, "stereo",
       "mm", 1e-3, 1e4, {}, "visibility-modulated: the two rays must pass this close",
       FRINGE_NUM(scan.stereo_visibility.max_ray_gap_mm)});
  add({"stereo.visibility.max_back_match_px", "--max-back-match", "Max. back match", T::kDouble, "stereo", "px", 1e-3, 10,
       {}, "visibility-modulated: the right match, matched back, must land this close to the left pixel",
       FRINGE_NUM(scan.stereo_visibility.max_back_match_px)});

  // --- sync: the waits after each pattern (devices/sync.h) ---
  add({"sync.latency_ms", "--latency-ms", "Latency", T::kDouble, "sync", "ms", 0, 10000, {},
       "measured projector->camera delay (fringe latency): the wait before each capture",
       FRINGE_NUM(sync.latency_ms)});
  add({"sync.settle_ms", "--settle-ms", "Settle", T::kDouble, "sync", "ms", 0, 10000, {},
       "extra wait after the latency (the projector's own fade)", FRINGE_NUM(sync.settle_ms)});
  add({"sync.check_frames", "--check-frames", "Check frames", T::kBool, "sync", "", 0, 0, {},
       "check each captured frame against the pattern it must show; retake one that shows the pattern before",
       FRINGE_BOOL(scan.frame_check.enabled)});
  add({"sync.retake_wait_ms", "--retake-wait-ms", "Retake wait", T::kDouble, "sync", "ms", 0, 10000, {},
       "extra wait before a frame is retaken (it must be longer than any projector's delay)",
       FRINGE_NUM(scan.frame_check.retake_wait_ms)});
  (void)inf;
  return o;
}

#undef FRINGE_NUM
#undef FRINGE_INT
#undef FRINGE_BOOL

// The range as text: "[0, 65535]".
std::string RangeText(const OptionSpec& o) { return "[" + Num(o.min) + ", " + Num(o.max) + "]"; }

}  // namespace

const char* OptionTypeName(OptionType t) {
  switch (t) {
    case OptionType::kBool: return "bool";
    case OptionType::kInt: return "int";
    case OptionType::kDouble: return "double";
    case OptionType::kChoice: return "choice";
    case OptionType::kText: return "text";
  }
  return "?";
}

std::string OptionSpec::Default() const { return get(ScanSettings{}); }

std::string OptionSpec::LongHelp() const {
  std::string s = help;
  if (!unit.empty()) s += " (" + unit + ")";
  if (type == OptionType::kInt || type == OptionType::kDouble) s += " " + RangeText(*this);
  if (type == OptionType::kChoice) {
    std::string c;
    for (const auto& x : choices) c += (c.empty() ? "" : ", ") + x;
    s += " {" + c + "}";
  }
  const std::string d = Default();
  return s + "; default " + (d.empty() ? std::string("none") : d);
}

const std::vector<OptionSpec>& ScanOptionSchema() {
  static const std::vector<OptionSpec> schema = MakeSchema();
  return schema;
}

const OptionSpec* FindOption(const std::string& name) {
  for (const auto& o : ScanOptionSchema())
    if (o.name == name) return &o;
  return nullptr;
}

Status SetOption(const std::string& name, const std::string& text, ScanSettings* s) {
  const OptionSpec* o = FindOption(name);
  if (!o) return Status::InvalidArgument(name + ": no such option (fringe options lists them)");
  auto bad = [&](const std::string& expected) {
    return Status::InvalidArgument(name + ": '" + text + "' is not " + expected);
  };
  switch (o->type) {
    case OptionType::kBool: {
      bool v = false;
      if (!ParseBool(text, &v)) return bad("true or false");
      break;
    }
    case OptionType::kInt: {
      long long v = 0;
      if (!ParseInt(text, &v) || v < o->min || v > o->max) return bad("a whole number in " + RangeText(*o));
      break;
    }
    case OptionType::kDouble: {
      double v = 0;
      if (!ParseDouble(text, &v) || v < o->min || v > o->max) return bad("a number in " + RangeText(*o));
      break;
    }
    case OptionType::kChoice: {
      bool known = false;
      std::string c;
      for (const auto& x : o->choices) {
        known |= x == text;
        c += (c.empty() ? "" : ", ") + x;
      }
      if (!known) return bad("one of " + c);
      break;
    }
    case OptionType::kText: {
      std::vector<int> v;
      if (name == "decode.spatial.reference" && !ParseInts(text, 2, &v)) return bad("X,Y pixels (-1,-1: none)");
      if (name == "decode.references.search_window" && !text.empty() &&
          (!ParseInts(text, 4, &v) || v[0] < 0 || v[1] < 0 || v[2] <= 0 || v[3] <= 0))
        return bad("X,Y,W,H pixels with W, H > 0 (empty: the whole image)");
      break;
    }
  }
  o->set(text, s);
  return Status::Ok();
}

std::string GetOption(const std::string& name, const ScanSettings& s) {
  const OptionSpec* o = FindOption(name);
  FRINGE_CHECK_MSG(o, "unknown option " << name);
  return o->get(s);
}

std::map<std::string, std::string> OptionValues(const ScanSettings& s) {
  std::map<std::string, std::string> out;
  for (const auto& o : ScanOptionSchema()) out[o.name] = o.get(s);
  return out;
}

Status ApplyOptionValues(const std::map<std::string, std::string>& values, ScanSettings* s, const std::string& where) {
  for (const auto& [name, text] : values) FRINGE_RETURN_IF_ERROR(SetOption(name, text, s).WithContext(where));
  std::string why;
  if (!s->scan.Check(&why)) return Status::InvalidArgument(where + ": " + why);
  if (!s->sync.Check(&why)) return Status::InvalidArgument(where + ": sync." + why);
  return Status::Ok();
}

}  // namespace fringe::pipeline
