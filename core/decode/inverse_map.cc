#include "core/decode/inverse_map.h"

#include <algorithm>
#include <cmath>

#include "core/base/parallel.h"

namespace fringe::decode {

using base::Status;

bool InverseMapOptions::Check(std::string* why) const {
  if (!(max_edge_px >= 0 && max_edge_px < 1e6)) {
    if (why) *why = "max_edge_px: must be >= 0 (0 = automatic)";
    return false;
  }
  if (!(min_area_px2 >= 0 && min_area_px2 < 1e6)) {
    if (why) *why = "min_area_px2: must be >= 0";
    return false;
  }
  if (threads < 0 || threads > 64) {
    if (why) *why = "threads: must be in [0, 64] (0 = all)";
    return false;
  }
  return true;
}

namespace {

// The homography from the unit square (s, t) to the quad p0 (0,0), p1 (1,0), p2 (1,1), p3 (0,1)
// (Heckbert's closed form), as a row-major 3×3.
bool SquareToQuad(const cv::Point2d p[4], double m[9]) {
  const double sx = p[0].x - p[1].x + p[2].x - p[3].x, sy = p[0].y - p[1].y + p[2].y - p[3].y;
  double g = 0, h = 0;
  if (std::fabs(sx) > 1e-12 || std::fabs(sy) > 1e-12) {
    const double dx1 = p[1].x - p[2].x, dx2 = p[3].x - p[2].x, dy1 = p[1].y - p[2].y, dy2 = p[3].y - p[2].y;
    const double den = dx1 * dy2 - dx2 * dy1;
    if (std::fabs(den) < 1e-12) return false;
    g = (sx * dy2 - dx2 * sy) / den;
    h = (dx1 * sy - sx * dy1) / den;
  }
  m[0] = p[1].x - p[0].x + g * p[1].x;
  m[1] = p[3].x - p[0].x + h * p[3].x;
  m[2] = p[0].x;
  m[3] = p[1].y - p[0].y + g * p[1].y;
  m[4] = p[3].y - p[0].y + h * p[3].y;
  m[5] = p[0].y;
  m[6] = g;
  m[7] = h;
  m[8] = 1;
  return true;
}

bool Invert3(const double m[9], double inv[9]) {
  const double a = m[4] * m[8] - m[5] * m[7], b = m[5] * m[6] - m[3] * m[8], c = m[3] * m[7] - m[4] * m[6];
  const double det = m[0] * a + m[1] * b + m[2] * c;
  if (std::fabs(det) < 1e-15) return false;
  const double k = 1.0 / det;
  inv[0] = a * k;
  inv[1] = (m[2] * m[7] - m[1] * m[8]) * k;
  inv[2] = (m[1] * m[5] - m[2] * m[4]) * k;
  inv[3] = b * k;
  inv[4] = (m[0] * m[8] - m[2] * m[6]) * k;
  inv[5] = (m[2] * m[3] - m[0] * m[5]) * k;
  inv[6] = c * k;
  inv[7] = (m[1] * m[6] - m[0] * m[7]) * k;
  inv[8] = (m[0] * m[4] - m[1] * m[3]) * k;
  return true;
}

bool Convex(const cv::Point2d p[4], double* area) {
  double a = 0;
  int sign = 0;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d& p0 = p[k];
    const cv::Point2d& p1 = p[(k + 1) % 4];
    const cv::Point2d& p2 = p[(k + 2) % 4];
    const double cross = (p1.x - p0.x) * (p2.y - p1.y) - (p1.y - p0.y) * (p2.x - p1.x);
    const int s = cross > 1e-12 ? 1 : cross < -1e-12 ? -1 : 0;
    if (s != 0) {
      if (sign != 0 && s != sign) return false;
      sign = s;
    }
    a += p0.x * p1.y - p1.x * p0.y;
  }
  *area = 0.5 * std::fabs(a);
  return sign != 0;
}

}  // namespace

Status InverseProjectorMap(const cv::Mat& u, const cv::Mat& v, cv::Size projector,
                           const InverseMapOptions& options, cv::Mat* inverse, InverseMapReport* report) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("inverse map: " + why);
  if (u.type() != CV_32F || v.type() != CV_32F || u.size() != v.size() || u.empty())
    return Status::InvalidArgument("inverse map: u and v must be CV_32F maps of one size");
  if (projector.width < 1 || projector.height < 1) return Status::InvalidArgument("inverse map: empty projector");
  *report = InverseMapReport{};
  const int w = u.cols, h = u.rows;
  double max_edge = options.max_edge_px;
  if (max_edge <= 0) {
    // The typical projector distance between neighbouring camera pixels.
    std::vector<float> edges;
    // A sample of every 5th pixel each way (~100 k edges at 1280x1024) gives the median.
    for (int y = 0; y + 1 < h; y += 5)
      for (int x = 0; x + 1 < w; x += 5) {
        const float a = u.ptr<float>(y)[x], b = u.ptr<float>(y)[x + 1], c = v.ptr<float>(y)[x], d = v.ptr<float>(y)[x + 1];
        const float e = u.ptr<float>(y + 1)[x], f = v.ptr<float>(y + 1)[x];
        if (std::isfinite(a) && std::isfinite(b) && std::isfinite(c) && std::isfinite(d))
          edges.push_back(std::hypot(b - a, d - c));
        if (std::isfinite(a) && std::isfinite(e) && std::isfinite(c) && std::isfinite(f))
          edges.push_back(std::hypot(e - a, f - c));
      }
    double median = 1;
    if (!edges.empty()) {
      std::nth_element(edges.begin(), edges.begin() + edges.size() / 2, edges.end());
      median = edges[edges.size() / 2];
    }
    max_edge = 4.0 * median + 1.0;
  }
  report->max_edge_px = max_edge;
  // Quads in row bands, one band per thread, each accumulating into its own sums (merged below).
  const int bands = options.threads > 0 ? std::min(options.threads, 8) : std::max(1, std::min(cv::getNumThreads(), 8));
  std::vector<cv::Mat> sums(bands), counts(bands);
  std::vector<long> quads(bands, 0), discontinuous(bands, 0), degenerate(bands, 0);
  const double max_edge2 = max_edge * max_edge;
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& range) {
    for (int band = range.start; band < range.end; ++band) {
      cv::Mat& sum = sums[band];
      cv::Mat& count = counts[band];
      sum = cv::Mat(projector, CV_64FC2, cv::Scalar(0, 0));
      count = cv::Mat(projector, CV_32S, cv::Scalar(0));
      const int y_begin = (h - 1) * band / bands, y_end = (h - 1) * (band + 1) / bands;
      for (int y = y_begin; y < y_end; ++y) {
        const float* u0 = u.ptr<float>(y);
        const float* u1 = u.ptr<float>(y + 1);
        const float* v0 = v.ptr<float>(y);
        const float* v1 = v.ptr<float>(y + 1);
        for (int x = 0; x + 1 < w; ++x) {
          const cv::Point2d p[4] = {{u0[x], v0[x]}, {u0[x + 1], v0[x + 1]}, {u1[x + 1], v1[x + 1]}, {u1[x], v1[x]}};
          bool finite = true;
          for (const auto& q : p) finite = finite && std::isfinite(q.x) && std::isfinite(q.y);
          if (!finite) continue;
          ++quads[band];
          double longest2 = 0;
          for (int a = 0; a < 4; ++a)
            for (int b = a + 1; b < 4; ++b) {
              const double dx = p[a].x - p[b].x, dy = p[a].y - p[b].y;
              longest2 = std::max(longest2, dx * dx + dy * dy);
            }
          if (longest2 > max_edge2) {
            ++discontinuous[band];
            continue;
          }
          double lo_x = p[0].x, hi_x = p[0].x, lo_y = p[0].y, hi_y = p[0].y;
          for (const auto& q : p) {
            lo_x = std::min(lo_x, q.x), hi_x = std::max(hi_x, q.x);
            lo_y = std::min(lo_y, q.y), hi_y = std::max(hi_y, q.y);
          }
          const int ax0 = std::max(0, static_cast<int>(std::ceil(lo_x - 1e-9)));
          const int ax1 = std::min(projector.width - 1, static_cast<int>(std::floor(hi_x + 1e-9)));
          const int ay0 = std::max(0, static_cast<int>(std::ceil(lo_y - 1e-9)));
          const int ay1 = std::min(projector.height - 1, static_cast<int>(std::floor(hi_y + 1e-9)));
          // A quad smaller than a projector pixel often covers none (nearly half of them when a
          // camera pixel sees 0.75 projector pixels): nothing to set up for it.
          if (ax0 > ax1 || ay0 > ay1) continue;
          double area = 0, m[9], inv[9];
          if (!Convex(p, &area) || area < options.min_area_px2 || !SquareToQuad(p, m) || !Invert3(m, inv)) {
            ++degenerate[band];
            continue;
          }
          constexpr double kTol = 1e-6;
          for (int ay = ay0; ay <= ay1; ++ay) {
            for (int ax = ax0; ax <= ax1; ++ax) {
              const double wz = inv[6] * ax + inv[7] * ay + inv[8];
              if (std::fabs(wz) < 1e-15) continue;
              const double s = (inv[0] * ax + inv[1] * ay + inv[2]) / wz;
              const double t = (inv[3] * ax + inv[4] * ay + inv[5]) / wz;
              if (s < -kTol || s > 1 + kTol || t < -kTol || t > 1 + kTol) continue;
              sum.at<cv::Vec2d>(ay, ax) += cv::Vec2d(x + std::clamp(s, 0.0, 1.0), y + std::clamp(t, 0.0, 1.0));
              ++count.at<int>(ay, ax);
            }
          }
        }
      }
    }
  });
  cv::Mat sum = sums[0], count = counts[0];
  for (int band = 1; band < bands; ++band) {
    sum += sums[band];
    count += counts[band];
  }
  for (int band = 0; band < bands; ++band) {
    report->quads += quads[band];
    report->discontinuous += discontinuous[band];
    report->degenerate += degenerate[band];
  }
  inverse->create(projector, CV_32FC2);
  for (int y = 0; y < projector.height; ++y) {
    cv::Vec2f* out = inverse->ptr<cv::Vec2f>(y);
    const cv::Vec2d* s = sum.ptr<cv::Vec2d>(y);
    const int* n = count.ptr<int>(y);
    for (int x = 0; x < projector.width; ++x) {
      if (n[x] > 0) {
        out[x] = cv::Vec2f(static_cast<float>(s[x][0] / n[x]), static_cast<float>(s[x][1] / n[x]));
        ++report->filled;
      } else {
        out[x] = cv::Vec2f(NAN, NAN);
      }
    }
  }
  return Status::Ok();
}

bool LookupInverseMap(const cv::Mat& inverse_i, double pu, double pv, cv::Point2f* out, bool nearest_fallback) {
  CV_Assert(inverse_i.type() == CV_32FC2);
  const cv::Size proj = inverse_i.size();
  if (!std::isfinite(pu) || !std::isfinite(pv)) return false;
  const int x0 = static_cast<int>(std::floor(pu)), y0 = static_cast<int>(std::floor(pv));
  const double fx = pu - x0, fy = pv - y0;
  // Bilinear over the projector pixels of non-zero weight (an integer position needs only itself).
  if (x0 >= 0 && y0 >= 0 && x0 < proj.width && y0 < proj.height) {
    cv::Vec2d sum(0, 0);
    double weight = 0;
    bool complete = true;
    for (int j = 0; j < 2 && complete; ++j)
      for (int i = 0; i < 2 && complete; ++i) {
        const double wgt = (i ? fx : 1 - fx) * (j ? fy : 1 - fy);
        if (wgt <= 1e-9) continue;
        if (x0 + i >= proj.width || y0 + j >= proj.height) {
          complete = false;
          break;
        }
        const cv::Vec2f c = inverse_i.at<cv::Vec2f>(y0 + j, x0 + i);
        if (!std::isfinite(c[0])) {
          complete = false;
          break;
        }
        sum += wgt * cv::Vec2d(c[0], c[1]);
        weight += wgt;
      }
    if (complete && weight > 0) {
      *out = cv::Point2f(static_cast<float>(sum[0] / weight), static_cast<float>(sum[1] / weight));
      return true;
    }
  }
  if (!nearest_fallback) return false;
  const int xn = static_cast<int>(std::lround(pu)), yn = static_cast<int>(std::lround(pv));
  if (xn < 0 || yn < 0 || xn >= proj.width || yn >= proj.height) return false;
  const cv::Vec2f r = inverse_i.at<cv::Vec2f>(yn, xn);
  if (!std::isfinite(r[0])) return false;
  *out = cv::Point2f(r[0], r[1]);
  return true;
}

Status MatchThroughProjector(const cv::Mat& u0, const cv::Mat& v0, const cv::Mat& inverse_i, const cv::Mat& u_i,
                             const cv::Mat& v_i, double round_trip_px, cv::Mat* match, MatchReport* report) {
  if (u0.type() != CV_32F || v0.type() != CV_32F || u0.size() != v0.size())
    return Status::InvalidArgument("match: camera 0's u and v must be CV_32F maps of one size");
  if (u_i.type() != CV_32F || v_i.type() != CV_32F || u_i.size() != v_i.size())
    return Status::InvalidArgument("match: camera i's u and v must be CV_32F maps of one size");
  if (inverse_i.type() != CV_32FC2 || inverse_i.empty())
    return Status::InvalidArgument("match: the inverse map must be CV_32FC2");
  if (!(round_trip_px > 0)) return Status::InvalidArgument("match: round_trip_px must be > 0");
  *report = MatchReport{};
  match->create(u0.size(), CV_32FC2);
  auto lookup = [&](double pu, double pv, cv::Point2f* out) { return LookupInverseMap(inverse_i, pu, pv, out); };
  for (int y = 0; y < u0.rows; ++y) {
    cv::Vec2f* out = match->ptr<cv::Vec2f>(y);
    for (int x = 0; x < u0.cols; ++x) {
      out[x] = cv::Vec2f(NAN, NAN);
      const float pu = u0.ptr<float>(y)[x], pv = v0.ptr<float>(y)[x];
      if (!std::isfinite(pu) || !std::isfinite(pv)) continue;
      ++report->candidates;
      cv::Point2f m;
      if (!lookup(pu, pv, &m)) {
        ++report->no_inverse;
        continue;
      }
      const int mx = static_cast<int>(std::lround(m.x)), my = static_cast<int>(std::lround(m.y));
      bool ok = mx >= 0 && my >= 0 && mx < u_i.cols && my < u_i.rows;
      if (ok) {
        const float bu = u_i.ptr<float>(my)[mx], bv = v_i.ptr<float>(my)[mx];
        ok = std::isfinite(bu) && std::isfinite(bv) && std::hypot(bu - pu, bv - pv) <= round_trip_px;
      }
      if (!ok) {
        ++report->round_trip;
        continue;
      }
      out[x] = cv::Vec2f(m.x, m.y);
      ++report->matched;
    }
  }
  return Status::Ok();
}

Status AverageDisparity(const std::vector<cv::Mat>& matches, const std::vector<double>& baselines,
                        double target_baseline, cv::Mat* disparity) {
  if (matches.empty() || matches.size() != baselines.size())
    return Status::InvalidArgument("disparity: one baseline per matched camera");
  for (size_t i = 0; i < matches.size(); ++i) {
    if (matches[i].type() != CV_32FC2 || matches[i].size() != matches[0].size())
      return Status::InvalidArgument("disparity: matches must be CV_32FC2 maps of one size");
    if (!(std::fabs(baselines[i]) > 0)) return Status::InvalidArgument("disparity: a baseline must be non-zero");
  }
  disparity->create(matches[0].size(), CV_32F);
  base::ParallelForRows(matches[0].rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      float* d = disparity->ptr<float>(y);
      for (int x = 0; x < matches[0].cols; ++x) {
        double sum = 0;
        int n = 0;
        for (size_t i = 0; i < matches.size(); ++i) {
          const cv::Vec2f m = matches[i].ptr<cv::Vec2f>(y)[x];
          if (!std::isfinite(m[0])) continue;
          sum += std::fabs(target_baseline / baselines[i]) * std::hypot(m[0] - x, m[1] - y);
          ++n;
        }
        d[x] = n > 0 ? static_cast<float>(sum / n) : NAN;
      }
    }
  });
  return Status::Ok();
}

}  // namespace fringe::decode
