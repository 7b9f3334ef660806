#include "core/reconstruct/stereo_visibility.h"

#include <cstdint>

#include <Eigen/Dense>
#include <array>
#include <atomic>
#include <cmath>
#include <mutex>

#include "core/base/parallel.h"

namespace fringe::reconstruct {
using base::Status;

bool StereoVisibilityOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(epipolar_band_px > 0 && epipolar_band_px <= 50)) return fail("epipolar_band_px: must be in (0, 50]");
  if (!(sigma_epipolar_px > 0) || !(sigma_gamma > 0)) return fail("sigma_epipolar_px, sigma_gamma: must be > 0");
  if (!(max_gamma_difference > 0 && max_gamma_difference <= 1)) return fail("max_gamma_difference: must be in (0, 1]");
  if (!(max_ray_gap_mm > 0)) return fail("max_ray_gap_mm: must be > 0");
  if (!(max_back_match_px > 0 && max_back_match_px <= 10)) return fail("max_back_match_px: must be in (0, 10]");
  return true;
}

namespace {

// A run of adjacent valid pixels of a rectified row whose phase grows, for finding where it
// equals a value: their columns, phases u^p and modulations γ.
struct Sample {
  float u, g;
  int x;
  float inv;  ///< 1 / (the next sample's u − u): the interpolation's divisor, once per pair
};
struct Run {
  std::vector<Sample> s;
  void Add(int x, float u, float g) { s.push_back({u, g, x, 0.0f}); }
  void Finish() {
    for (size_t i = 0; i + 1 < s.size(); ++i) s[i].inv = 1.0f / (s[i + 1].u - s[i].u);
  }
};

// One rectified row's valid pixels: the longest-so-far increasing run through the row (`main`,
// u^p grows along a row of a plain surface), and the runs it skips where the phase folds back
// (the far side of an occluding edge), each increasing in its own right.
struct Row {
  Run main;
  std::vector<Run> folds;
};

// The sub-pixel column of `run` where the phase (projector u^p) equals `target`, and the γ there:
// bisection over the valid pixels, then linear interpolation between two adjacent ones.
// `hint` (optional) is where the last search in this run ended: neighbouring left pixels look for
// neighbouring columns, so it is tried (and a few pixels either way) before the bisection.
__attribute__((always_inline)) inline bool Crossing(const Run& run, float target, float* column, float* gamma,
                                                    uint32_t* hint = nullptr) {
  const Sample* v = run.s.data();
  const size_t n = run.s.size();
  if (n < 2) return false;
  // k: the first pixel whose phase exceeds the target (what upper_bound gives), found by a few
  // steps from the hint either way, else by bisection.
  size_t k = hint ? *hint : 0;
  if (k >= 1 && k < n) {
    for (int step = 0; step < 6 && k + 1 < n && !(target < v[k].u); ++step) ++k;
    for (int step = 0; step < 6 && k > 1 && !(v[k - 1].u <= target); ++step) --k;
  }
  if (!(k >= 1 && k < n && v[k - 1].u <= target && target < v[k].u))
    k = static_cast<size_t>(std::upper_bound(v, v + n, target, [](float t, const Sample& e) { return t < e.u; }) - v);
  if (hint) *hint = static_cast<uint32_t>(std::clamp<size_t>(k, 1, n - 1));
  // Neighbouring pixels that bracket the value, at most one pixel apart: where the phase grows
  // slowly, noise lets a pixel dip below its left neighbour; the run skips it, and the crossing
  // is taken across it. Not across a wider gap or a fold of the phase.
  if (k >= 1 && k < n) {
    const Sample& p = v[k - 1];
    const Sample& q = v[k];
    if (q.x - p.x <= 2 && q.u - p.u < 8.0f) {
      const float t = (target - p.u) * p.inv;
      *column = p.x + t * (q.x - p.x);
      *gamma = p.g + t * (q.g - p.g);
      return true;
    }
  }
  // Else the value may lie within the half pixel beyond the last pixel before a gap (or the
  // run's end), or before the first one after it: a pixel's phase is its centre's, and the
  // pixel reaches half a pixel either way (the edge pixels of what a camera decodes).
  if (k >= 2 && k <= n) {
    const Sample& p = v[k - 1];
    const Sample& pp = v[k - 2];
    const float slope = (p.u - pp.u) / (p.x - pp.x);
    if (p.x - pp.x <= 2 && slope > 0 && slope < 8.0f && target - p.u <= 0.5f * slope) {
      *column = p.x + (target - p.u) / slope;
      *gamma = p.g;
      return true;
    }
  }
  if (k + 1 < n) {
    const Sample& q = v[k];
    const Sample& qq = v[k + 1];
    const float slope = (qq.u - q.u) / (qq.x - q.x);
    if (qq.x - q.x <= 2 && slope > 0 && slope < 8.0f && q.u - target <= 0.5f * slope) {
      *column = q.x - (q.u - target) / slope;
      *gamma = q.g;
      return true;
    }
  }
  return false;
}

// One camera's rectified view for the matching: its rows (the equal-phase curve is where each
// row's phase equals the value).
struct Side {
  std::vector<Row> rows;
};

// The phase and γ of `d` resampled at the original positions `from_rect` (bilinear over the usable
// neighbours, when they carry at least half the weight: a pixel dropped inside a jump line or at
// the mask's edge does not take its neighbours with it), gathered into rows.
void BuildSide(const decode::DecodeResult& d, const cv::Mat& from_rect, Side* side) {
  const cv::Size size = d.mask.size();
  // (u^p, γ) per pixel, NaN where unusable: what the resampling reads.
  cv::Mat ug(size, CV_32FC2);
  base::ParallelForRows(size.height, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const float* u = d.vertical.coordinate.ptr<float>(y);
      const float* g = d.gamma.ptr<float>(y);
      const uint8_t* m = d.mask.ptr<uint8_t>(y);
      cv::Vec2f* o = ug.ptr<cv::Vec2f>(y);
      for (int x = 0; x < size.width; ++x)
        o[x] = m[x] && std::isfinite(u[x]) && std::isfinite(g[x]) ? cv::Vec2f(u[x], g[x]) : cv::Vec2f(NAN, NAN);
    }
  });
  side->rows.assign(from_rect.rows, Row{});
  base::ParallelForRows(from_rect.rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      Row& row = side->rows[y];
      row.main.s.reserve(from_rect.cols);
      const cv::Vec2f* src = from_rect.ptr<cv::Vec2f>(y);
      Run fold;
      auto close = [&] {
        if (fold.s.size() >= 2) row.folds.push_back(std::move(fold));
        fold = Run{};
      };
      for (int x = 0; x < from_rect.cols; ++x) {
        const float px = src[x][0], py = src[x][1];
        float u = NAN, g = NAN;
        if (std::isfinite(px)) {
          const int x0 = std::min(static_cast<int>(px), size.width - 2), y0 = std::min(static_cast<int>(py), size.height - 2);
          const float fx = px - x0, fy = py - y0;
          const cv::Vec2f* a = ug.ptr<cv::Vec2f>(y0) + x0;
          const cv::Vec2f* b = ug.ptr<cv::Vec2f>(y0 + 1) + x0;
          const float w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
          const cv::Vec2f v[4] = {a[0], a[1], b[0], b[1]};
          if (std::isfinite(v[0][0] + v[1][0] + v[2][0] + v[3][0])) {
            u = w[0] * v[0][0] + w[1] * v[1][0] + w[2] * v[2][0] + w[3] * v[3][0];
            g = w[0] * v[0][1] + w[1] * v[1][1] + w[2] * v[2][1] + w[3] * v[3][1];
          } else {
            float su = 0, sg = 0, sw = 0;
            for (int c = 0; c < 4; ++c)
              if (w[c] > 0 && std::isfinite(v[c][0])) su += w[c] * v[c][0], sg += w[c] * v[c][1], sw += w[c];
            if (sw >= 0.5f) u = su / sw, g = sg / sw;
          }
        }
        if (!std::isfinite(u)) {
          close();
          continue;
        }
        if (row.main.s.empty() || u > row.main.s.back().u) {
          close();
          row.main.Add(x, u, g);
          continue;
        }
        // Below the main run's phase: the phase folded back; a run of its own.
        if (!fold.s.empty() && !(x == fold.s.back().x + 1 && u > fold.s.back().u)) close();
        fold.Add(x, u, g);
      }
      close();
      row.main.Finish();
      for (Run& f : row.folds) f.Finish();
    }
  });
}

enum class Outcome { kMatched, kNoMatch, kGamma };

// The match in rectified view `to` of a pixel at rectified row `y0` with phase `phi` and
// modulation `g`: the strip is the rows within half the band of row y0 (the epipolar line), and
// on each the crossing of the phase (of a row with folds, the one whose γ is nearest). The
// result is `to`'s rectified sub-pixel (column, row), the γ there and the epipolar distance (px).
// Inlined into its two callers (the forward and the back match), as Crossing is into it: ~3 % of
// the matching's time.
__attribute__((always_inline)) inline Outcome MatchOne(const Side& to, double y0, float phi, double g,
                                                        const StereoVisibilityOptions& o,
                 std::vector<uint32_t>* hints, double* column, double* row, double* gamma, double* epi) {
  const double half = 0.5 * o.epipolar_band_px;
  const int height = static_cast<int>(to.rows.size());
  const int lo = std::max(0, static_cast<int>(std::ceil(y0 - half)));
  const int hi = std::min(height - 1, static_cast<int>(std::floor(y0 + half)));
  constexpr int kMax = 64;
  float cost[kMax], col[kMax], gam[kMax];
  const int count = std::min(kMax, hi - lo + 1);
  const float inv_e = static_cast<float>(1 / o.sigma_epipolar_px), inv_g = static_cast<float>(1 / o.sigma_gamma);
  const float gf = static_cast<float>(g), yf = static_cast<float>(y0);
  int best = -1;
  for (int k = 0; k < count; ++k) {
    cost[k] = INFINITY;
    const Row& r = to.rows[lo + k];
    float c = 0, gr = 0;
    bool any = Crossing(r.main, phi, &c, &gr, &(*hints)[lo + k]);
    if (!r.folds.empty()) {
      for (const Run& f : r.folds) {
        float cf = 0, gff = 0;
        if (Crossing(f, phi, &cf, &gff) && (!any || std::abs(gff - gf) < std::abs(gr - gf))) c = cf, gr = gff, any = true;
      }
    }
    if (!any) continue;
    col[k] = c, gam[k] = gr;
    const float ed = (static_cast<float>(lo + k) - yf) * inv_e, eg = (gr - gf) * inv_g;
    cost[k] = ed * ed + eg * eg;
    if (best < 0 || cost[k] < cost[best]) best = k;
  }
  if (best < 0) return Outcome::kNoMatch;
  if (std::abs(gam[best] - gf) > o.max_gamma_difference) return Outcome::kGamma;
  *row = lo + best;
  *column = col[best];
  *gamma = gam[best];
  if (best > 0 && best + 1 < count && std::isfinite(cost[best - 1]) && std::isfinite(cost[best + 1])) {
    const double a = cost[best - 1], b = cost[best], c = cost[best + 1];
    const double den = a - 2 * b + c;
    if (den > 1e-12) {
      const double t = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
      const int nb = t < 0 ? best - 1 : best + 1;
      *row += t;
      *column += std::abs(t) * (col[nb] - col[best]);
      *gamma += std::abs(t) * (gam[nb] - gam[best]);
    }
  }
  *epi = *row - y0;
  return Outcome::kMatched;
}

}  // namespace

Status TriangulateStereoVisibility(const decode::DecodeResult& left, const decode::DecodeResult& right,
                                   const geometry::StereoPair& stereo, const StereoVisibilityOptions& options,
                                   geometry::PointCloud* cloud, StereoPhaseReport* report, const StereoRays* rays) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("stereo options: " + why);
  for (const auto* d : {&left, &right}) {
    const char* which = d == &left ? "left" : "right";
    if (!d->vertical.present || d->vertical.coordinate.empty() || d->gamma.empty())
      return Status::BadInput(std::string("stereo (visibility-modulated): the ") + which +
                              " captures need vertical fringes with an absolute phase and their modulation γ");
    if (d->vertical.relative)
      return Status::BadInput(std::string("stereo (visibility-modulated): the ") + which +
                              " phase is relative: the set needs its jump lines (or another reference)");
  }
  const cv::Size ls = left.mask.size(), rs = right.mask.size();
  if (ls.width != stereo.left.width || ls.height != stereo.left.height)
    return Status::BadInput("stereo: the left captures are " + std::to_string(ls.width) + "x" + std::to_string(ls.height) +
                            " but the calibration's left camera is " + std::to_string(stereo.left.width) + "x" +
                            std::to_string(stereo.left.height));
  if (rs.width != stereo.right.width || rs.height != stereo.right.height)
    return Status::BadInput("stereo: the right captures are " + std::to_string(rs.width) + "x" + std::to_string(rs.height) +
                            " but the calibration's right camera is " + std::to_string(stereo.right.width) + "x" +
                            std::to_string(stereo.right.height));
  *report = StereoPhaseReport{};
  StereoRays own;
  const bool given = rays && !rays->rect.empty() && rays->rect.left_to_rect.size() == ls &&
                     cv::Size(rays->right.cols, rays->right.rows) == rs;
  if (!given) own = MakeStereoRays(stereo);
  const StereoRays& use = given ? *rays : own;
  const StereoRectification& rect = use.rect;
  if (rect.empty())
    return Status::BadInput("stereo (visibility-modulated): the two cameras cannot be rectified (their baseline runs "
                            "along their optical axes, or one sees nothing of the other's field)");
  Side lside, rside;
  BuildSide(left, rect.left_from_rect, &lside);
  BuildSide(right, rect.right_from_rect, &rside);
  const Eigen::Matrix3d& R = stereo.right_from_left.rotation;
  // The triangulation is done in the rectified frame (the right camera's centre there: c2r), the
  // point rotated back to the left camera's frame.
  const Eigen::Vector3d c2 = -R.transpose() * stereo.right_from_left.translation;
  const Eigen::Vector3d c2r = rect.rect_from_left * c2;
  const Eigen::Matrix3f left_from_rect = rect.rect_from_left.transpose().cast<float>();
  const double inv_f = 1 / rect.f;

  // Sized here, each row's entries reset by its own thread below (one pass over the memory).
  stereo_output::Prepare(ls, cloud);
  stereo_output::Tally total;
  std::mutex mutex;
  const float tex_scale = static_cast<float>(255.0 / std::max(1.0, left.full_scale));
  const double max_back2 = options.max_back_match_px * options.max_back_match_px;
  base::ParallelForRows(ls.height, [&](int y0, int y1) {
    stereo_output::Tally t;
    // Per row of each side, where this thread's last crossing search ended.
    std::vector<uint32_t> right_hints(rside.rows.size(), 0), left_hints(lside.rows.size(), 0);
    for (int y = y0; y < y1; ++y) {
      const float* phase_row = left.vertical.coordinate.ptr<float>(y);
      const float* gamma_row = left.gamma.ptr<float>(y);
      const uint8_t* mask_row = left.mask.ptr<uint8_t>(y);
      const cv::Vec2f* rect_row = rect.left_to_rect.ptr<cv::Vec2f>(y);
      stereo_output::ResetRow(y, cloud);
      for (int x = 0; x < ls.width; ++x) {
        const float phi = phase_row[x], gl = gamma_row[x];
        if (!mask_row[x] || !std::isfinite(phi) || !std::isfinite(gl)) continue;
        ++t.candidates;
        const cv::Vec2f xl = rect_row[x];
        if (!std::isfinite(xl[0])) {
          ++t.no_match;
          continue;
        }
        double column = 0, row = 0, gr = 0, epi = 0;
        const Outcome m = MatchOne(rside, xl[1], phi, gl, options, &right_hints, &column, &row, &gr, &epi);
        if (m != Outcome::kMatched) {
          (m == Outcome::kGamma ? t.inconsistent : t.no_match)++;
          continue;
        }
        // Left–right: the right position, matched back the same way, leads to this pixel. (Where
        // the right camera sees an occluder lit by the same projector column, it does not.)
        double bc = 0, br = 0, bg = 0, be = 0;
        if (MatchOne(lside, row, phi, gr, options, &left_hints, &bc, &br, &bg, &be) != Outcome::kMatched ||
            (bc - xl[0]) * (bc - xl[0]) + (br - xl[1]) * (br - xl[1]) > max_back2) {
          ++t.inconsistent;
          continue;
        }
        const Eigen::Vector3d d1((xl[0] - rect.cx_left) * inv_f, (xl[1] - rect.cy) * inv_f, 1),
            d2((column - rect.cx_right) * inv_f, (row - rect.cy) * inv_f, 1);
        Eigen::Vector3d mid;
        if (!stereo_output::Midpoint(d1, d2, c2r, options.max_ray_gap_mm, &mid)) {
          ++t.ray_gap;
          continue;
        }
        stereo_output::Set(static_cast<size_t>(y) * ls.width + x, x, y, left_from_rect * mid.cast<float>(),
                           Eigen::Vector2f(phi, NAN), left, tex_scale, cloud);
        t.epipolar_ss += epi * epi;
        ++t.matched;
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    total.Add(t);
  }, 16);
  return total.Finish("", report);  // off_epipolar stays 0: the strip is the band
}

}  // namespace fringe::reconstruct
