#include "core/decode/graycode.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numeric>
#include <random>
#include <type_traits>

#include "core/base/parallel.h"

namespace fringe::decode {

using base::Status;

const char* GrayLabelingName(GrayLabeling l) {
  switch (l) {
    case GrayLabeling::kRaw: return "none";
    case GrayLabeling::kFiltered: return "filter";
    case GrayLabeling::kM1: return "m1";
    case GrayLabeling::kM2: return "m2";
  }
  return "?";
}

bool ParseGrayLabeling(const std::string& name, GrayLabeling* out) {
  for (GrayLabeling l : {GrayLabeling::kRaw, GrayLabeling::kFiltered, GrayLabeling::kM1, GrayLabeling::kM2})
    if (name == GrayLabelingName(l)) {
      *out = l;
      return true;
    }
  return false;
}

std::string GrayLabelingNames() { return "none, filter, m1, m2"; }

bool GrayCodeOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(k_c > 0 && k_c < 1)) return fail("k_c: must be in (0, 1)");
  if (!(k_r >= 0 && k_r < 255)) return fail("k_r: must be in [0, 255) grey levels");
  if (!(rho >= 0 && rho <= 1e4)) return fail("rho: must be >= 0 (0 = estimate) and at most 1e4");
  if (margin < 0 || margin > 4) return fail("margin: must be in 0..4 bits");
  if (!(xi >= 0 && xi <= 1e6)) return fail("xi: must be in [0, 1e6]");
  if (stall_iterations < 1 || stall_iterations > 1000) return fail("stall_iterations: must be in 1..1000");
  if (max_iterations < 1 || max_iterations > 100000) return fail("max_iterations: must be in 1..100000");
  return true;
}

namespace {

// Rows of the frames as float, whatever their depth.
void RowToFloat(const cv::Mat& m, int y, float* out) {
  switch (m.depth()) {
    case CV_8U: {
      const uint8_t* p = m.ptr<uint8_t>(y);
      for (int x = 0; x < m.cols; ++x) out[x] = p[x];
      break;
    }
    case CV_16U: {
      const uint16_t* p = m.ptr<uint16_t>(y);
      for (int x = 0; x < m.cols; ++x) out[x] = p[x];
      break;
    }
    default: {
      const float* p = m.ptr<float>(y);
      std::copy(p, p + m.cols, out);
    }
  }
}

bool UsableDepth(const cv::Mat& m) {
  return m.channels() == 1 && (m.depth() == CV_8U || m.depth() == CV_16U || m.depth() == CV_32F);
}

// Camera pixels per projector stripe, from the coarse bits: the mean change of the stripe index
// over `step` camera pixels along rows and columns. Quantised to 2^drop stripes, the mean of the
// change is still unbiased (the quantisation grid falls at random on the pixels).
double EstimateRho(const GrayBits& g) {
  const int drop = std::min(3, g.bits - 1);
  const uint32_t coarse_mask = ~((1u << drop) - 1u) & ((1u << g.bits) - 1u);
  const int step = 16;
  const cv::Size size = g.code.size();
  // A pixel's coarse index, or −1 when its coarse bits are not all confident.
  auto coarse = [&](int x, int y) {
    const bool ok = g.contrast.ptr<float>(y)[x] > 0 && (static_cast<uint32_t>(g.unknown.ptr<int>(y)[x]) & coarse_mask) == 0;
    return ok ? static_cast<int>(IndexFromGray(static_cast<uint32_t>(g.code.ptr<int>(y)[x]) & coarse_mask)) : -1;
  };
  std::vector<float> dx, dy;
  for (int y = 0; y + step < size.height; y += 4) {
    for (int x = 0; x + step < size.width; x += 4) {
      const int a = coarse(x, y);
      if (a < 0) continue;
      const int r = coarse(x + step, y), b = coarse(x, y + step);
      if (r >= 0) dx.push_back(static_cast<float>(std::abs(r - a)));
      if (b >= 0) dy.push_back(static_cast<float>(std::abs(b - a)));
    }
  }
  auto trimmed_mean = [&](std::vector<float>& v) {
    if (v.size() < 16) return -1.0;
    std::vector<float> s = v;
    std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
    const double limit = 4.0 * s[s.size() / 2] + 2.0 * (1 << drop);  // beyond: a depth edge
    double sum = 0;
    long n = 0;
    for (float f : v)
      if (f <= limit) sum += f, ++n;
    return n > 0 ? sum / n / step : -1.0;
  };
  const double gx = trimmed_mean(dx), gy = trimmed_mean(dy);
  if (gx < 0 || gy < 0) return 1.0;
  const double grad = std::hypot(gx, gy);  // stripes per camera pixel
  return grad > 1e-6 ? 1.0 / grad : 1e6;
}

}  // namespace

Status DecodeGrayBits(const std::vector<cv::Mat>& frames, int bits, bool inverse, const cv::Mat& white,
                      const cv::Mat& black, long extent, const GrayCodeOptions& options, double full_scale,
                      GrayBits* out) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("Gray code options: " + why);
  if (bits < 1 || bits > 24) return Status::InvalidArgument("Gray code: bits must be in 1..24");
  if (extent < 1) return Status::InvalidArgument("Gray code: the projector shows no stripes");
  if ((1L << (bits - 1)) >= extent)
    return Status::BadInput("Gray code: " + std::to_string(bits) + " bits address " + std::to_string(1L << bits) +
                            " stripes, but the projector shows only " + std::to_string(extent) + ", which " +
                            std::to_string(bits - 1) + " or fewer bits address: the sequence has more bits than "
                            "the projector needs");
  const size_t expected = inverse ? 2 * static_cast<size_t>(bits) : static_cast<size_t>(bits);
  if (frames.size() != expected)
    return Status::BadInput("Gray code: expected " + std::to_string(expected) + " frames (" + std::to_string(bits) +
                            (inverse ? " bits, each followed by its inverse" : " bits") + "), got " +
                            std::to_string(frames.size()));
  const bool flats = !white.empty() && !black.empty();
  if (!inverse && !flats)
    return Status::BadInput("Gray code without inverses needs a white and a black frame to threshold its bits");
  const cv::Size size = frames[0].size();
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].size() != size || !UsableDepth(frames[i]))
      return Status::BadInput("Gray code frame " + std::to_string(i) +
                              ": must be a grey 8/16-bit or float image of the size of frame 0");
  if (flats && (white.size() != size || black.size() != size || !UsableDepth(white) || !UsableDepth(black)))
    return Status::BadInput("Gray code: the white and black frames must be grey images of the size of the bits");

  GrayBits& g = *out;
  g.bits = bits;
  g.extent = extent;
  g.code.create(size, CV_32S);
  g.unknown.create(size, CV_32S);
  g.confident_bits.create(size, CV_8U);
  g.contrast.create(size, CV_32F);
  const bool texture = options.texture;
  if (texture) {
    g.bias.create(size, CV_32F);
    g.modulation.create(size, CV_32F);
  } else {
    g.bias.release();
    g.modulation.release();
  }
  g.sites.create(size, CV_8U);
  const bool m2 = options.labeling == GrayLabeling::kM2;
  g.h.clear();
  if (m2)
    for (int t = 0; t < bits; ++t) g.h.emplace_back(size, CV_32F);
  g.d.clear();
  if (options.refine_edges)
    for (int t = 0; t < bits; ++t) g.d.emplace_back(size, CV_32F);
  const bool keep_d = options.refine_edges;
  const float kr = static_cast<float>(options.k_r * full_scale / 255.0);
  const float kc = static_cast<float>(options.k_c);
  const int nf = static_cast<int>(frames.size());

  // Exposure checks, accumulated per row block: with inverses, Σ (I_t + Ī_t) against the pixel's
  // mean of those sums; without, the share of pixels outside the white–black range.
  std::vector<double> pair_sum(bits, 0.0), mean_sum(bits, 0.0);
  std::vector<long> outside(bits, 0);
  long checked = 0;
  std::mutex check_mutex;
  std::atomic<long> lit{0}, confident_total{0};
  // Frames of mixed depths are made float first; otherwise the kernel reads them as they are.
  std::vector<cv::Mat> same;
  const std::vector<cv::Mat>* src = &frames;
  for (const cv::Mat& f : frames)
    if (f.depth() != frames[0].depth()) {
      for (const cv::Mat& m : frames) {
        same.emplace_back();
        m.convertTo(same.back(), CV_32F);
      }
      src = &same;
      break;
    }
  // Row by row, in passes over whole rows (each a simple loop the compiler vectorises): the
  // contrast, each bit's d, then the bits' flags.
  auto kernel = [&](auto zero, int r0, int r1) {
    using T = decltype(zero);
    const int w = size.width;
    std::vector<float> flat_rows(flats ? 2 * static_cast<size_t>(w) : 0);
    std::vector<T> lo_t(w), hi_t(w);
    std::vector<float> lo(w), hi(w), dbuf(static_cast<size_t>(bits) * w), limit(w), pair_total(w), swing(w);
    std::vector<uint32_t> nbuf(w), seen(w);
    std::vector<double> ps(bits, 0.0), ms(bits, 0.0);
    std::vector<long> os(bits, 0);
    long chk = 0, lit_n = 0, conf_n = 0;
    for (int y = r0; y < r1; ++y) {
      const float* wr = nullptr;
      const float* br = nullptr;
      if (flats) {
        RowToFloat(white, y, &flat_rows[0]);
        RowToFloat(black, y, &flat_rows[w]);
        wr = &flat_rows[0];
        br = &flat_rows[w];
      }
      {
        const T* p0 = (*src)[0].template ptr<T>(y);
        std::copy(p0, p0 + w, lo_t.begin());
        std::copy(p0, p0 + w, hi_t.begin());
      }
      for (int f = 1; f < nf; ++f) {
        const T* __restrict pf = (*src)[f].template ptr<T>(y);
        T* __restrict l = lo_t.data();
        T* __restrict h = hi_t.data();
        for (int x = 0; x < w; ++x) {
          l[x] = std::min(l[x], pf[x]);
          h[x] = std::max(h[x], pf[x]);
        }
      }
      for (int x = 0; x < w; ++x) {
        lo[x] = static_cast<float>(lo_t[x]);
        hi[x] = static_cast<float>(hi_t[x]);
      }
      if (flats)
        for (int x = 0; x < w; ++x) {
          lo[x] = std::min(lo[x], std::min(wr[x], br[x]));
          hi[x] = std::max(hi[x], std::max(wr[x], br[x]));
        }
      float* contrast = g.contrast.ptr<float>(y);
      // The code and unknown-bit rows are built in place (CV_32S holds them as uint32).
      uint32_t* cbuf = reinterpret_cast<uint32_t*>(g.code.ptr<int>(y));
      uint32_t* ubuf = reinterpret_cast<uint32_t*>(g.unknown.ptr<int>(y));
      for (int x = 0; x < w; ++x) {
        const float delta = hi[x] - lo[x];
        seen[x] = delta > kr;
        contrast[x] = seen[x] ? delta : 0.0f;
        limit[x] = kc * delta;
        cbuf[x] = ubuf[x] = 0;
        nbuf[x] = 0;
        pair_total[x] = swing[x] = 0;
      }
      for (int b = 0; b < bits; ++b) {
        const int t = bits - 1 - b;  // frame b (coarsest first) is bit t
        float* d = keep_d ? g.d[t].ptr<float>(y) : &dbuf[static_cast<size_t>(b) * w];
        if (inverse) {
          const T* a = (*src)[2 * b].template ptr<T>(y);
          const T* i = (*src)[2 * b + 1].template ptr<T>(y);
          float* __restrict dd = d;
          float* __restrict pt = pair_total.data();
          float* __restrict sw = swing.data();
          // Integer arithmetic first for 8/16-bit frames: it vectorises better.
          if constexpr (std::is_integral_v<T>) {
            for (int x = 0; x < w; ++x) dd[x] = static_cast<float>(static_cast<int>(a[x]) - static_cast<int>(i[x]));
          } else {
            for (int x = 0; x < w; ++x) dd[x] = a[x] - i[x];
          }
          if (texture)
            for (int x = 0; x < w; ++x) {
              pt[x] += static_cast<float>(a[x]) + static_cast<float>(i[x]);
              sw[x] += std::fabs(dd[x]);
            }
        } else {
          const T* a = (*src)[b].template ptr<T>(y);
          for (int x = 0; x < w; ++x) d[x] = 2.0f * static_cast<float>(a[x]) - (wr[x] + br[x]);
        }
        {
          const float* __restrict dd = d;
          const float* __restrict lim = limit.data();
          const uint32_t* __restrict sn = seen.data();
          uint32_t* __restrict cb = cbuf;
          uint32_t* __restrict ub = ubuf;
          uint32_t* __restrict nb = nbuf.data();
          for (int x = 0; x < w; ++x) {
            const uint32_t sure = sn[x] & static_cast<uint32_t>(std::fabs(dd[x]) > lim[x]);
            cb[x] |= static_cast<uint32_t>(dd[x] > 0) << t;
            ub[x] |= (sure ^ 1u) << t;
            nb[x] += sure;
          }
        }
        if (m2) {
          float* h = g.h[t].ptr<float>(y);
          for (int x = 0; x < w; ++x) {
            const float ramp = (std::fabs(d[x]) + limit[x]) / (2 * limit[x]);
            h[x] = !seen[x] ? 0.0f : std::fabs(d[x]) > limit[x] ? 1.0f : ramp;
          }
        }
      }
      if (texture) {
        float* bias = g.bias.ptr<float>(y);
        float* modulation = g.modulation.ptr<float>(y);
        const float k = 0.5f / static_cast<float>(bits);
        for (int x = 0; x < w; ++x) {
          bias[x] = inverse ? k * pair_total[x] : 0.5f * (wr[x] + br[x]);
          modulation[x] = inverse ? k * swing[x] : 0.5f * std::fabs(wr[x] - br[x]);
        }
      }
      uint8_t* conf = g.confident_bits.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        conf[x] = static_cast<uint8_t>(nbuf[x]);
        lit_n += seen[x];
        conf_n += seen[x] ? nbuf[x] : 0;
      }
      // The exposure check on every 4th pixel of every 4th row is plenty.
      if ((y & 3) != 0) continue;
      for (int x = 0; x < w; x += 4) {
        if (!(hi[x] - lo[x] > 4 * kr)) continue;
        ++chk;
        double mean = 0;
        if (inverse) {
          for (int k = 0; k < 2 * bits; ++k) mean += (*src)[k].template ptr<T>(y)[x];
          mean /= bits;
        }
        for (int b = 0; b < bits; ++b) {
          if (inverse) {
            ps[b] += static_cast<double>((*src)[2 * b].template ptr<T>(y)[x]) + (*src)[2 * b + 1].template ptr<T>(y)[x];
            ms[b] += mean;
          } else {
            const float v = static_cast<float>((*src)[b].template ptr<T>(y)[x]);
            const float range = wr[x] - br[x];
            if (range > 4 * kr && (v > wr[x] + 0.2f * range + 2 || v < br[x] - 0.2f * range - 2)) ++os[b];
          }
        }
      }
    }
    std::lock_guard<std::mutex> lock(check_mutex);
    for (int b = 0; b < bits; ++b) pair_sum[b] += ps[b], mean_sum[b] += ms[b], outside[b] += os[b];
    checked += chk;
    lit += lit_n;
    confident_total += conf_n;
  };
  base::ParallelForRows(size.height, [&](int r0, int r1) {
    switch ((*src)[0].depth()) {
      case CV_8U: kernel(uint8_t{0}, r0, r1); break;
      case CV_16U: kernel(uint16_t{0}, r0, r1); break;
      default: kernel(0.0f, r0, r1); break;
    }
  });
  g.pixels = size.area();
  g.lit = lit.load();
  g.confident_total = confident_total.load();
  if (checked > 60) {
    for (int b = 0; b < bits; ++b) {
      if (inverse && mean_sum[b] > 0) {
        const double r = pair_sum[b] / mean_sum[b];
        if (std::fabs(r - 1.0) > 0.1) {
          char buf[256];
          std::snprintf(buf, sizeof(buf),
                        "Gray code frames %d and %d (bit %d and its inverse) are %.0f%% %s than the other pairs: "
                        "frames of different exposure",
                        2 * b, 2 * b + 1, b, 100.0 * std::fabs(r - 1.0), r > 1 ? "brighter" : "darker");
          return Status::BadInput(buf);
        }
      } else if (!inverse && outside[b] > 0.2 * checked) {
        char buf[256];
        std::snprintf(buf, sizeof(buf),
                      "Gray code frame %d (bit %d): %.0f%% of the pixels lie outside the white-black range: "
                      "its exposure differs from the white and black frames",
                      b, b, 100.0 * outside[b] / checked);
        return Status::BadInput(buf);
      }
    }
  }
  if (g.lit == 0)
    return Status::NoSignal("Gray code: no pixel has a contrast above K_r = " + std::to_string(kr) +
                            " DN: the projector is not seen (or K_r is too high)");
  g.rho_estimated = !(options.rho > 0);
  g.rho = g.rho_estimated ? EstimateRho(g) : options.rho;
  const double lost = std::max(std::log2(1.0 / g.rho), 0.0);
  g.required_bits = std::max(1, static_cast<int>(std::ceil(bits - lost - options.margin - 1e-9)));
  std::atomic<long> site_count{0};
  int best = 0;
  std::mutex best_mutex;
  base::ParallelForRows(size.height, [&](int r0, int r1) {
    long n = 0;
    int most = 0;
    for (int y = r0; y < r1; ++y) {
      const uint8_t* conf = g.confident_bits.ptr<uint8_t>(y);
      const float* contrast = g.contrast.ptr<float>(y);
      const int* code = g.code.ptr<int>(y);
      const int* unknown = g.unknown.ptr<int>(y);
      uint8_t* s = g.sites.ptr<uint8_t>(y);
      for (int x = 0; x < size.width; ++x) {
        bool ok = contrast[x] > 0 && conf[x] >= g.required_bits;
        // A code with every bit sure must address a stripe the projector has; with unknown bits,
        // the smallest compatible index is (C & ~U) with the unknown bits chosen, at worst 0.
        if (ok && unknown[x] == 0 && IndexFromGray(static_cast<uint32_t>(code[x])) >= static_cast<uint32_t>(extent))
          ok = false;
        s[x] = ok ? 255 : 0;
        n += ok;
        if (contrast[x] > 0) most = std::max(most, static_cast<int>(conf[x]));
      }
    }
    site_count += n;
    std::lock_guard<std::mutex> lock(best_mutex);
    best = std::max(best, most);
  });
  g.site_count = site_count.load();
  if (g.site_count == 0) {
    char buf[400];
    std::snprintf(buf, sizeof(buf),
                  "Gray code: no pixel is decodable. With rho = %.3g camera pixels per projector stripe (%s), a pixel "
                  "needs %d of the %d bits confident (|bit - inverse| > K_c = %.2f of its contrast), but the best has "
                  "%d: rho is too high for this capture (a smaller one lets the MRF fill more fine bits), or K_c is "
                  "too strict",
                  g.rho, g.rho_estimated ? "estimated" : "given", g.required_bits, bits, options.k_c, best);
    return Status::BadInput(buf);
  }
  return Status::Ok();
}

namespace {

// −log P of the unknown bits of `cand` for M2 (0 without M2's probabilities).
double BitCost(const GrayBits& g, int x, int y, uint32_t cand) {
  if (static_cast<int>(g.h.size()) != g.bits) return 0;
  const uint32_t um = static_cast<uint32_t>(g.unknown.ptr<int>(y)[x]);
  const uint32_t c = static_cast<uint32_t>(g.code.ptr<int>(y)[x]);
  double cost = 0;
  for (uint32_t m = um; m; m &= m - 1) {
    const int t = __builtin_ctz(m);
    const float h = g.h[t].ptr<float>(y)[x];
    if (h <= 0) continue;  // unknown: 0 either way
    const bool agree = ((cand ^ c) >> t & 1u) == 0;
    cost -= std::log(std::max(agree ? h : 1.0f - h, 1e-6f));
  }
  return cost;
}

// The likeliest code of a site that addresses a stripe: C itself, or when C addresses none, the
// compatible code of least bit cost (M2's probabilities; without them the first). False: none.
bool LikeliestPossible(const GrayBits& g, int x, int y, uint32_t* label) {
  const uint32_t c = static_cast<uint32_t>(g.code.ptr<int>(y)[x]);
  if (IndexFromGray(c) < static_cast<uint32_t>(g.extent)) {
    *label = c;
    return true;
  }
  const uint32_t um = static_cast<uint32_t>(g.unknown.ptr<int>(y)[x]), base = c & ~um;
  double best = INFINITY;
  bool found = false;
  uint32_t sub = 0;
  do {
    const uint32_t cand = base | sub;
    if (IndexFromGray(cand) < static_cast<uint32_t>(g.extent)) {
      const double d = BitCost(g, x, y, cand);
      if (d < best) best = d, *label = cand, found = true;
    }
    sub = (sub - um) & um;
  } while (sub != 0);
  return found;
}

// The raw stripe index at sites (−1 elsewhere). A raw code that addresses no stripe (beyond the
// projector) is replaced by its likeliest possible code, so that P is M2 at ξ = 0.
void RawPositions(const GrayBits& g, cv::Mat* position) {
  position->create(g.code.size(), CV_32S);
  base::ParallelForRows(g.code.rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const uint8_t* s = g.sites.ptr<uint8_t>(y);
      const int* c = g.code.ptr<int>(y);
      int* p = position->ptr<int>(y);
      const uint32_t extent = static_cast<uint32_t>(g.extent);
      for (int x = 0; x < g.code.cols; ++x) {
        const uint32_t i = IndexFromGray(static_cast<uint32_t>(c[x]));
        if (!s[x]) {
          p[x] = -1;
        } else if (i < extent) {
          p[x] = static_cast<int>(i);
        } else {
          uint32_t label = 0;
          p[x] = LikeliestPossible(g, x, y, &label) ? static_cast<int>(IndexFromGray(label)) : -1;
        }
      }
    }
  });
}

void FilteredPositions(const cv::Mat& raw, cv::Mat* position) {
  position->create(raw.size(), CV_32S);
  base::ParallelForRows(raw.rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      int* p = position->ptr<int>(y);
      for (int x = 0; x < raw.cols; ++x) {
        if (raw.ptr<int>(y)[x] < 0) {
          p[x] = -1;
          continue;
        }
        double sum = 0;
        int n = 0;
        for (int dy = -2; dy <= 2; ++dy) {
          const int yy = y + dy;
          if (yy < 0 || yy >= raw.rows) continue;
          const int* r = raw.ptr<int>(yy);
          for (int dx = -2; dx <= 2; ++dx) {
            const int xx = x + dx;
            if (xx < 0 || xx >= raw.cols || r[xx] < 0) continue;
            sum += r[xx];
            ++n;
          }
        }
        p[x] = static_cast<int>(std::lround(sum / n));
      }
    }
  });
}

class Icm {
 public:
  Icm(const GrayBits& g, const GrayCodeOptions& o)
      : g_(g), o_(o), w_(g.code.cols), h_(g.code.rows), m2_(o.labeling == GrayLabeling::kM2) {}

  Status Run(cv::Mat* position, GrayLabelReport* report) {
    const size_t n = static_cast<size_t>(w_) * h_;
    label_.assign(n, 0);
    pos_.assign(n, -1);
    // Start from C; a site whose C addresses no stripe starts from its cheapest possible label,
    // and one with no possible label is not a site.
    for (int y = 0; y < h_; ++y) {
      const int* u = g_.unknown.ptr<int>(y);
      const uint8_t* s = g_.sites.ptr<uint8_t>(y);
      for (int x = 0; x < w_; ++x) {
        if (!s[x]) continue;
        const size_t i = static_cast<size_t>(y) * w_ + x;
        uint32_t lab = 0;
        if (!LikeliestPossible(g_, x, y, &lab)) continue;
        label_[i] = lab;
        pos_[i] = static_cast<int>(IndexFromGray(lab));
        if (u[x] != 0) free_.push_back(static_cast<int>(i));
      }
    }
    raw_pos_ = pos_;
    double energy = Energy();
    report->initial_energy = energy;
    std::vector<int> best_pos = pos_;
    double best_energy = energy;
    int stall = 0;
    std::mt19937_64 rng(o_.seed);
    report->energy_per_iteration.clear();
    report->ms_per_iteration.clear();
    int it = 0;
    while (it < o_.max_iterations && stall < o_.stall_iterations) {
      const auto t0 = std::chrono::steady_clock::now();
      std::shuffle(free_.begin(), free_.end(), rng);
      long changed = 0;
      for (int i : free_) changed += Visit(i);
      ++it;
      energy = Energy();
      report->energy_per_iteration.push_back(energy);
      report->ms_per_iteration.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (energy < best_energy - 1e-9 * std::max(1.0, std::fabs(best_energy))) {
        best_energy = energy;
        best_pos = pos_;
        stall = 0;
      } else {
        ++stall;
      }
      // A sweep that changed nothing is a fixed point: every later sweep, in any order, would
      // change nothing either, so the remaining stall iterations are known without running them.
      if (changed == 0) break;
    }
    report->icm_iterations = it;
    report->energy = best_energy;
    position->create(h_, w_, CV_32S);
    long diff = 0;
    for (int y = 0; y < h_; ++y) {
      int* p = position->ptr<int>(y);
      for (int x = 0; x < w_; ++x) {
        const size_t i = static_cast<size_t>(y) * w_ + x;
        p[x] = best_pos[i];
        diff += best_pos[i] != raw_pos_[i];
      }
    }
    report->changed = diff;
    return Status::Ok();
  }

 private:
  double Data(int x, int y, uint32_t cand) const { return m2_ ? BitCost(g_, x, y, cand) : 0.0; }

  double Pair(int a, int b) const {
    const double d = std::abs(a - b);
    return o_.smoothness == GraySmoothness::kL1 ? d : d * d;
  }

  // Smoothness of position p at pixel i against its site neighbours.
  double Smooth(int x, int y, int p) const {
    double s = 0;
    for (int dy = -1; dy <= 1; ++dy) {
      const int yy = y + dy;
      if (yy < 0 || yy >= h_) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx;
        if ((dx == 0 && dy == 0) || xx < 0 || xx >= w_) continue;
        const int q = pos_[static_cast<size_t>(yy) * w_ + xx];
        if (q >= 0) s += Pair(p, q);
      }
    }
    return s;
  }

  int Visit(int i) {
    const int x = i % w_, y = i / w_;
    const uint32_t um = static_cast<uint32_t>(g_.unknown.ptr<int>(y)[x]);
    const uint32_t base = static_cast<uint32_t>(g_.code.ptr<int>(y)[x]) & ~um;
    const uint32_t cur = label_[i];
    // The energy counts each neighbour pair twice (from either end).
    const double w = 2.0 * o_.xi;
    double best = Data(x, y, cur) + (w > 0 ? w * Smooth(x, y, pos_[i]) : 0.0);
    uint32_t best_label = cur;
    uint32_t sub = 0;
    do {
      const uint32_t cand = base | sub;
      sub = (sub - um) & um;
      if (cand == cur) continue;
      const uint32_t p = IndexFromGray(cand);
      if (p >= static_cast<uint32_t>(g_.extent)) continue;
      double cost = Data(x, y, cand);
      if (cost >= best) continue;
      if (w > 0) cost += w * Smooth(x, y, static_cast<int>(p));
      if (cost < best) best = cost, best_label = cand;
    } while (sub != 0);
    if (best_label == cur) return 0;
    label_[i] = best_label;
    pos_[i] = static_cast<int>(IndexFromGray(best_label));
    return 1;
  }

  double Energy() const {
    std::vector<double> rows(h_, 0.0);
    base::ParallelForRows(h_, [&](int r0, int r1) {
      for (int y = r0; y < r1; ++y) {
        double e = 0;
        for (int x = 0; x < w_; ++x) {
          const size_t i = static_cast<size_t>(y) * w_ + x;
          if (pos_[i] < 0) continue;
          if (m2_ && g_.unknown.ptr<int>(y)[x] != 0) e += Data(x, y, label_[i]);
          if (o_.xi > 0) e += o_.xi * Smooth(x, y, pos_[i]);
        }
        rows[y] = e;
      }
    });
    return std::accumulate(rows.begin(), rows.end(), 0.0);
  }

  const GrayBits& g_;
  const GrayCodeOptions& o_;
  const int w_, h_;
  const bool m2_;
  std::vector<uint32_t> label_;
  std::vector<int> pos_, raw_pos_;
  std::vector<int> free_;
};

}  // namespace

Status LabelGrayCode(const GrayBits& bits, const GrayCodeOptions& options, cv::Mat* position,
                     GrayLabelReport* report) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("Gray code options: " + why);
  if (bits.code.empty() || bits.sites.size() != bits.code.size())
    return Status::InvalidArgument("LabelGrayCode: no per-pixel decode");
  if (options.labeling == GrayLabeling::kM2 && static_cast<int>(bits.h.size()) != bits.bits)
    return Status::InvalidArgument("LabelGrayCode: M2 needs the bits decoded with M2 (their probabilities)");
  *report = GrayLabelReport{};
  switch (options.labeling) {
    case GrayLabeling::kRaw: RawPositions(bits, position); return Status::Ok();
    case GrayLabeling::kFiltered: {
      cv::Mat raw;
      RawPositions(bits, &raw);
      FilteredPositions(raw, position);
      return Status::Ok();
    }
    case GrayLabeling::kM1:
    case GrayLabeling::kM2: {
      Icm icm(bits, options);
      return icm.Run(position, report);
    }
  }
  return Status::Ok();
}

void RefineStripeEdges(const GrayBits& g, const cv::Mat& position, double stripe_px, bool along_rows,
                       cv::Mat* coordinate, long* refined) {
  CV_Assert(position.type() == CV_32S && position.size() == g.code.size());
  const double w = stripe_px;
  coordinate->create(position.size(), CV_32F);
  const bool have_d = static_cast<int>(g.d.size()) == g.bits;
  const int lines = along_rows ? position.rows : position.cols;
  const int length = along_rows ? position.cols : position.rows;
  std::atomic<long> count{0};
  base::ParallelForRows(lines, [&](int l0, int l1) {
    struct Edge {
      double at;  // position along the line (pixels)
      double u;   // projector coordinate of the boundary
    };
    std::vector<Edge> edges;
    std::vector<int> p(length);
    long n = 0;
    for (int l = l0; l < l1; ++l) {
      auto pix = [&](int k) { return along_rows ? cv::Point(k, l) : cv::Point(l, k); };
      for (int k = 0; k < length; ++k) p[k] = position.at<int>(pix(k));
      edges.clear();
      if (have_d) {
        for (int k = 0; k + 1 < length; ++k) {
          const int a = p[k], b = p[k + 1];
          if (a < 0 || b < 0 || std::abs(a - b) != 1) continue;
          const uint32_t ga = GrayFromIndex(static_cast<uint32_t>(a)), gb = GrayFromIndex(static_cast<uint32_t>(b));
          const int t = __builtin_ctz(ga ^ gb);
          const float da = g.d[t].at<float>(pix(k)), db = g.d[t].at<float>(pix(k + 1));
          // The bit must read as each stripe's code says, on either side of the edge.
          if ((da > 0) != static_cast<bool>((ga >> t) & 1u) || (db > 0) != static_cast<bool>((gb >> t) & 1u)) continue;
          if (da == db) continue;
          const double f = da / static_cast<double>(da - db);
          if (!(f >= 0 && f <= 1)) continue;
          edges.push_back({k + f, std::max(a, b) * w - 0.5});
        }
      }
      size_t e = 0;
      for (int k = 0; k < length; ++k) {
        float& out = coordinate->at<float>(pix(k));
        if (p[k] < 0) {
          out = NAN;
          continue;
        }
        const double lo = p[k] * w - 0.5, hi = (p[k] + 1) * w - 0.5;
        double u = 0.5 * (lo + hi);
        while (e < edges.size() && edges[e].at <= k) ++e;
        if (e > 0 && e < edges.size()) {
          const Edge& a = edges[e - 1];
          const Edge& b = edges[e];
          const double du = b.u - a.u, span = b.at - a.at;
          if (std::fabs(du) > 0.5 * w && std::fabs(du) <= 2.5 * w && span > 1e-3 && span <= 64) {
            const double v = a.u + du * (k - a.at) / span;
            if (v >= lo - 0.25 * w && v <= hi + 0.25 * w) {
              u = v;
              ++n;
            }
          }
        }
        out = static_cast<float>(u);
      }
    }
    count += n;
  }, 8);
  if (refined) *refined = count.load();
}

}  // namespace fringe::decode
