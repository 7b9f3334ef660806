#pragma once
// Gray-code structured light decoded per pixel with a confidence per bit, and as a Markov random
// field over the camera image (Tardif & Roy 2005; ../shared/specs/graycode_mrf.md).
//
// Per pixel β of one direction (T bits, bit 0 the finest stripes):
//   δ = max − min over the direction's frames (the contrast), d_t = I_t − Ī_t with inverses, or
//   2·(I_t − (W + B)/2) against a white and a black frame; the raw Gray code C has bit t = [d_t > 0].
//   M1: bit t is confident (H_t = 1) when δ > K_r and |d_t| > K_c·δ, unknown (0) otherwise.
//   M2: as M1, but a bit that is not confident on a pixel with δ > K_r has the probability
//       H_t = (|d_t| + K_c·δ) / (2·K_c·δ) ∈ [0.5, 1) of being right.
//   A pixel is a site when δ > K_r and at least T − max(log2(1/ρ), 0) − ε of its bits are
//   confident, ρ being camera pixels per projector pixel (estimated from the coarse bits, or given):
//   a camera pixel that sees two projector pixels cannot resolve the finest bit.
// Labelling the sites (one code per site):
//   P   the raw codes C;
//   Q   the raw positions averaged over the sites of a 5×5 window (a low-pass filter), rounded;
//   M1, M2  the MRF: E(m) = Σ_β D_β(m_β) + ξ Σ_β Σ_{β' ∈ N8(β)} V(m_β, m_β'), where a label must
//       agree with every confident bit (else it is incompatible), an M2 ambiguous bit costs
//       −log H_t if the label agrees with it and −log(1 − H_t) if not, and V = |G⁻¹m − G⁻¹m'|
//       (L1, in stripes; L2 squares it). The compatible labels of a site are (C & ~U) | s for every
//       subset s of its unknown bits U. Solved by ICM: start from C, visit the sites in a random
//       order, give each its cheapest compatible label (ties keep the current one); one iteration
//       visits every site once; the labelling of the lowest total energy is kept and the search
//       stops after `stall_iterations` iterations without improvement. With M1 the data term is
//       0 or ∞, so every ξ > 0 gives the same labelling; M2 at ξ = 0 is P, and at large ξ is M1.
// Pixels that are not sites (no contrast, too few confident bits) are left unmatched and counted,
// never guessed.

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "core/base/status.h"

namespace fringe::decode {

enum class GrayLabeling { kRaw, kFiltered, kM1, kM2 };  ///< P, Q, M1, M2
enum class GraySmoothness { kL1, kL2 };

/// Names: "none" (P), "filter" (Q), "m1", "m2".
const char* GrayLabelingName(GrayLabeling l);
bool ParseGrayLabeling(const std::string& name, GrayLabeling* out);
std::string GrayLabelingNames();

struct GrayCodeOptions {
  GrayLabeling labeling = GrayLabeling::kM1;
  double k_c = 0.1;  ///< a bit is confident when |d_t| > k_c·δ (0 < k_c < 1)
  double k_r = 15;   ///< a pixel sees the projector when δ > k_r (8-bit DN, scaled for 16-bit)
  double rho = 0;    ///< camera pixels per projector pixel; 0 = estimate from the data
  int margin = 1;    ///< ε: confident bits a site may lack beyond those ρ cannot resolve (0..4)
  double xi = 0.4;   ///< smoothness weight ξ (≥ 0)
  GraySmoothness smoothness = GraySmoothness::kL1;
  int stall_iterations = 7;  ///< ICM stops after this many iterations without a lower energy
  int max_iterations = 200;  ///< and in any case after this many
  uint64_t seed = 1;         ///< the random visiting order
  /// Refine the coordinate inside each stripe from the sub-pixel positions of the stripe edges
  /// (RefineStripeEdges); off, a pixel gets its stripe's centre. Needs the per-bit differences,
  /// which DecodeGrayBits then keeps.
  bool refine_edges = true;
  /// Also give I' and I'' (GrayBits::bias, modulation: the texture), in the same pass.
  bool texture = true;
  bool Check(std::string* why) const;
};

/// The per-pixel decode of one direction (spec §2).
struct GrayBits {
  int bits = 0;
  long extent = 0;          ///< stripes the projector shows (codes ≥ extent are impossible)
  cv::Mat code;             ///< CV_32S raw Gray code C (bit t from the sign of d_t)
  cv::Mat unknown;          ///< CV_32S bits with H_t < 1
  cv::Mat confident_bits;   ///< CV_8U number of bits with H_t = 1 (0 where δ ≤ K_r)
  cv::Mat contrast;         ///< CV_32F δ
  /// CV_32F I' and I'' (with GrayCodeOptions::texture): with inverses the mean of all frames and the mean |bit − inverse|/2;
  /// without, (W + B)/2 and |W − B|/2 (the texture is I' + I'').
  cv::Mat bias, modulation;
  cv::Mat sites;            ///< CV_8U 255 at sites (pixels that take part)
  std::vector<cv::Mat> h;   ///< M2 only: CV_32F H_t per bit t
  std::vector<cv::Mat> d;   ///< refine_edges only: CV_32F d_t per bit t
  double rho = 0;           ///< camera pixels per projector stripe used by the validity rule
  bool rho_estimated = false;
  int required_bits = 0;    ///< confident bits a site needs
  long pixels = 0, lit = 0, site_count = 0;
  long confident_total = 0; ///< confident bits summed over the lit pixels
};

/// Frames of one direction: the T bit frames, coarsest first (as sequence.json orders them), each
/// followed by its inverse when `inverse`; without inverses `white` and `black` are required.
/// Grey 8/16-bit or CV_32F, all of one size. `full_scale` scales K_r (255 for 8-bit).
/// Fails with kBadInput for wrong counts or sizes, a frame whose exposure differs from the others
/// (naming its index), and when no pixel can be a site (explaining what ρ required).
base::Status DecodeGrayBits(const std::vector<cv::Mat>& frames, int bits, bool inverse, const cv::Mat& white,
                            const cv::Mat& black, long extent, const GrayCodeOptions& options, double full_scale,
                            GrayBits* out);

struct GrayLabelReport {
  int icm_iterations = 0;  ///< iterations run (0 for P and Q)
  double energy = 0;       ///< E of the final labelling (M1: its smoothness part, ξ·ΣV)
  double initial_energy = 0;  ///< E of the raw codes (M1: ∞ bits are never there, so finite)
  long changed = 0;        ///< sites whose label differs from the raw code
  std::vector<double> energy_per_iteration;
  std::vector<double> ms_per_iteration;
};

/// Labels the sites: `position` CV_32S stripe index G⁻¹(m) at sites, −1 elsewhere.
base::Status LabelGrayCode(const GrayBits& bits, const GrayCodeOptions& options, cv::Mat* position,
                           GrayLabelReport* report);

/// Sub-pixel coordinates from the stripe edges. Along each camera row (`along_rows`, for
/// vertical stripes) or column: where the labelled stripe steps by one between two neighbours,
/// the bit that differs between their codes crosses zero; linear interpolation of its d_t places
/// the edge, whose projector coordinate is the boundary between the two stripes. A pixel between
/// two such edges takes the projector coordinate interpolated between them, if that lies inside
/// its own stripe (± a quarter stripe); any other labelled pixel keeps its stripe's centre.
/// `coordinate` CV_32F in projector pixels (stripe s spans [s·w − ½, (s + 1)·w − ½)), NaN unlabelled.
void RefineStripeEdges(const GrayBits& bits, const cv::Mat& position, double stripe_px, bool along_rows,
                       cv::Mat* coordinate, long* refined = nullptr);

/// Gray code ↔ stripe index.
inline uint32_t GrayFromIndex(uint32_t n) { return n ^ (n >> 1); }
inline uint32_t IndexFromGray(uint32_t g) {  // prefix xor
  g ^= g >> 16;
  g ^= g >> 8;
  g ^= g >> 4;
  g ^= g >> 2;
  g ^= g >> 1;
  return g;
}

}  // namespace fringe::decode
