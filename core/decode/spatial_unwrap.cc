#include "core/decode/spatial_unwrap.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/base/parallel.h"
#include "core/decode/fast_math.h"

namespace fringe::decode {
using base::Status;

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kTwoPi = 6.283185307179586f;
constexpr float kInvTwoPi = 0.15915494309189535f;
const float kQualityMax = kPi * std::sqrt(2.0f);

// The wrapped difference a − b in [−π, π].
inline float Wrap(float d) { return WrapPi(d); }

// ψ moved by whole turns next to φ.
inline float Follow(float phi, float psi) { return psi + kTwoPi * RoundNearest((phi - psi) * kInvTwoPi); }

cv::Mat ValidMap(const cv::Mat& wrapped, const cv::Mat& mask) {
  cv::Mat valid(wrapped.size(), CV_8U);
  base::ParallelForRows(wrapped.rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const float* p = wrapped.ptr<float>(y);
      const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(y);
      uint8_t* v = valid.ptr<uint8_t>(y);
      for (int x = 0; x < wrapped.cols; ++x) v[x] = (std::isfinite(p[x]) && (!m || m[x])) ? 255 : 0;
    }
  });
  return valid;
}

// Flood fill of one region from `start`, lowest quality bucket first.
void FloodRegion(const cv::Mat& wrapped, const cv::Mat& quality, const cv::Mat& regions, int region, cv::Point start,
                 int bins, std::vector<std::vector<int32_t>>& buckets, cv::Mat* unwrapped) {
  const int w = wrapped.cols, h = wrapped.rows;
  const float* psi = wrapped.ptr<float>();
  const float* q = quality.ptr<float>();
  const int32_t* lab = regions.ptr<int32_t>();
  float* phi = unwrapped->ptr<float>();
  const float to_bin = bins / kQualityMax;
  auto bin_of = [&](int i) { return std::min(bins - 1, static_cast<int>(q[i] * to_bin)); };
  for (auto& b : buckets) b.clear();
  const int s = start.y * w + start.x;
  phi[s] = psi[s];
  int current = bin_of(s);
  buckets[current].push_back(s);
  auto visit = [&](int from, int to) {
    if (lab[to] != region || !std::isnan(phi[to])) return;
    phi[to] = Follow(phi[from], psi[to]);
    const int b = bin_of(to);
    buckets[b].push_back(to);
    current = std::min(current, b);
  };
  for (;;) {
    while (current < bins && buckets[current].empty()) ++current;
    if (current == bins) break;
    const int i = buckets[current].back();
    buckets[current].pop_back();
    const int x = i % w, y = i / w;
    if (x > 0) visit(i, i - 1);
    if (x + 1 < w) visit(i, i + 1);
    if (y > 0) visit(i, i - w);
    if (y + 1 < h) visit(i, i + w);
  }
}

// Scan-line unwrapping of every valid pixel from `start` (one path for all of them, as the
// method has).
void Raster(const cv::Mat& wrapped, const cv::Mat& valid, cv::Point start, cv::Mat* unwrapped) {
  const int w = wrapped.cols, h = wrapped.rows;
  // The start column, up and down from the start pixel.
  std::vector<float> column(h, NAN);
  auto along_column = [&](int from, int to, int step) {
    float last = NAN;
    for (int y = from; y != to; y += step) {
      if (!valid.at<uint8_t>(y, start.x)) continue;
      const float psi = wrapped.at<float>(y, start.x);
      last = std::isnan(last) ? psi : Follow(last, psi);
      column[y] = last;
    }
  };
  along_column(start.y, -1, -1);
  along_column(start.y, h, 1);  // starts from the start pixel's wrapped phase again: the same value
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const float* psi = wrapped.ptr<float>(y);
      const uint8_t* v = valid.ptr<uint8_t>(y);
      float* phi = unwrapped->ptr<float>(y);
      // The row's anchor: the start column, else the valid pixel nearest it, placed next to the
      // column's value of the nearest row that has one (the scan-line method's vertical path).
      int anchor = -1;
      float anchor_phi = NAN;
      if (!std::isnan(column[y])) {
        anchor = start.x;
        anchor_phi = column[y];
      } else {
        for (int d = 1; d < w && anchor < 0; ++d) {
          if (start.x - d >= 0 && v[start.x - d]) anchor = start.x - d;
          else if (start.x + d < w && v[start.x + d]) anchor = start.x + d;
        }
        if (anchor < 0) continue;
        float near = NAN;
        for (int d = 1; d < h && std::isnan(near); ++d) {
          if (y - d >= 0 && !std::isnan(column[y - d])) near = column[y - d];
          else if (y + d < h && !std::isnan(column[y + d])) near = column[y + d];
        }
        anchor_phi = std::isnan(near) ? psi[anchor] : Follow(near, psi[anchor]);
      }
      phi[anchor] = anchor_phi;
      float last = anchor_phi;
      for (int x = anchor + 1; x < w; ++x)
        if (v[x]) last = phi[x] = Follow(last, psi[x]);
      last = anchor_phi;
      for (int x = anchor - 1; x >= 0; --x)
        if (v[x]) last = phi[x] = Follow(last, psi[x]);
    }
  });
}

}  // namespace

const char* SpatialMethodName(SpatialMethod m) {
  switch (m) {
    case SpatialMethod::kQualityGuided: return "quality";
    case SpatialMethod::kRaster: return "raster";
  }
  return "?";
}

bool SpatialUnwrapOptions::Check(std::string* why) const {
  if (bins < 1 || bins > 65536) return (why ? *why = "bins: must be in [1, 65536]" : "", false);
  if (min_region_pixels < 1) return (why ? *why = "min_region_pixels: must be at least 1" : "", false);
  return true;
}

cv::Mat PhaseDerivativeQuality(const cv::Mat& wrapped, const cv::Mat& valid) {
  CV_Assert(wrapped.type() == CV_32F && valid.type() == CV_8U && valid.size() == wrapped.size());
  cv::Mat q(wrapped.size(), CV_32F);
  const int w = wrapped.cols, h = wrapped.rows;
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const float* p = wrapped.ptr<float>(y);
      const uint8_t* v = valid.ptr<uint8_t>(y);
      const float* pu = y > 0 ? wrapped.ptr<float>(y - 1) : nullptr;
      const float* pd = y + 1 < h ? wrapped.ptr<float>(y + 1) : nullptr;
      const uint8_t* vu = y > 0 ? valid.ptr<uint8_t>(y - 1) : nullptr;
      const uint8_t* vd = y + 1 < h ? valid.ptr<uint8_t>(y + 1) : nullptr;
      float* out = q.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        if (!v[x]) {
          out[x] = NAN;
          continue;
        }
        float du = 0, dv = 0;
        if (x > 0 && v[x - 1]) du = std::max(du, std::fabs(Wrap(p[x] - p[x - 1])));
        if (x + 1 < w && v[x + 1]) du = std::max(du, std::fabs(Wrap(p[x + 1] - p[x])));
        if (vu && vu[x]) dv = std::max(dv, std::fabs(Wrap(p[x] - pu[x])));
        if (vd && vd[x]) dv = std::max(dv, std::fabs(Wrap(pd[x] - p[x])));
        out[x] = std::sqrt(du * du + dv * dv);
      }
    }
  });
  return q;
}

Status UnwrapSpatial(const cv::Mat& wrapped, const cv::Mat& mask, const SpatialUnwrapOptions& o,
                     SpatialUnwrapResult* out) {
  std::string why;
  if (!o.Check(&why)) return Status::BadInput("spatial unwrapping: " + why);
  if (wrapped.empty() || wrapped.type() != CV_32F || wrapped.channels() != 1)
    return Status::BadInput("spatial unwrapping: the wrapped phase must be a non-empty single-channel float map");
  if (!mask.empty() && (mask.type() != CV_8U || mask.size() != wrapped.size()))
    return Status::BadInput("spatial unwrapping: the mask must be 8-bit and " + std::to_string(wrapped.cols) + "x" +
                            std::to_string(wrapped.rows) + " like the phase");
  if (o.reference.x >= wrapped.cols || o.reference.y >= wrapped.rows || o.reference.x < -1 || o.reference.y < -1 ||
      ((o.reference.x < 0) != (o.reference.y < 0)))
    return Status::BadInput("spatial unwrapping: reference pixel (" + std::to_string(o.reference.x) + ", " +
                            std::to_string(o.reference.y) + ") is outside the " + std::to_string(wrapped.cols) +
                            "x" + std::to_string(wrapped.rows) + " map");
  const cv::Mat src = wrapped.isContinuous() ? wrapped : wrapped.clone();
  const cv::Mat valid = ValidMap(src, mask);
  SpatialUnwrapResult r;
  r.quality = PhaseDerivativeQuality(src, valid);

  // Regions: 4-connected components of the valid pixels, relabelled largest first.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(valid, labels, stats, centroids, 4, CV_32S) - 1;
  if (n <= 0) return Status::NoSignal("spatial unwrapping: no valid phase pixel (all NaN or masked)");
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return stats.at<int>(a + 1, cv::CC_STAT_AREA) > stats.at<int>(b + 1, cv::CC_STAT_AREA);
  });
  std::vector<int> rank(n + 1, -1);
  for (int i = 0; i < n; ++i) rank[order[i] + 1] = i;
  r.regions.create(src.size(), CV_32S);
  r.region_list.resize(n);
  std::vector<float> best(n, std::numeric_limits<float>::infinity());
  std::vector<double> best_d2(n, 0);
  const double cx = 0.5 * (src.cols - 1), cy = 0.5 * (src.rows - 1);
  for (int y = 0; y < src.rows; ++y) {
    const int32_t* l = labels.ptr<int32_t>(y);
    const float* q = r.quality.ptr<float>(y);
    int32_t* g = r.regions.ptr<int32_t>(y);
    for (int x = 0; x < src.cols; ++x) {
      const int k = rank[l[x]];
      g[x] = k;
      if (k < 0) continue;
      UnwrapRegion& reg = r.region_list[k];
      ++reg.pixels;
      const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
      if (q[x] < best[k] || (q[x] == best[k] && d2 < best_d2[k])) {
        best[k] = q[x];
        best_d2[k] = d2;
        reg.start = {x, y};
      }
    }
  }
  if (o.reference.x >= 0) {
    r.chosen = r.regions.at<int32_t>(o.reference);
    if (r.chosen < 0)
      return Status::NoSignal("spatial unwrapping: the reference pixel (" + std::to_string(o.reference.x) + ", " +
                              std::to_string(o.reference.y) + ") has no valid phase (NaN or masked)");
    r.region_list[r.chosen].start = o.reference;
  } else {
    r.chosen = 0;
  }
  // Nothing to unwrap: every region (or the only one asked for) is too small.
  const int asked = o.all_regions ? 0 : r.chosen;
  if (r.region_list[asked].pixels < o.min_region_pixels)
    return Status::NoSignal("spatial unwrapping: the " + std::string(o.reference.x >= 0 && !o.all_regions ? "reference" : "largest") +
                            " region has " + std::to_string(r.region_list[asked].pixels) +
                            " valid pixels, fewer than min_region_pixels " + std::to_string(o.min_region_pixels));

  r.unwrapped = cv::Mat(src.size(), CV_32F, cv::Scalar(NAN));
  if (o.method == SpatialMethod::kQualityGuided) {
    std::vector<std::vector<int32_t>> buckets(o.bins);
    for (int k = 0; k < n; ++k) {
      UnwrapRegion& reg = r.region_list[k];
      if (reg.pixels < o.min_region_pixels || (!o.all_regions && k != r.chosen)) continue;
      FloodRegion(src, r.quality, r.regions, k, reg.start, o.bins, buckets, &r.unwrapped);
      reg.unwrapped = true;
    }
  } else {
    // One scan-line path through every valid pixel, from the chosen region's start; then the
    // regions below min_region_pixels are cleared.
    Raster(src, valid, r.region_list[r.chosen].start, &r.unwrapped);
    for (int k = 0; k < n; ++k) {
      UnwrapRegion& reg = r.region_list[k];
      reg.unwrapped = reg.pixels >= o.min_region_pixels;
    }
    for (int y = 0; y < src.rows; ++y) {
      const int32_t* g = r.regions.ptr<int32_t>(y);
      float* phi = r.unwrapped.ptr<float>(y);
      for (int x = 0; x < src.cols; ++x)
        if (g[x] < 0 || !r.region_list[g[x]].unwrapped) phi[x] = NAN;
    }
  }
  r.failed = cv::Mat::zeros(src.size(), CV_8U);
  for (int y = 0; y < src.rows; ++y) {
    const uint8_t* v = valid.ptr<uint8_t>(y);
    const float* phi = r.unwrapped.ptr<float>(y);
    uint8_t* f = r.failed.ptr<uint8_t>(y);
    for (int x = 0; x < src.cols; ++x) {
      if (!v[x]) continue;
      if (std::isnan(phi[x])) {
        f[x] = 255;
        ++r.failed_pixels;
      } else {
        ++r.unwrapped_pixels;
      }
    }
  }
  *out = std::move(r);
  return Status::Ok();
}

TurnAgreement CompareUpToTurns(const cv::Mat& relative, const cv::Mat& reference, const cv::Mat& regions,
                               const cv::Mat& where) {
  CV_Assert(relative.type() == CV_32F && reference.type() == CV_32F && relative.size() == reference.size());
  CV_Assert(regions.empty() || (regions.type() == CV_32S && regions.size() == relative.size()));
  CV_Assert(where.empty() || (where.type() == CV_8U && where.size() == relative.size()));
  std::vector<std::vector<float>> differences;
  std::vector<int32_t> label_of(relative.total(), -1);
  for (int y = 0; y < relative.rows; ++y) {
    const float* a = relative.ptr<float>(y);
    const float* b = reference.ptr<float>(y);
    for (int x = 0; x < relative.cols; ++x) {
      if (!std::isfinite(a[x]) || !std::isfinite(b[x]) || (!where.empty() && !where.at<uint8_t>(y, x))) continue;
      const int k = regions.empty() ? 0 : regions.at<int32_t>(y, x);
      if (k < 0) continue;
      if (k >= static_cast<int>(differences.size())) differences.resize(k + 1);
      differences[k].push_back(b[x] - a[x]);
      label_of[static_cast<size_t>(y) * relative.cols + x] = k;
    }
  }
  std::vector<double> offset(differences.size(), 0);
  for (size_t k = 0; k < differences.size(); ++k) {
    auto& d = differences[k];
    if (d.empty()) continue;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    offset[k] = kTwoPi * std::round(d[d.size() / 2] / kTwoPi);
  }
  TurnAgreement t;
  for (int y = 0; y < relative.rows; ++y) {
    const float* a = relative.ptr<float>(y);
    const float* b = reference.ptr<float>(y);
    for (int x = 0; x < relative.cols; ++x) {
      const int k = label_of[static_cast<size_t>(y) * relative.cols + x];
      if (k < 0) continue;
      ++t.compared;
      const double e = std::fabs(b[x] - a[x] - offset[k]);
      if (e <= kPi) {
        ++t.agreeing;
        t.worst_agreeing_rad = std::max(t.worst_agreeing_rad, e);
      }
    }
  }
  return t;
}

cv::Mat PhaseCurvature(const cv::Mat& wrapped, const cv::Mat& valid) {
  const int w = wrapped.cols, h = wrapped.rows;
  cv::Mat out(wrapped.size(), CV_32F);
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const float* p = wrapped.ptr<float>(y);
      const uint8_t* m = valid.ptr<uint8_t>(y);
      float* c = out.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        if (!m[x]) {
          c[x] = NAN;
          continue;
        }
        float v = 0;
        if (x > 0 && x + 1 < w && m[x - 1] && m[x + 1]) {
          const float cx = p[x + 1] - 2.0f * p[x] + p[x - 1];
          v = std::abs(WrapPi(cx));
        }
        if (y > 0 && y + 1 < h && valid.ptr<uint8_t>(y - 1)[x] && valid.ptr<uint8_t>(y + 1)[x]) {
          const float cy = wrapped.ptr<float>(y + 1)[x] - 2.0f * p[x] + wrapped.ptr<float>(y - 1)[x];
          v = std::max(v, std::abs(WrapPi(cy)));
        }
        c[x] = v;
      }
    }
  });
  return out;
}

cv::Mat LogModulationStep(const cv::Mat& modulation, const cv::Mat& valid) {
  cv::Mat lg;
  cv::log(cv::max(modulation, 1e-3f), lg);
  const int w = lg.cols, h = lg.rows;
  cv::Mat out(lg.size(), CV_32F);
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const float* l = lg.ptr<float>(y);
      const uint8_t* m = valid.ptr<uint8_t>(y);
      float* o = out.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        if (!m[x]) {
          o[x] = NAN;
          continue;
        }
        float v = 0;
        if (x > 0 && m[x - 1]) v = std::max(v, std::abs(l[x] - l[x - 1]));
        if (x + 1 < w && m[x + 1]) v = std::max(v, std::abs(l[x] - l[x + 1]));
        if (y > 0 && valid.ptr<uint8_t>(y - 1)[x]) v = std::max(v, std::abs(l[x] - lg.ptr<float>(y - 1)[x]));
        if (y + 1 < h && valid.ptr<uint8_t>(y + 1)[x]) v = std::max(v, std::abs(l[x] - lg.ptr<float>(y + 1)[x]));
        o[x] = v;
      }
    }
  });
  return out;
}

}  // namespace fringe::decode
