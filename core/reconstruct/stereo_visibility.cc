#include "core/reconstruct/stereo_visibility.h"

#include <cstdint>

#include <Eigen/Dense>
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

// A run of adjacent valid pixels of a row whose phase grows, for finding where it equals a value.
struct Run {
  std::vector<int> x;
  std::vector<float> u;
};

// One row's valid pixels: the longest-so-far increasing run through the row (`main`, u^p grows
// along a row of a plain surface), and the runs it skips where the phase folds back (the far
// side of an occluding edge), each increasing in its own right.
struct Row {
  Run main;
  std::vector<Run> folds;
};

// The sub-pixel column of `run` where the phase (projector u^p) equals `target`: bisection over
// the valid pixels, then linear interpolation between two adjacent ones.
// `hint` (optional) is where the last search in this run ended: neighbouring left pixels look for
// neighbouring columns, so it is tried (and its neighbours) before the bisection.
bool Crossing(const Run& run, float target, double* column, uint32_t* hint = nullptr) {
  const size_t n = run.u.size();
  if (n < 2 || target < run.u.front() || target >= run.u.back()) return false;
  // k: the first pixel whose phase exceeds the target (what upper_bound gives).
  size_t k = 0;
  if (hint) {
    const size_t h = *hint;
    for (size_t c : {h, h + 1, h - 1})
      if (c >= 1 && c < n && run.u[c - 1] <= target && target < run.u[c]) {
        k = c;
        break;
      }
  }
  if (k == 0) k = static_cast<size_t>(std::upper_bound(run.u.begin(), run.u.end(), target) - run.u.begin());
  if (hint) *hint = static_cast<uint32_t>(k);
  if (k == 0 || k >= n) return false;
  const float a = run.u[k - 1], b = run.u[k];
  // Neighbouring pixels that bracket the value, at most one pixel apart: where the phase grows
  // slowly, noise lets a pixel dip below its left neighbour; the run skips it, and the crossing
  // is taken across it. Not across a wider gap or a fold of the phase.
  if (run.x[k] - run.x[k - 1] > 2 || !(a <= target && target < b) || !(b - a < 8.0f)) return false;
  *column = run.x[k - 1] + (target - a) / (b - a);
  return true;
}

// Every column of `row` where the phase equals `target` (the main run's, then the folds'); at
// most `max` of them.
int Crossings(const Row& row, float target, double* columns, int max, uint32_t* hint = nullptr) {
  int n = 0;
  if (Crossing(row.main, target, &columns[n], hint)) ++n;
  for (const Run& f : row.folds)
    if (n < max && Crossing(f, target, &columns[n])) ++n;
  return n;
}

}  // namespace

namespace {

// One camera's side of the matching: its phase rows (for the equal-phase curve), its γ map
// (NaN where masked) and its model.
struct Side {
  const decode::DecodeResult* d;
  const geometry::PinholeCamera* camera;
  const cv::Mat* rays;  // its StereoRays map
  std::vector<Row> rows;
  cv::Mat phase, gamma;  // u^p and γ, NaN where unusable
};

bool Usable(const decode::DecodeResult& d, int x, int y) {
  return d.mask.at<uint8_t>(y, x) != 0 && std::isfinite(d.vertical.coordinate.at<float>(y, x)) &&
         std::isfinite(d.gamma.at<float>(y, x));
}

void BuildSide(const decode::DecodeResult& d, const geometry::PinholeCamera& camera, const cv::Mat& rays, Side* side) {
  side->d = &d;
  side->camera = &camera;
  side->rays = &rays;
  const cv::Size size = d.mask.size();
  side->rows.assign(size.height, Row{});
  side->phase = cv::Mat(size, CV_32F, cv::Scalar(NAN));
  side->gamma = cv::Mat(size, CV_32F, cv::Scalar(NAN));
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      if (Usable(d, x, y)) {
        side->phase.at<float>(y, x) = d.vertical.coordinate.at<float>(y, x);
        side->gamma.at<float>(y, x) = d.gamma.at<float>(y, x);
      }
  base::ParallelForRows(size.height, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      Row& row = side->rows[y];
      const float* u = side->phase.ptr<float>(y);
      Run fold;
      auto close = [&] {
        if (fold.x.size() >= 2) row.folds.push_back(std::move(fold));
        fold = Run{};
      };
      for (int x = 0; x < size.width; ++x) {
        if (!std::isfinite(u[x])) {
          close();
          continue;
        }
        if (row.main.u.empty() || u[x] > row.main.u.back()) {
          close();
          row.main.x.push_back(x);
          row.main.u.push_back(u[x]);
          continue;
        }
        // Below the main run's phase: the phase folded back; a run of its own.
        if (!fold.x.empty() && !(x == fold.x.back() + 1 && u[x] > fold.u.back())) close();
        fold.x.push_back(x);
        fold.u.push_back(u[x]);
      }
      close();
    }
  });
}

enum class Outcome { kMatched, kNoMatch, kOffEpipolar, kGamma };

// The match in `to` of the pixel of `from` at normalized ray `h` with phase `phi` and modulation
// `g`; `E` maps from-rays to epipolar lines in `to` (x_toᵀ E x_from = 0); `row_guess` starts the
// search. The result is `to`'s sub-pixel (column, row) and its signed epipolar distance (px).
Outcome MatchOne(const Side& to, const Eigen::Matrix3d& E, const Eigen::Vector3d& h, float phi, double g, double row_guess,
                 const StereoVisibilityOptions& o, std::vector<uint32_t>* hints, double* column, double* row, double* epi) {
  const int height = static_cast<int>(to.rows.size());
  const Eigen::Vector3d line = E * h;
  const double norm = std::max(1e-12, std::hypot(line.x(), line.y()));
  const double f = 0.5 * (to.camera->fx + to.camera->fy);
  const double half = 0.5 * o.epipolar_band_px;
  // The crossing of row r nearest the epipolar curve (a row crosses the phase once, or once more
  // per fold) and its signed distance to it.
  const double l0 = line.x() / norm * f, l1 = line.y() / norm * f, l2 = line.z() / norm * f;
  auto crossing = [&](int r, double* c, double* dist) {
    if (r < 0 || r >= height) return false;
    double cols[4];
    const int n = Crossings(to.rows[r], phi, cols, 4, &(*hints)[r]);
    bool any = false;
    const cv::Vec2f* ray_row = to.rays->ptr<cv::Vec2f>(r);
    for (int i = 0; i < n; ++i) {
      // The ray at (cols[i], r): linear along the row (r is a whole row).
      const int x0 = static_cast<int>(cols[i]);
      if (x0 < 0 || x0 + 1 >= to.rays->cols) continue;
      const float fx = static_cast<float>(cols[i] - x0);
      const cv::Vec2f xr = (1 - fx) * ray_row[x0] + fx * ray_row[x0 + 1];
      if (!std::isfinite(xr[0]) || !std::isfinite(xr[1])) continue;
      const double d = xr[0] * l0 + xr[1] * l1 + l2;
      if (!any || std::abs(d) < std::abs(*dist)) *c = cols[i], *dist = d;
      any = true;
    }
    return any;
  };
  // Where the epipolar curve crosses the equal-phase curve: the signed distance is linear in the
  // row near the crossing (secant steps from the guess).
  auto refine = [&](double start, double* at) {
    double re = start;
    for (int it = 0; it < 6; ++it) {
      int r = static_cast<int>(std::lround(re));
      double ca = 0, cb = 0, da = 0, db = 0;
      // A row without the crossing (a gap in the phase, a dropped jump-line pixel): try its neighbours.
      int tries = 0;
      while (!(crossing(r, &ca, &da) && crossing(r + 1, &cb, &db)) && tries < 6) r += (++tries % 2 ? tries : -tries);
      if (tries >= 6 || !(std::abs(db - da) > 1e-6)) return false;
      const double next = r - da / (db - da);
      const bool converged = std::abs(next - re) < 0.5;
      re = std::clamp(next, 0.0, height - 1.0);
      if (converged) {
        *at = re;
        return true;
      }
    }
    return false;
  };
  double re = row_guess;
  if (!refine(row_guess, &re)) {
    // The guess is off (the first pixels of a row whose match lies where the guess row has no
    // phase, e.g. above the part of the right image the projector lights): a coarse scan of the
    // rows for the sign change of the epipolar distance nearest the guess, then the same steps.
    constexpr int kStep = 4;
    double best_row = -1, prev_d = 0;
    int prev_r = -1;
    for (int r = 0; r < height; r += kStep) {
      double c = 0, d = 0;
      if (!crossing(r, &c, &d)) {
        prev_r = -1;
        continue;
      }
      if (prev_r >= 0 && prev_d * d <= 0) {
        const double at = prev_r + (r - prev_r) * prev_d / (prev_d - d + (prev_d == d ? 1e-12 : 0));
        if (best_row < 0 || std::abs(at - row_guess) < std::abs(best_row - row_guess)) best_row = at;
      }
      prev_r = r, prev_d = d;
    }
    if (best_row < 0 || !refine(best_row, &re)) return Outcome::kNoMatch;
  }
  // The strip: γ picks the row, the epipolar distance keeps it near the curve.
  const int lo = static_cast<int>(std::ceil(re - half)), hi = static_cast<int>(std::floor(re + half));
  double cost[64], col[64], gam[64], dis[64];
  const int count = std::min(64, hi - lo + 1);
  int best = -1;
  for (int k = 0; k < count; ++k) {
    cost[k] = INFINITY;
    double c = 0, d = 0, gr = 0;
    if (!crossing(lo + k, &c, &d) || !SampleMap(to.gamma, c, lo + k, &gr)) continue;
    col[k] = c, gam[k] = gr, dis[k] = d;
    const double ed = d / o.sigma_epipolar_px, eg = (gr - g) / o.sigma_gamma;
    cost[k] = ed * ed + eg * eg;
    if (best < 0 || cost[k] < cost[best]) best = k;
  }
  if (best < 0) return Outcome::kNoMatch;
  if (std::abs(dis[best]) > half) return Outcome::kOffEpipolar;
  if (std::abs(gam[best] - g) > o.max_gamma_difference) return Outcome::kGamma;
  *row = lo + best;
  *column = col[best];
  *epi = dis[best];
  if (best > 0 && best + 1 < count && std::isfinite(cost[best - 1]) && std::isfinite(cost[best + 1])) {
    const double a = cost[best - 1], b = cost[best], c = cost[best + 1];
    const double den = a - 2 * b + c;
    if (den > 1e-12) {
      const double t = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
      *row += t;
      *column = t < 0 ? col[best] + t * (col[best] - col[best - 1]) : col[best] + t * (col[best + 1] - col[best]);
      Eigen::Vector2d xr;
      if (RayAt(*to.rays, *column, *row, &xr))
        *epi = Eigen::Vector3d(xr.x(), xr.y(), 1).dot(line) / norm * f;
    }
  }
  return Outcome::kMatched;
}

}  // namespace

Status TriangulateStereoVisibility(const decode::DecodeResult& left, const decode::DecodeResult& right,
                                   const geometry::RigCalibration& stereo, const StereoVisibilityOptions& options,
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
  if (ls.width != stereo.camera.width || ls.height != stereo.camera.height)
    return Status::BadInput("stereo: the left captures are " + std::to_string(ls.width) + "x" + std::to_string(ls.height) +
                            " but the calibration's left camera is " + std::to_string(stereo.camera.width) + "x" +
                            std::to_string(stereo.camera.height));
  if (rs.width != stereo.projector.width || rs.height != stereo.projector.height)
    return Status::BadInput("stereo: the right captures are " + std::to_string(rs.width) + "x" + std::to_string(rs.height) +
                            " but the calibration's right camera is " + std::to_string(stereo.projector.width) + "x" +
                            std::to_string(stereo.projector.height));
  *report = StereoPhaseReport{};
  StereoRays own;
  const bool given = rays && cv::Size(rays->left.cols, rays->left.rows) == ls && cv::Size(rays->right.cols, rays->right.rows) == rs;
  if (!given) own = MakeStereoRays(stereo);
  const StereoRays& use = given ? *rays : own;
  Side lside, rside;
  BuildSide(left, stereo.camera, use.left, &lside);
  BuildSide(right, stereo.projector, use.right, &rside);

  const Eigen::Matrix3d& R = stereo.projector_from_camera.rotation;
  const Eigen::Vector3d& t = stereo.projector_from_camera.translation;
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const Eigen::Matrix3d E = tx * R;  // x_rᵀ E x_l = 0; the right-to-left lines are Eᵀ x_r

  cloud->width = ls.width;
  cloud->height = ls.height;
  const size_t n = static_cast<size_t>(ls.area());
  cloud->points.assign(n, Eigen::Vector3f::Constant(NAN));
  cloud->colors.assign(n, {0, 0, 0});
  cloud->quality.assign(n, 0.0f);
  cloud->projector.assign(n, Eigen::Vector2f::Constant(NAN));
  cloud->normals.clear();
  std::atomic<long> candidates{0}, no_match{0}, off{0}, inconsistent{0}, gap{0}, matched{0};
  std::mutex mutex;
  double epi_ss = 0;
  const float tex_scale = static_cast<float>(255.0 / std::max(1.0, left.full_scale));
  base::ParallelForRows(ls.height, [&](int y0, int y1) {
    long c_n = 0, nm = 0, of = 0, inc = 0, gp = 0, ok = 0;
    // Per row of each side, where this thread's last crossing search ended.
    std::vector<uint32_t> right_hints(rs.height, 0), left_hints(ls.height, 0);
    double ss = 0;
    for (int y = y0; y < y1; ++y) {
      double guess = y;  // the previous pixel's match row: neighbours match on nearly the same row
      for (int x = 0; x < ls.width; ++x) {
        const float phi = lside.phase.at<float>(y, x);
        if (!std::isfinite(phi)) continue;
        ++c_n;
        const double gl = lside.gamma.at<float>(y, x);
        const cv::Vec2f xl = use.left.at<cv::Vec2f>(y, x);
        if (!std::isfinite(xl[0])) {
          ++nm;
          continue;
        }
        const Eigen::Vector3d hl(xl[0], xl[1], 1);
        double column = 0, row = 0, epi = 0;
        const Outcome m = MatchOne(rside, E, hl, phi, gl, guess, options, &right_hints, &column, &row, &epi);
        if (m == Outcome::kMatched) guess = row;
        if (m != Outcome::kMatched) {
          (m == Outcome::kOffEpipolar ? of : m == Outcome::kGamma ? inc : nm)++;
          continue;
        }
        // Left–right: the right position, matched back the same way, leads to this pixel. (Where
        // the right camera sees an occluder lit by the same projector column, it does not.)
        Eigen::Vector2d xr;
        double bc = 0, br = 0, be = 0, gr = 0;
        if (!RayAt(use.right, column, row, &xr) || !SampleMap(rside.gamma, column, row, &gr)) {
          ++nm;
          continue;
        }
        const Eigen::Vector3d hr(xr.x(), xr.y(), 1);
        // The search starts on this pixel's own row (the right row can lie tens of rows away).
        if (MatchOne(lside, E.transpose(), hr, phi, gr, y, options, &left_hints, &bc, &br, &be) != Outcome::kMatched ||
            std::hypot(bc - x, br - y) > options.max_back_match_px) {
          ++inc;
          continue;
        }
        const Eigen::Vector3d d1 = hl, d2 = R.transpose() * hr, c2 = -R.transpose() * t;
        Eigen::Vector2d ab;
        if (!ClosestOnRays(d1, d2, c2, &ab)) {
          ++gp;
          continue;
        }
        const Eigen::Vector3d p1 = ab(0) * d1, p2 = c2 + ab(1) * d2;
        if (!(ab(0) > 0 && ab(1) > 0) || (p1 - p2).norm() > options.max_ray_gap_mm) {
          ++gp;
          continue;
        }
        const size_t i = static_cast<size_t>(y) * ls.width + x;
        cloud->points[i] = (0.5 * (p1 + p2)).cast<float>();
        const float g = left.texture.empty() ? 128.f : std::clamp(left.texture.at<float>(y, x) * tex_scale, 0.f, 255.f);
        const auto gb = static_cast<uint8_t>(g);
        cloud->colors[i] = {gb, gb, gb};
        cloud->quality[i] = left.quality.empty() ? 1.0f : left.quality.at<float>(y, x);
        cloud->projector[i] = Eigen::Vector2f(phi, NAN);
        ss += epi * epi;
        ++ok;
      }
    }
    candidates += c_n, no_match += nm, off += of, inconsistent += inc, gap += gp, matched += ok;
    std::lock_guard<std::mutex> lock(mutex);
    epi_ss += ss;
  }, 16);
  report->candidates = candidates;
  report->no_match = no_match;
  report->off_epipolar = off;
  report->inconsistent = inconsistent;
  report->ray_gap = gap;
  report->matched = matched;
  report->epipolar_rms_px = matched > 0 ? std::sqrt(epi_ss / matched) : 0;
  if (matched == 0)
    return Status::NoSignal("stereo: no left pixel found its match in the right camera (" + std::to_string(report->candidates) +
                            " candidates): do the two cameras see the same projected fringes, and is the stereo "
                            "calibration theirs?");
  return Status::Ok();
}

}  // namespace fringe::reconstruct
