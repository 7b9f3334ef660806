#include "core/decode/absolute_phase.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include <opencv2/imgproc.hpp>
#include <opencv2/imgproc/detail/gcgraph.hpp>

#include "core/base/parallel.h"
#include "core/decode/fast_math.h"
#include "core/decode/spatial_unwrap.h"

namespace fringe::decode {
namespace {

using base::Status;
using patterns::Direction;
using patterns::Marker;
using patterns::PatternGroup;

constexpr double kTwoPi = 2.0 * M_PI;

// [−π, π]; std::remainder is a slow library call in these per-pixel loops.
inline double Wrap(double a) { return a - kTwoPi * std::nearbyint(a * (1.0 / kTwoPi)); }

bool InWindow(const cv::Rect& window, const cv::Size& size, int x, int y) {
  if (x < 0 || y < 0 || x >= size.width || y >= size.height) return false;
  return window.empty() || window.contains(cv::Point(x, y));
}

// Bilinear sample of a CV_32F map; NaN when any of the four neighbours is NaN or outside.
float Sample(const cv::Mat& m, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= m.cols || y0 + 1 >= m.rows) return NAN;
  const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y0 + 1);
  return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
}

// The axis along which the wrapped phase changes most at (x, y): (1, 0) or (0, 1), signed so
// that the phase increases along it. False when a neighbour is missing.
bool GradientAxis(const cv::Mat& wrapped, const cv::Mat& valid, int x, int y, cv::Point* axis, double* slope) {
  if (x < 1 || y < 1 || x + 1 >= wrapped.cols || y + 1 >= wrapped.rows) return false;
  auto ok = [&](int xx, int yy) { return valid.ptr<uint8_t>(yy)[xx] != 0; };
  if (!ok(x - 1, y) || !ok(x + 1, y) || !ok(x, y - 1) || !ok(x, y + 1)) return false;
  const double gx = 0.5 * Wrap(wrapped.ptr<float>(y)[x + 1] - wrapped.ptr<float>(y)[x - 1]);
  const double gy = 0.5 * Wrap(wrapped.ptr<float>(y + 1)[x] - wrapped.ptr<float>(y - 1)[x]);
  if (std::abs(gx) >= std::abs(gy)) {
    *axis = cv::Point(gx >= 0 ? 1 : -1, 0);
    *slope = std::abs(gx);
  } else {
    *axis = cv::Point(0, gy >= 0 ? 1 : -1);
    *slope = std::abs(gy);
  }
  return true;
}

// The line whose phase `phase` is (within `tolerance`) gets a vote at `pixel` and a pixel more.
void NameLine(double phase, const std::vector<double>& line_phases, double relative, cv::Point pixel, double tolerance,
              ReferenceHit* hits, std::vector<TurnVote>* votes) {
  for (size_t j = 0; j < line_phases.size(); ++j) {
    if (std::abs(Wrap(phase - line_phases[j])) > tolerance) continue;
    votes->push_back({pixel, line_phases[j], relative});
    ReferenceHit& h = hits[j];
    if (h.pixels++ == 0) h.pixel = cv::Point2f(static_cast<float>(pixel.x), static_cast<float>(pixel.y));
    h.found = true;
    return;
  }
}

// Keeps the votes from `first` on whose line (same reference phase) has at least `min_same`
// other votes within `radius` pixels: a reference line is a curve of such pixels, noise and
// motion make isolated ones.
void KeepCoherentVotes(cv::Size size, size_t first, int radius, int min_same, std::vector<TurnVote>* votes) {
  if (votes->size() <= first) return;
  std::vector<double> lines;
  cv::Mat label(size, CV_16S, cv::Scalar(-1));
  std::vector<short> id(votes->size() - first);
  for (size_t i = first; i < votes->size(); ++i) {
    const double r = (*votes)[i].reference;
    size_t k = 0;
    while (k < lines.size() && lines[k] != r) ++k;
    if (k == lines.size()) lines.push_back(r);
    id[i - first] = static_cast<short>(k);
    label.at<short>((*votes)[i].pixel) = static_cast<short>(k);
  }
  size_t out = first;
  for (size_t i = first; i < votes->size(); ++i) {
    const cv::Point p = (*votes)[i].pixel;
    int same = 0;
    for (int dy = -radius; dy <= radius; ++dy)
      for (int dx = -radius; dx <= radius; ++dx) {
        const int x = p.x + dx, y = p.y + dy;
        if ((dx || dy) && x >= 0 && y >= 0 && x < size.width && y < size.height && label.at<short>(y, x) == id[i - first])
          ++same;
      }
    if (same >= min_same) (*votes)[out++] = (*votes)[i];
  }
  votes->resize(out);
}

std::string Fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), f, a, b, c);
  return buf;
}

}  // namespace

const char* UnwrapMethodName(UnwrapMethod m) {
  switch (m) {
    case UnwrapMethod::kAuto: return "auto";
    case UnwrapMethod::kTemporal: return "temporal";
    case UnwrapMethod::kGrayCode: return "gray";
    case UnwrapMethod::kQualityGuided: return "quality";
    case UnwrapMethod::kRaster: return "raster";
  }
  return "?";
}

const char* AbsoluteMethodName(AbsoluteMethod m) {
  switch (m) {
    case AbsoluteMethod::kAuto: return "auto";
    case AbsoluteMethod::kCue: return "cue";
    case AbsoluteMethod::kMarkers: return "markers";
    case AbsoluteMethod::kCenterline: return "centerline";
    case AbsoluteMethod::kPhaseJump: return "phase-jump";
    case AbsoluteMethod::kNone: return "none";
  }
  return "?";
}

bool ParseUnwrapMethod(const std::string& name, UnwrapMethod* out) {
  for (auto m : {UnwrapMethod::kAuto, UnwrapMethod::kTemporal, UnwrapMethod::kGrayCode,
                 UnwrapMethod::kQualityGuided, UnwrapMethod::kRaster})
    if (name == UnwrapMethodName(m)) {
      *out = m;
      return true;
    }
  return false;
}

bool ParseAbsoluteMethod(const std::string& name, AbsoluteMethod* out) {
  for (auto m : {AbsoluteMethod::kAuto, AbsoluteMethod::kCue, AbsoluteMethod::kMarkers,
                 AbsoluteMethod::kCenterline, AbsoluteMethod::kPhaseJump, AbsoluteMethod::kNone})
    if (name == AbsoluteMethodName(m)) {
      *out = m;
      return true;
    }
  return false;
}

std::string UnwrapMethodNames() { return "auto|temporal|gray|quality|raster"; }
std::string AbsoluteMethodNames() { return "auto|cue|markers|centerline|phase-jump|none"; }

bool ReferenceOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(line_tolerance_rad > 0 && line_tolerance_rad < M_PI)) return fail("line_tolerance_rad: must be in (0, pi)");
  if (min_line_votes < 1) return fail("min_line_votes: must be >= 1");
  if (!(min_vote_share > 0.5 && min_vote_share <= 1)) return fail("min_vote_share: must be in (0.5, 1]");
  if (!(marker_min_dip > 0 && marker_min_dip < 1)) return fail("marker_min_dip: must be in (0, 1)");
  if (!(marker_min_ratio >= 1)) return fail("marker_min_ratio: must be >= 1");
  if (!(depth_min_mm > 0 && depth_max_mm > depth_min_mm)) return fail("depth range: need 0 < min < max");
  if (search_window.width < 0 || search_window.height < 0) return fail("search_window: negative size");
  return true;
}

void LineVotes(const cv::Mat& lines_frame, const cv::Mat& bias, const cv::Mat& modulation,
               const cv::Mat& wrapped, const cv::Mat& relative, const cv::Mat& valid,
               const PatternGroup& lines, const PatternGroup& fine, const ReferenceOptions& opt,
               std::vector<TurnVote>* votes, AbsoluteReport* report) {
  cv::Mat frame;
  lines_frame.convertTo(frame, CV_32F);
  const size_t first = report->references.size();
  std::vector<double> phases;
  for (size_t j = 0; j < lines.positions_px.size(); ++j) {
    ReferenceHit h;
    h.what = "line " + std::to_string(j) + " (" + (lines.direction == Direction::kVertical ? "u" : "v") +
             Fmt(" = %.1f px)", lines.positions_px[j]);
    report->references.push_back(h);
    phases.push_back(fine.PatternPhase(lines.positions_px[j]));
  }
  const size_t first_vote = votes->size();
  auto ratio = [&](int x, int y) -> double {
    const float m = modulation.ptr<float>(y)[x];
    if (!(m > 0)) return NAN;
    return (frame.ptr<float>(y)[x] - (bias.ptr<float>(y)[x] - m)) / (2.0 * m);
  };
  for (int y = 1; y + 1 < frame.rows; ++y) {
    for (int x = 1; x + 1 < frame.cols; ++x) {
      if (!valid.ptr<uint8_t>(y)[x] || !InWindow(opt.search_window, frame.size(), x, y)) continue;
      const double r = ratio(x, y);
      if (!(r > 0.5)) continue;
      cv::Point a;
      double slope;
      if (!GradientAxis(wrapped, valid, x, y, &a, &slope)) continue;
      const double before = ratio(x - a.x, y - a.y), after = ratio(x + a.x, y + a.y);
      if (!(r >= before && r > after)) continue;  // the brightest across the line
      const double psi = wrapped.ptr<float>(y)[x];
      const float rel = relative.ptr<float>(y)[x];
      if (!std::isfinite(rel)) continue;
      NameLine(psi, phases, rel, cv::Point(x, y), opt.line_tolerance_rad, &report->references[first], votes);
    }
  }
  KeepCoherentVotes(frame.size(), first_vote, 2, 2, votes);
  for (size_t j = first; j < report->references.size(); ++j)
    if (!report->references[j].found)
      report->references[j].why = "no bright line pixel with this line's fringe phase in the reference-line image";
}

void PhaseJumpVotes(const cv::Mat& wrapped, const cv::Mat& relative, const cv::Mat& valid,
                    const PatternGroup& fine, const ReferenceOptions& opt, std::vector<TurnVote>* votes,
                    AbsoluteReport* report) {
  const double jump = fine.jump_rad;
  const size_t first = report->references.size();
  std::vector<double> left;  // pattern phase just before each line
  for (size_t j = 0; j < fine.jump_positions_px.size(); ++j) {
    ReferenceHit h;
    h.what = "jump line " + std::to_string(j) + " (" + (fine.direction == Direction::kVertical ? "u" : "v") +
             Fmt(" = %.1f px)", fine.jump_positions_px[j]);
    report->references.push_back(h);
    left.push_back(fine.PatternPhase(fine.jump_positions_px[j] - 1e-9));
  }
  const int w = wrapped.cols, h = wrapped.rows;
  // Row blocks in parallel, each with its own votes and hit counts, merged in row order.
  const int block = 32;
  const int blocks = (h + block - 1) / block;
  std::vector<std::vector<TurnVote>> block_votes(blocks);
  std::vector<std::vector<ReferenceHit>> block_hits(blocks, std::vector<ReferenceHit>(left.size()));
  base::ParallelForRows(blocks, [&](int b0, int b1) {
   for (int b = b0; b < b1; ++b) {
    std::vector<TurnVote>* votes_here = &block_votes[b];
    ReferenceHit* hits_here = block_hits[b].data();
    for (int y = b * block; y < std::min(h, (b + 1) * block); ++y) {
    const float* row = wrapped.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      if (!valid.ptr<uint8_t>(y)[x] || !InWindow(opt.search_window, wrapped.size(), x, y)) continue;
      // Cheap test first: on a jump the two-pixel rise differs from the next two pixels' by
      // about the jump, along x or y; on smooth fringes the two agree (most pixels stop here).
      {
        const float j = static_cast<float>(0.5 * jump);
        bool maybe = false;
        if (x >= 3 && x + 3 < w) {
          const float rc = WrapPi(row[x + 1] - row[x - 1]);
          maybe = std::abs(rc - WrapPi(row[x + 3] - row[x + 1])) > j || std::abs(rc - WrapPi(row[x - 1] - row[x - 3])) > j;
        }
        if (!maybe && y >= 3 && y + 3 < h) {
          auto at = [&](int dy) { return wrapped.ptr<float>(y + dy)[x]; };
          const float rc = WrapPi(at(1) - at(-1));
          maybe = std::abs(rc - WrapPi(at(3) - at(1))) > j || std::abs(rc - WrapPi(at(-1) - at(-3))) > j;
        }
        if (!maybe) continue;
      }
      cv::Point a;
      double slope;
      if (!GradientAxis(wrapped, valid, x, y, &a, &slope)) continue;
      // Seven samples along the gradient, p − 3a … p + 3a.
      double psi[7], rel[7];
      bool ok = true;
      for (int i = -3; i <= 3 && ok; ++i) {
        const int xx = x + i * a.x, yy = y + i * a.y;
        if (xx < 0 || yy < 0 || xx >= w || yy >= h || !valid.ptr<uint8_t>(yy)[xx]) {
          ok = false;
          break;
        }
        psi[i + 3] = wrapped.ptr<float>(yy)[xx];
        rel[i + 3] = relative.ptr<float>(yy)[xx];
      }
      if (!ok) continue;
      double d[6];
      for (int i = 0; i < 6; ++i) d[i] = Wrap(psi[i + 1] - psi[i]);
      const double g = 0.25 * (d[0] + d[1] + d[4] + d[5]);  // the slope on both sides
      const double tol = 0.25 * jump;
      if (std::abs(d[0] - g) > tol || std::abs(d[1] - g) > tol || std::abs(d[4] - g) > tol ||
          std::abs(d[5] - g) > tol)
        continue;
      const double e = Wrap(psi[4] - psi[2]) - 2 * g;  // the extra rise between p − a and p + a
      if (std::abs(e - jump) > 0.4 * jump) continue;
      // Non-maximum suppression along the axis: the extra rise is largest where the line is.
      auto extra = [&](int s) -> double {
        const int xa = x + (s - 1) * a.x, ya = y + (s - 1) * a.y, xb = x + (s + 1) * a.x, yb = y + (s + 1) * a.y;
        if (!valid.ptr<uint8_t>(ya)[xa] || !valid.ptr<uint8_t>(yb)[xb]) return -1e9;
        return Wrap(wrapped.ptr<float>(yb)[xb] - wrapped.ptr<float>(ya)[xa]) - 2 * g;
      };
      if (!(e >= extra(-1) && e > extra(1))) continue;
      // The pattern phase just before the line, from both sides (midway between p − a and p + a).
      const double before = psi[2] + g, after = psi[4] - g - jump;
      const double at = before + 0.5 * Wrap(after - before);
      if (!std::isfinite(rel[2]) || !std::isfinite(rel[4])) continue;
      const double rel_at = 0.5 * (rel[2] + g + rel[4] - g - jump);
      NameLine(at, left, rel_at, cv::Point(x, y), opt.line_tolerance_rad, hits_here, votes_here);
    }
  }
   }
  }, 1);
  const size_t first_vote = votes->size();
  for (int b = 0; b < blocks; ++b) {
    votes->insert(votes->end(), block_votes[b].begin(), block_votes[b].end());
    for (size_t j = 0; j < left.size(); ++j) {
      const ReferenceHit& bh = block_hits[b][j];
      ReferenceHit& hit = report->references[first + j];
      if (bh.pixels > 0 && hit.pixels == 0) hit.pixel = bh.pixel;
      hit.pixels += bh.pixels;
      hit.found = hit.found || bh.found;
    }
  }
  KeepCoherentVotes(wrapped.size(), first_vote, 2, 2, votes);
  for (size_t j = first; j < report->references.size(); ++j)
    if (!report->references[j].found)
      report->references[j].why = Fmt("no %.0f-degree phase jump with this line's fringe phase found", jump * 180 / M_PI);
}

namespace {

// Projector offsets (pixels from the marker centre) inside the footprint and in a ring around it.
void MarkerStencil(const Marker& m, std::vector<cv::Point2d>* inside, std::vector<cv::Point2d>* ring) {
  Marker at0 = m;
  at0.u = at0.v = 0;
  const int hw = static_cast<int>(std::ceil(m.HalfWidth())), hh = static_cast<int>(std::ceil(m.HalfHeight()));
  const int step = hh > 20 ? 2 : 1;
  for (int dv = -hh; dv <= hh; dv += step)
    for (int du = -hw; du <= hw; ++du)
      if (at0.Contains(du, dv)) inside->push_back(cv::Point2d(du, dv));
  // The ring: 2 to 5 px beyond the footprint's box, and the corners a cross leaves dark.
  const int rw = hw + 5, rh = hh + 5;
  auto near_footprint = [&](int du, int dv) {
    for (int a = -2; a <= 2; ++a)
      for (int b = -2; b <= 2; ++b)
        if (at0.Contains(du + a, dv + b)) return true;
    return false;
  };
  for (int dv = -rh; dv <= rh; dv += step)
    for (int du = -rw; du <= rw; ++du)
      if (!near_footprint(du, dv) && (std::abs(du) <= rw && std::abs(dv) <= rh)) ring->push_back(cv::Point2d(du, dv));
  // Keep the ring about as large as the footprint (evenly thinned).
  if (ring->size() > 2 * inside->size() + 16) {
    const size_t keep = 2 * inside->size() + 16;
    std::vector<cv::Point2d> thin;
    for (size_t i = 0; i < keep; ++i) thin.push_back((*ring)[i * ring->size() / keep]);
    ring->swap(thin);
  }
}

}  // namespace

Status MarkerVotes(const cv::Mat& gamma, const cv::Mat& wrapped, const cv::Mat& relative, const cv::Mat& valid,
                   const PatternGroup& fine, const geometry::RigCalibration& rig, const ReferenceOptions& opt,
                   std::vector<TurnVote>* votes, AbsoluteReport* report) {
  // γ with NaN where invalid, so that a sample touching an invalid pixel does not count.
  cv::Mat g(gamma.size(), CV_32F);
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x)
      g.ptr<float>(y)[x] = valid.ptr<uint8_t>(y)[x] ? gamma.ptr<float>(y)[x] : NAN;
  const geometry::Rigid3 camera_from_projector = rig.projector_from_camera.Inverse();
  const bool vertical = fine.direction == Direction::kVertical;
  const cv::Size size = gamma.size();
  int found = 0;
  std::string first_why;
  for (size_t mi = 0; mi < fine.markers.size(); ++mi) {
    const Marker& m = fine.markers[mi];
    ReferenceHit hit;
    hit.what = "marker " + std::to_string(mi) + " (" + patterns::MarkerShapeName(m.shape) +
               Fmt(" at projector %.0f, %.0f)", m.u, m.v);
    std::vector<cv::Point2d> inside, ring;
    MarkerStencil(m, &inside, &ring);
    // Normalised projector rays of the centre and of every stencil point (independent of depth).
    auto ray = [&](double u, double v, Eigen::Vector3d* r) {
      Eigen::Vector2d xn;
      if (!rig.projector.PixelToNormalized(Eigen::Vector2d(u, v), &xn)) return false;
      *r = Eigen::Vector3d(xn.x(), xn.y(), 1.0);
      return true;
    };
    Eigen::Vector3d centre_ray;
    std::vector<Eigen::Vector3d> in_rays, ring_rays;
    bool rays_ok = ray(m.u, m.v, &centre_ray);
    for (const auto& o : inside) {
      Eigen::Vector3d r;
      if (ray(m.u + o.x, m.v + o.y, &r)) in_rays.push_back(r);
    }
    for (const auto& o : ring) {
      Eigen::Vector3d r;
      if (ray(m.u + o.x, m.v + o.y, &r)) ring_rays.push_back(r);
    }
    auto to_camera = [&](const Eigen::Vector3d& r, double depth, Eigen::Vector2d* px) {
      return rig.camera.Project(camera_from_projector * (r * depth), px);
    };
    // Depth samples uniform in 1/Z, about two per camera pixel of the curve.
    double length = 0;
    Eigen::Vector2d prev;
    bool have_prev = false;
    const int coarse = 64;
    for (int i = 0; i <= coarse && rays_ok; ++i) {
      const double inv = 1 / opt.depth_max_mm + (1 / opt.depth_min_mm - 1 / opt.depth_max_mm) * i / coarse;
      Eigen::Vector2d px;
      if (!to_camera(centre_ray, 1 / inv, &px)) {
        have_prev = false;
        continue;
      }
      const bool in = InWindow(opt.search_window, size, static_cast<int>(std::lround(px.x())),
                               static_cast<int>(std::lround(px.y())));
      if (have_prev && in) length += (px - prev).norm();
      prev = px;
      have_prev = in;
    }
    const double target = fine.PatternPhase(vertical ? m.u : m.v);
    const int n = std::clamp(static_cast<int>(2 * length * 1.2), 16, 40000);
    struct Candidate {
      Eigen::Vector2d px;
      double dip;
    };
    std::vector<Candidate> cands;
    int searched = 0;
    for (int i = 0; i <= n && length > 0; ++i) {
      const double inv = 1 / opt.depth_max_mm + (1 / opt.depth_min_mm - 1 / opt.depth_max_mm) * i / n;
      const double depth = 1 / inv;
      Eigen::Vector2d c;
      if (!to_camera(centre_ray, depth, &c)) continue;
      const int cx = static_cast<int>(std::lround(c.x())), cy = static_cast<int>(std::lround(c.y()));
      if (!InWindow(opt.search_window, size, cx, cy) || !valid.ptr<uint8_t>(cy)[cx]) continue;
      ++searched;
      const float psi = Sample(wrapped, c.x(), c.y());
      if (!std::isfinite(psi) || std::abs(Wrap(psi - target)) > 0.8) continue;
      double sum_in = 0, sum_ring = 0;
      int n_in = 0, n_ring = 0;
      for (const auto& r : in_rays) {
        Eigen::Vector2d px;
        if (!to_camera(r, depth, &px)) continue;
        const float v = Sample(g, px.x(), px.y());
        if (std::isfinite(v)) sum_in += v, ++n_in;
      }
      for (const auto& r : ring_rays) {
        Eigen::Vector2d px;
        if (!to_camera(r, depth, &px)) continue;
        const float v = Sample(g, px.x(), px.y());
        if (std::isfinite(v)) sum_ring += v, ++n_ring;
      }
      if (n_in < 0.6 * in_rays.size() || n_ring < 0.6 * ring_rays.size() || sum_ring <= 0) continue;
      cands.push_back({c, 1.0 - (sum_in / n_in) / (sum_ring / n_ring)});
    }
    // The marker's size in the camera: how far the stencil reaches from the centre.
    double radius = 8;
    if (!cands.empty()) {
      const auto best = std::max_element(cands.begin(), cands.end(),
                                         [](const Candidate& a, const Candidate& b) { return a.dip < b.dip; });
      Eigen::Vector3d edge;
      if (ray(m.u + m.HalfWidth() + m.HalfHeight(), m.v, &edge)) {
        // Centre to the stencil's far edge, projected at the middle of the depth range.
        Eigen::Vector2d a, b;
        const double mid = 2 / (1 / opt.depth_min_mm + 1 / opt.depth_max_mm);
        if (to_camera(centre_ray, mid, &a) && to_camera(edge, mid, &b)) radius = std::max(8.0, (a - b).norm());
      }
      double second = 0;
      for (const auto& c : cands)
        if ((c.px - best->px).norm() > 2 * radius) second = std::max(second, c.dip);
      hit.score = best->dip;
      if (best->dip < opt.marker_min_dip) {
        hit.why = Fmt("not found along its epipolar curve (projector depth %.0f-%.0f mm): best gamma dip %.3f",
                      opt.depth_min_mm, opt.depth_max_mm, best->dip) +
                  Fmt(" < %.3f", opt.marker_min_dip);
      } else if (best->dip < opt.marker_min_ratio * second) {
        hit.why = Fmt("ambiguous along its epipolar curve: gamma dip %.3f, and %.3f elsewhere", best->dip, second);
      } else {
        hit.found = true;
        hit.pixel = cv::Point2f(static_cast<float>(best->px.x()), static_cast<float>(best->px.y()));
        hit.pixels = 1;
        // The relative phase at the marker centre (nearest finite pixel of its 3x3).
        const int bx = static_cast<int>(std::lround(best->px.x())), by = static_cast<int>(std::lround(best->px.y()));
        double rel = NAN;
        for (int r = 0; r <= 1 && !std::isfinite(rel); ++r)
          for (int dy = -r; dy <= r && !std::isfinite(rel); ++dy)
            for (int dx = -r; dx <= r && !std::isfinite(rel); ++dx) {
              const int xx = bx + dx, yy = by + dy;
              if (xx >= 0 && yy >= 0 && xx < size.width && yy < size.height) {
                const float v = relative.ptr<float>(yy)[xx];
                if (std::isfinite(v)) {
                  // The pixel is within a pixel or two of the marker centre, so its pattern phase
                  // is the marker's plus its wrapped difference from it.
                  rel = v;
                  votes->push_back({cv::Point(xx, yy), target + Wrap(wrapped.ptr<float>(yy)[xx] - target), v});
                }
              }
            }
        if (!std::isfinite(rel)) {
          hit.found = false;
          hit.why = "found, but no unwrapped phase at it";
        } else {
          ++found;
        }
      }
    } else if (!rays_ok || length <= 0) {
      hit.why = "its epipolar curve does not cross the camera image" +
                std::string(opt.search_window.empty() ? "" : " inside the search window");
    } else {
      hit.why = "not found along its epipolar curve" + Fmt(" (projector depth %.0f-%.0f mm, %.0f pixels searched)",
                                                           opt.depth_min_mm, opt.depth_max_mm, searched) +
                ": no point with the marker's fringe phase and a gamma ring around it";
    }
    if (!hit.found) {
      report->notes.push_back(hit.what + ": " + hit.why);
      if (first_why.empty()) first_why = hit.what + ": " + hit.why;
    }
    report->references.push_back(hit);
  }
  if (found == 0) {
    return Status::NoSignal("absolute phase (markers): none of the " + std::to_string(fine.markers.size()) +
                            " markers was found on the gamma map along its epipolar curve" +
                            (opt.search_window.empty() ? "" : " inside the search window") + "; " + first_why);
  }
  return Status::Ok();
}

void CueVotes(const cv::Mat& absolute, const cv::Mat& relative, std::vector<TurnVote>* votes) {
  for (int y = 0; y < absolute.rows; ++y) {
    const float* a = absolute.ptr<float>(y);
    const float* r = relative.ptr<float>(y);
    for (int x = 0; x < absolute.cols; ++x)
      if (std::isfinite(a[x]) && std::isfinite(r[x])) votes->push_back({cv::Point(x, y), a[x], r[x]});
  }
}

Status ResolveRegionTurns(const cv::Mat& relative, const cv::Mat& regions, int region_count,
                          const std::vector<TurnVote>& votes, int min_votes, double min_share,
                          AbsoluteReport* report, cv::Mat* pattern_phase) {
  const int count = regions.empty() ? 1 : region_count;
  std::vector<std::map<int, int>> hist(count);
  report->regions.assign(count, RegionTurns{});
  for (const TurnVote& v : votes) {
    const int r = regions.empty() ? 0 : regions.ptr<int>(v.pixel.y)[v.pixel.x];
    if (r < 0 || r >= count) continue;
    const double turns = (v.reference - v.relative) / kTwoPi;
    if (!std::isfinite(turns) || std::abs(turns) > 1e6) continue;
    ++hist[r][static_cast<int>(std::lround(turns))];
    ++report->regions[r].votes;
  }
  {
    // Pixels per region, counted in row blocks in parallel.
    const int block = 64, blocks = (relative.rows + block - 1) / block;
    std::vector<std::vector<int>> counts(blocks, std::vector<int>(count, 0));
    base::ParallelForRows(blocks, [&](int b0, int b1) {
      for (int b = b0; b < b1; ++b) {
        std::vector<int>& c = counts[b];
        for (int y = b * block; y < std::min(relative.rows, (b + 1) * block); ++y) {
          const float* rel = relative.ptr<float>(y);
          const int* reg = regions.empty() ? nullptr : regions.ptr<int>(y);
          for (int x = 0; x < relative.cols; ++x) {
            if (!std::isfinite(rel[x])) continue;
            const int r = reg ? reg[x] : 0;
            if (r >= 0 && r < count) ++c[r];
          }
        }
      }
    }, 1);
    for (const auto& c : counts)
      for (int r = 0; r < count; ++r) report->regions[r].pixels += c[r];
  }
  report->resolved_regions = 0;
  report->unresolved_pixels = 0;
  for (int r = 0; r < count; ++r) {
    RegionTurns& rt = report->regions[r];
    for (const auto& [k, n] : hist[r])
      if (n > rt.agreeing) rt.agreeing = n, rt.turns = k;
    rt.resolved = rt.votes >= min_votes && rt.agreeing >= min_share * rt.votes;
    if (rt.resolved) {
      ++report->resolved_regions;
    } else if (rt.pixels > 0) {
      report->unresolved_pixels += rt.pixels;
      if (rt.pixels >= 1000) {
        report->notes.push_back("region " + std::to_string(r) + " (" + std::to_string(rt.pixels) + " pixels): " +
                                (rt.votes == 0 ? std::string("no reference in it")
                                               : std::to_string(rt.votes) + " votes, " +
                                                     std::to_string(rt.agreeing) + " agreeing (too few or split)") +
                                "; left out");
      }
    }
  }
  pattern_phase->create(relative.size(), CV_32F);
  base::ParallelForRows(relative.rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const float* rel = relative.ptr<float>(y);
      const int* reg = regions.empty() ? nullptr : regions.ptr<int>(y);
      float* out = pattern_phase->ptr<float>(y);
      for (int x = 0; x < relative.cols; ++x) {
        const int r = reg ? reg[x] : 0;
        out[x] = std::isfinite(rel[x]) && r >= 0 && r < count && report->regions[r].resolved
                     ? static_cast<float>(rel[x] + kTwoPi * report->regions[r].turns)
                     : NAN;
      }
    }
  });
  if (report->resolved_regions == 0) {
    std::string detail;
    for (int r = 0; r < count; ++r) {
      const RegionTurns& rt = report->regions[r];
      if (rt.votes == 0) continue;
      if (detail.size() > 200) {
        detail += ", …";
        break;
      }
      detail += (detail.empty() ? "" : ", ") + std::string("region ") + std::to_string(r) + " " +
                std::to_string(rt.agreeing) + " of " + std::to_string(rt.votes) + " agree";
    }
    return Status::NoSignal(std::string("absolute phase (") + AbsoluteMethodName(report->method) +
                            "): no region of the unwrapped map holds enough agreeing references (" +
                            std::to_string(votes.size()) + " votes" + (detail.empty() ? "" : ": " + detail) +
                            "; need " + std::to_string(min_votes) + " and " +
                            std::to_string(static_cast<int>(min_share * 100)) + "% agreeing)");
  }
  return Status::Ok();
}

void RemovePhaseJumps(const PatternGroup& fine, cv::Mat* phase, double max_derivative, cv::Mat* modulation) {
  std::vector<double> left;
  for (double u : fine.jump_positions_px) left.push_back(fine.PatternPhase(u - 1e-9));
  const double jump = fine.jump_rad;
  cv::Mat inside(phase->size(), CV_8U, cv::Scalar(0));
  base::ParallelForRows(phase->rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      float* p = phase->ptr<float>(y);
      uint8_t* in = inside.ptr<uint8_t>(y);
      for (int x = 0; x < phase->cols; ++x) {
        if (!std::isfinite(p[x])) continue;
        int n = 0;
        bool straddles = false;
        for (double l : left) {
          if (p[x] >= l + jump) ++n;
          else if (p[x] >= l) straddles = true;
        }
        in[x] = straddles;
        p[x] = straddles ? NAN : static_cast<float>(p[x] - n * jump);
      }
    }
  });
  // The straddling pixels, from their neighbours across the line (read from a copy: a filled
  // pixel is not a neighbour).
  const cv::Mat known = phase->clone();
  constexpr int kReach = 4;  // px either way
  const cv::Mat known_modulation = modulation ? modulation->clone() : cv::Mat();
  base::ParallelForRows(phase->rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const uint8_t* in = inside.ptr<uint8_t>(y);
      for (int x = 0; x < phase->cols; ++x) {
        if (!in[x]) continue;
        double best_span = INFINITY, value = NAN, mod = NAN;
        for (int dir = 0; dir < 2; ++dir) {
          const int dx = dir == 0 ? 1 : 0, dy = dir == 0 ? 0 : 1;
          for (int a = 1; a <= kReach; ++a)
            for (int b = 1; b <= kReach; ++b) {
              const int xa = x - a * dx, ya = y - a * dy, xb = x + b * dx, yb = y + b * dy;
              if (xa < 0 || ya < 0 || xb >= phase->cols || yb >= phase->rows || a + b >= best_span) continue;
              const float pa = known.at<float>(ya, xa), pb = known.at<float>(yb, xb);
              if (!std::isfinite(pa) || !std::isfinite(pb) || !(std::abs(pb - pa) <= max_derivative * (a + b))) continue;
              best_span = a + b;
              value = pa + (pb - pa) * a / (a + b);
              if (modulation) {
                const float ma = known_modulation.at<float>(ya, xa), mb = known_modulation.at<float>(yb, xb);
                mod = ma + (mb - ma) * a / (a + b);
              }
            }
        }
        phase->at<float>(y, x) = static_cast<float>(value);
        if (modulation && std::isfinite(value)) modulation->at<float>(y, x) = static_cast<float>(mod);
      }
    }
  });
}

namespace {

constexpr int kFreeTurn = std::numeric_limits<int>::min() + 1;

// A Potts labelling problem: nodes, weighted links, per node an optional imposed label and
// "anchors" (label, weight): the node pays the weight unless it takes that label.
struct PottsProblem {
  struct Link {
    int p, q;
    double weight;
  };
  int nodes = 0;
  std::vector<Link> links;
  std::vector<int> fixed;  // kFreeTurn or the label imposed
  std::vector<std::vector<std::pair<int, double>>> anchors;  // empty, or per node

  double Unary(int i, int l) const {
    double e = 0;
    if (!anchors.empty())
      for (const auto& [al, aw] : anchors[i]) e += al != l ? aw : 0;
    return e;
  }
  double Energy(const std::vector<int>& label) const {
    double e = 0;
    for (const Link& l : links) e += label[l.p] != label[l.q] ? l.weight : 0;
    if (!anchors.empty())
      for (int i = 0; i < nodes; ++i) e += Unary(i, label[i]);
    return e;
  }
};

// α-expansion (Boykov, Veksler & Zabih 2001) from `label` (which must respect `fixed`): each
// turn in turn is expanded by one max-flow; a move is kept only if it lowers the energy, and the
// loop ends when no turn's expansion has changed anything since its last one.
void ExpandPotts(const PottsProblem& problem, const std::vector<int>& turns, std::vector<int>* label) {
  if (turns.size() < 2) return;
  constexpr double kHard = 1e12;
  double energy = problem.Energy(*label);
  std::vector<int> seen(turns.size(), -1);
  int moves = 0;
  for (int pass = 0; pass < 4 * static_cast<int>(turns.size()); ++pass) {
    const size_t ti = pass % turns.size();
    if (seen[ti] == moves) {
      if (std::all_of(seen.begin(), seen.end(), [&](int s) { return s == moves; })) break;
      continue;
    }
    const int alpha = turns[ti];
    cv::detail::GCGraph<double> graph(static_cast<unsigned>(problem.nodes), static_cast<unsigned>(problem.links.size() * 2));
    std::vector<double> source(problem.nodes, 0.0), sink(problem.nodes, 0.0);  // cost of taking α / of keeping
    for (int i = 0; i < problem.nodes; ++i) {
      graph.addVtx();
      const int l = (*label)[i];
      if (l == alpha) continue;
      const int f = problem.fixed[i];
      if (f == alpha) sink[i] += kHard;
      else if (f != kFreeTurn) source[i] += kHard;
      if (!problem.anchors.empty()) sink[i] += problem.Unary(i, l), source[i] += problem.Unary(i, alpha);
    }
    // Potts V(a, b) = w·[a ≠ b]: with x = 1 for "take α", E(x_p, x_q) =
    // A + (C − A)·x_p − C·x_q + (B + C − A)·(1 − x_p)·x_q (Kolmogorov & Zabih 2004), where
    // A = V(l_p, l_q), B = V(l_p, α), C = V(α, l_q).
    bool linked = false;
    for (const PottsProblem::Link& k : problem.links) {
      const int lp = (*label)[k.p], lq = (*label)[k.q];
      const double a = lp != lq ? k.weight : 0, b = lp != alpha ? k.weight : 0, c = lq != alpha ? k.weight : 0;
      if (c - a > 0) source[k.p] += c - a;
      else sink[k.p] += a - c;
      sink[k.q] += c;
      if (b + c - a > 0) graph.addEdges(k.p, k.q, b + c - a, 0), linked = true;
    }
    std::vector<int> moved = *label;
    if (linked) {
      for (int i = 0; i < problem.nodes; ++i) graph.addTermWeights(i, source[i], sink[i]);
      graph.maxFlow();
      for (int i = 0; i < problem.nodes; ++i)
        if (!graph.inSourceSegment(i)) moved[i] = alpha;
    } else {
      // No pairs (max-flow needs at least one edge): each node on its own.
      for (int i = 0; i < problem.nodes; ++i)
        if (source[i] < sink[i]) moved[i] = alpha;
    }
    const double e = problem.Energy(moved);
    if (e < energy - 1e-9 * (1 + energy)) {
      *label = std::move(moved);
      energy = e;
      ++moves;
    }
    seen[ti] = moves;
  }
}

}  // namespace

void CutTurnLabels(const cv::Mat& relative, const cv::Mat& area, const cv::Mat& cost,
                   const std::vector<TurnVote>& votes, int seed_radius, cv::Mat* turns, int* labels_used) {
  const int w = area.cols, h = area.rows;
  turns->create(area.size(), CV_32S);
  turns->setTo(kNoTurn);
  if (labels_used) *labels_used = 0;
  // The graph: one node per area pixel with a relative phase, an edge per pair of 4-neighbours
  // whose relative phases are continuous.
  cv::Mat index(area.size(), CV_32S, cv::Scalar(-1));
  std::vector<cv::Point> pixel;
  std::vector<float> costs;
  for (int y = 0; y < h; ++y) {
    const uint8_t* a = area.ptr<uint8_t>(y);
    const float* rel = relative.ptr<float>(y);
    const float* c = cost.ptr<float>(y);
    int* id = index.ptr<int>(y);
    for (int x = 0; x < w; ++x) {
      if (!a[x] || !std::isfinite(rel[x])) continue;
      id[x] = static_cast<int>(pixel.size());
      pixel.push_back({x, y});
      if (std::isfinite(c[x])) costs.push_back(c[x]);
    }
  }
  const int n = static_cast<int>(pixel.size());
  const auto linked = [&](cv::Point p, cv::Point q) {
    if (q.x < 0 || q.y < 0 || q.x >= w || q.y >= h) return -1;
    const int j = index.ptr<int>(q.y)[q.x];
    if (j < 0 || std::abs(relative.ptr<float>(q.y)[q.x] - relative.ptr<float>(p.y)[p.x]) > M_PI) return -1;
    return j;
  };
  // The turns: that of every vote on the graph, the most voted first.
  std::map<int, int> count;
  std::vector<std::pair<int, int>> seeds;  // node, turn
  for (const TurnVote& v : votes) {
    if (v.pixel.x < 0 || v.pixel.y < 0 || v.pixel.x >= w || v.pixel.y >= h) continue;
    const int i = index.ptr<int>(v.pixel.y)[v.pixel.x];
    if (i < 0) continue;
    const int k = static_cast<int>(std::lround((v.reference - v.relative) / kTwoPi));
    ++count[k];
    seeds.push_back({i, k});
  }
  if (count.empty()) return;
  std::vector<int> labels;
  for (const auto& [k, c] : count) labels.push_back(k);
  std::stable_sort(labels.begin(), labels.end(), [&](int a, int b) { return count[a] > count[b]; });
  if (labels_used) *labels_used = static_cast<int>(labels.size());

  PottsProblem fine;
  fine.nodes = n;
  // Seeds: the pixels of the square of `seed_radius` around each vote that the graph connects to
  // it inside the square take its turn; where seeds of different turns meet neither is imposed.
  constexpr int kConflict = std::numeric_limits<int>::min() + 2;
  fine.fixed.assign(n, kFreeTurn);
  {
    std::vector<int> stamp(n, -1), queue;
    for (size_t s = 0; s < seeds.size(); ++s) {
      const auto [start, k] = seeds[s];
      const cv::Point c = pixel[start];
      queue.assign(1, start);
      stamp[start] = static_cast<int>(s);
      for (size_t head = 0; head < queue.size(); ++head) {
        const int i = queue[head];
        fine.fixed[i] = fine.fixed[i] == kFreeTurn || fine.fixed[i] == k ? k : kConflict;
        const cv::Point p = pixel[i];
        for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
          const cv::Point q = p + d;
          if (std::abs(q.x - c.x) > seed_radius || std::abs(q.y - c.y) > seed_radius) continue;
          const int j = linked(p, q);
          if (j >= 0 && stamp[j] != static_cast<int>(s)) stamp[j] = static_cast<int>(s), queue.push_back(j);
        }
      }
    }
    for (int& f : fine.fixed)
      if (f == kConflict) f = kFreeTurn;
  }
  // Separating two neighbours costs exp(−(c/c0)²), c the larger cost of the two and c0 twice the
  // median cost (the noise): about 0.8 on a smooth surface, below 0.04 at 3.7× the median.
  double c0 = 1;
  if (!costs.empty()) {
    std::nth_element(costs.begin(), costs.begin() + costs.size() / 2, costs.end());
    c0 = std::max(2.0 * costs[costs.size() / 2], 1e-3);
  }
  fine.links.reserve(static_cast<size_t>(n) * 2);
  for (int i = 0; i < n; ++i) {
    const cv::Point p = pixel[i];
    for (const cv::Point d : {cv::Point(1, 0), cv::Point(0, 1)}) {
      const int j = linked(p, p + d);
      if (j < 0) continue;
      const double c = std::max(cost.ptr<float>(p.y)[p.x], cost.ptr<float>(p.y + d.y)[p.x + d.x]) / c0;
      fine.links.push_back({i, j, std::isfinite(c) ? std::exp(-c * c) : 0.0});
    }
  }

  // Coarse to fine: a max-flow over a megapixel grid takes seconds. First the pixels of each
  // 8×8 block that links stronger than kStrong join (a smooth patch of one surface) become one
  // node, linked to the others by the sum of the links between them, which is the same problem
  // with those pixels kept together; then the pixels within 8 of where its turns meet are solved
  // again one by one, the others staying as they are.
  constexpr int kBlock = 8;
  constexpr double kStrong = 0.5;
  std::vector<int> group(n);
  int groups = 0;
  {
    std::vector<int> root(n);
    for (int i = 0; i < n; ++i) root[i] = i;
    const auto find = [&](int i) {
      while (root[i] != i) i = root[i] = root[root[i]];
      return i;
    };
    for (const auto& l : fine.links) {
      const cv::Point a = pixel[l.p], b = pixel[l.q];
      if (l.weight >= kStrong && a.x / kBlock == b.x / kBlock && a.y / kBlock == b.y / kBlock) {
        const int ra = find(l.p), rb = find(l.q);
        if (ra != rb) root[std::max(ra, rb)] = std::min(ra, rb);
      }
    }
    for (int i = 0; i < n; ++i) group[i] = find(i) == i ? groups++ : group[find(i)];
  }
  PottsProblem coarse;
  coarse.nodes = groups;
  coarse.fixed.assign(groups, kFreeTurn);
  {
    std::vector<char> conflict(groups, 0);
    for (int i = 0; i < n; ++i) {
      const int f = fine.fixed[i];
      if (f == kFreeTurn) continue;
      int& g = coarse.fixed[group[i]];
      if (g == kFreeTurn) g = f;
      else if (g != f) conflict[group[i]] = 1;
    }
    for (int g = 0; g < groups; ++g)
      if (conflict[g]) coarse.fixed[g] = kFreeTurn;
    std::vector<PottsProblem::Link> between;
    for (const auto& l : fine.links) {
      const int a = group[l.p], b = group[l.q];
      if (a != b) between.push_back({std::min(a, b), std::max(a, b), l.weight});
    }
    std::sort(between.begin(), between.end(),
              [](const auto& x, const auto& y) { return x.p != y.p ? x.p < y.p : x.q < y.q; });
    for (const auto& l : between) {
      if (!coarse.links.empty() && coarse.links.back().p == l.p && coarse.links.back().q == l.q)
        coarse.links.back().weight += l.weight;
      else
        coarse.links.push_back(l);
    }
  }
  std::vector<int> coarse_label(groups, labels[0]);
  for (int g = 0; g < groups; ++g)
    if (coarse.fixed[g] != kFreeTurn) coarse_label[g] = coarse.fixed[g];
  ExpandPotts(coarse, labels, &coarse_label);

  std::vector<int> label(n);
  for (int i = 0; i < n; ++i) label[i] = fine.fixed[i] != kFreeTurn ? fine.fixed[i] : coarse_label[group[i]];
  // The band: pixels within kBlock (Chebyshev) of a link between different turns.
  cv::Mat band(area.size(), CV_8U, cv::Scalar(0));
  for (const auto& l : fine.links) {
    if (label[l.p] == label[l.q]) continue;
    const cv::Point a = pixel[l.p];
    cv::rectangle(band, cv::Rect(a.x - kBlock, a.y - kBlock, 2 * kBlock + 2, 2 * kBlock + 2), cv::Scalar(255), cv::FILLED);
  }
  std::vector<int> local(n, -1), members;
  for (int i = 0; i < n; ++i)
    if (band.ptr<uint8_t>(pixel[i].y)[pixel[i].x]) local[i] = static_cast<int>(members.size()), members.push_back(i);
  if (!members.empty()) {
    PottsProblem refine;
    refine.nodes = static_cast<int>(members.size());
    refine.fixed.resize(members.size());
    refine.anchors.resize(members.size());
    std::vector<int> band_label(members.size());
    for (size_t m = 0; m < members.size(); ++m) refine.fixed[m] = fine.fixed[members[m]], band_label[m] = label[members[m]];
    for (const auto& l : fine.links) {
      const int a = local[l.p], b = local[l.q];
      if (a >= 0 && b >= 0) refine.links.push_back({a, b, l.weight});
      else if (a >= 0) refine.anchors[a].push_back({label[l.q], l.weight});
      else if (b >= 0) refine.anchors[b].push_back({label[l.p], l.weight});
    }
    ExpandPotts(refine, labels, &band_label);
    for (size_t m = 0; m < members.size(); ++m) label[members[m]] = band_label[m];
  }
  for (int i = 0; i < n; ++i) turns->ptr<int>(pixel[i].y)[pixel[i].x] = label[i];
}

void ReseedSplitRegions(const cv::Mat& wrapped, const cv::Mat& modulation, const cv::Mat& relative,
                        const cv::Mat& regions, const std::vector<TurnVote>& votes, int edge_erosion_px,
                        AbsoluteReport* report, cv::Mat* absolute, base::Status* resolved) {
  if (regions.empty()) return;
  std::vector<char> split(report->regions.size(), 0);
  bool any = false;
  for (size_t r = 0; r < report->regions.size(); ++r) {
    const RegionTurns& rt = report->regions[r];
    if (!rt.resolved && rt.votes >= 2) split[r] = 1, any = true;
  }
  if (!any) return;
  cv::Mat area(regions.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < regions.rows; ++y) {
    const int* reg = regions.ptr<int>(y);
    uint8_t* a = area.ptr<uint8_t>(y);
    for (int x = 0; x < regions.cols; ++x) a[x] = reg[x] >= 0 && split[reg[x]] ? 255 : 0;
  }
  // Where the phase is continuous modulo 2π across an edge the change of slope may still show,
  // and the modulation changes (another surface: albedo, distance, orientation).
  const cv::Mat cost = PhaseDerivativeQuality(wrapped, area) + 2.0 * PhaseCurvature(wrapped, area) +
                       6.0 * LogModulationStep(modulation, area);
  cv::Mat turns;
  int labels = 0;
  // Radius: beyond a marker's footprint (a 21-pixel crosshair is about 28 camera pixels).
  CutTurnLabels(relative, area, cost, votes, 24, &turns, &labels);
  // Where two turns meet is a depth edge: the pixels on it and within edge_erosion_px of it mix
  // both surfaces.
  cv::Mat edge(area.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < area.rows; ++y) {
    const int* k = turns.ptr<int>(y);
    const int* below = y + 1 < area.rows ? turns.ptr<int>(y + 1) : nullptr;
    uint8_t* e = edge.ptr<uint8_t>(y);
    for (int x = 0; x < area.cols; ++x) {
      if (k[x] == kNoTurn) continue;
      if (x + 1 < area.cols && k[x + 1] != kNoTurn && k[x + 1] != k[x]) e[x] = e[x + 1] = 255;
      if (below && below[x] != kNoTurn && below[x] != k[x]) e[x] = edge.ptr<uint8_t>(y + 1)[x] = 255;
    }
  }
  if (edge_erosion_px > 0) {
    const int size = 2 * edge_erosion_px + 1;
    cv::dilate(edge, edge, cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(size, size)));
  }
  long filled = 0;
  for (int y = 0; y < area.rows; ++y) {
    const uint8_t* a = area.ptr<uint8_t>(y);
    const uint8_t* e = edge.ptr<uint8_t>(y);
    const int* k = turns.ptr<int>(y);
    const float* rel = relative.ptr<float>(y);
    float* out = absolute->ptr<float>(y);
    for (int x = 0; x < area.cols; ++x)
      if (a[x] && !e[x] && k[x] != kNoTurn) out[x] = static_cast<float>(rel[x] + kTwoPi * k[x]), ++filled;
  }
  for (size_t r = 0; r < report->regions.size(); ++r) {
    if (!split[r]) continue;
    RegionTurns& rt = report->regions[r];
    rt.resolved = true;
    ++report->resolved_regions;
    report->unresolved_pixels -= rt.pixels;
    report->notes.push_back("region " + std::to_string(r) + ": its markers disagree (" + std::to_string(rt.agreeing) +
                            " of " + std::to_string(rt.votes) + " on one turn), so it was cut into " +
                            std::to_string(labels) + " parts of one turn each along its weakest edges");
  }
  if (filled > 0) *resolved = base::Status::Ok();
}

}  // namespace fringe::decode
