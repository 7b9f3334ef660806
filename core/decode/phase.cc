#include "core/decode/phase.h"

#include <Eigen/Dense>
#include <cmath>

#include "core/base/parallel.h"
#include "core/decode/fast_math.h"

namespace fringe::decode {
namespace {

using base::Status;

// Per-pixel least squares I_k = a + b cos δ_k + c sin δ_k: rows of (AᵀA)⁻¹Aᵀ.
struct ShiftCoefficients {
  std::vector<float> m0, m1, m2;
};

bool MakeCoefficients(const std::vector<double>& shifts, ShiftCoefficients* out) {
  const int n = static_cast<int>(shifts.size());
  Eigen::MatrixXd a(n, 3);
  for (int k = 0; k < n; ++k) a.row(k) << 1.0, std::cos(shifts[k]), std::sin(shifts[k]);
  const Eigen::Matrix3d ata = a.transpose() * a;
  Eigen::FullPivLU<Eigen::Matrix3d> lu(ata);
  if (!lu.isInvertible() || std::abs(ata.determinant()) < 1e-9) return false;
  const Eigen::MatrixXd m = lu.inverse() * a.transpose();
  out->m0.resize(n);
  out->m1.resize(n);
  out->m2.resize(n);
  for (int k = 0; k < n; ++k) {
    out->m0[k] = static_cast<float>(m(0, k));
    out->m1[k] = static_cast<float>(m(1, k));
    out->m2[k] = static_cast<float>(m(2, k));
  }
  return true;
}

struct Thresholds {
  float saturation, min_modulation, min_gamma;
};

template <typename T>
void PhaseRows(const std::vector<cv::Mat>& images, const ShiftCoefficients& co, const Thresholds& th,
               bool all_maps, int r0, int r1, PhaseMaps* out) {
  const int n = static_cast<int>(images.size());
  const int cols = images[0].cols;
  std::vector<float> acc(3 * cols);
  float* __restrict sa = acc.data();
  float* __restrict sb = sa + cols;
  float* __restrict sc = sb + cols;
  for (int r = r0; r < r1; ++r) {
    std::fill(acc.begin(), acc.end(), 0.0f);
    uint8_t* __restrict sat = all_maps ? out->valid.ptr<uint8_t>(r) : nullptr;
    if (sat) std::fill(sat, sat + cols, uint8_t{0});  // first: 255 = saturated somewhere
    for (int k = 0; k < n; ++k) {
      const T* __restrict in = images[k].ptr<T>(r);
      const float m0 = co.m0[k], m1 = co.m1[k], m2 = co.m2[k];
      for (int c = 0; c < cols; ++c) {
        const float v = static_cast<float>(in[c]);
        sa[c] += m0 * v;
        sb[c] += m1 * v;
        sc[c] += m2 * v;
      }
      if (sat) {
        for (int c = 0; c < cols; ++c) sat[c] |= static_cast<float>(in[c]) >= th.saturation ? 255 : 0;
      }
    }
    float* __restrict phase = out->phase.ptr<float>(r);
    for (int c = 0; c < cols; ++c) phase[c] = FastAtan2Positive(-sc[c], sb[c]);
    if (all_maps) {
      float* __restrict bias = out->bias.ptr<float>(r);
      float* __restrict mod = out->modulation.ptr<float>(r);
      const float min_mod = th.min_modulation, min_gamma = th.min_gamma;
      for (int c = 0; c < cols; ++c) {
        const float m = std::sqrt(sb[c] * sb[c] + sc[c] * sc[c]);
        bias[c] = sa[c];
        mod[c] = m;
        const bool ok = sat[c] == 0 && m >= min_mod && m >= min_gamma * sa[c];
        sat[c] = ok ? 255 : 0;  // now: 255 = valid
      }
    }
  }
}

}  // namespace

bool PhaseOptions::Check(std::string* why) const {
  if (!std::isfinite(saturation_level)) {
    if (why) *why = "saturation_level: not finite";
    return false;
  }
  if (!(min_modulation >= 0) || !(min_gamma >= 0)) {
    if (why) *why = "min_modulation/min_gamma: must be >= 0";
    return false;
  }
  return true;
}

std::vector<double> UniformShifts(int steps) {
  std::vector<double> s(steps);
  for (int k = 0; k < steps; ++k) s[k] = 2.0 * M_PI * (k - 0.5 * (steps - 1)) / steps;
  return s;
}

Status ComputeWrappedPhase(const std::vector<cv::Mat>& images, const std::vector<double>& shifts,
                           const PhaseOptions& options, PhaseMaps* out) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("phase options: " + why);
  if (images.size() < 3) return Status::BadInput("phase shifting needs at least 3 images, got " +
                                                 std::to_string(images.size()));
  if (shifts.size() != images.size())
    return Status::InvalidArgument("phase shifting: " + std::to_string(images.size()) +
                                   " images but " + std::to_string(shifts.size()) + " shifts");
  const cv::Mat& first = images[0];
  for (size_t k = 0; k < images.size(); ++k) {
    const cv::Mat& m = images[k];
    if (m.empty()) return Status::BadInput("frame " + std::to_string(k) + ": empty image");
    if (m.channels() != 1)
      return Status::BadInput("frame " + std::to_string(k) + ": expected a single-channel image");
    if (m.size() != first.size())
      return Status::BadInput("frame " + std::to_string(k) + ": size " + std::to_string(m.cols) +
                              "x" + std::to_string(m.rows) + " differs from frame 0 (" +
                              std::to_string(first.cols) + "x" + std::to_string(first.rows) + ")");
    if (m.type() != first.type())
      return Status::BadInput("frame " + std::to_string(k) + ": pixel type differs from frame 0");
  }
  const int depth = first.depth();
  if (depth != CV_8U && depth != CV_16U && depth != CV_32F)
    return Status::BadInput("phase shifting: images must be 8-bit, 16-bit or float");
  ShiftCoefficients co;
  if (!MakeCoefficients(shifts, &co))
    return Status::BadInput("phase shifting: the shifts do not determine the phase");

  Thresholds th;
  th.saturation = static_cast<float>(options.saturation_level);
  if (!(th.saturation > 0)) th.saturation = depth == CV_8U ? 255.f : depth == CV_16U ? 65535.f : INFINITY;
  th.min_modulation = static_cast<float>(options.min_modulation);
  th.min_gamma = static_cast<float>(options.min_gamma);

  out->phase.create(first.size(), CV_32F);
  if (options.all_maps) {
    out->bias.create(first.size(), CV_32F);
    out->modulation.create(first.size(), CV_32F);
    out->valid.create(first.size(), CV_8U);
  }
  base::ParallelForRows(first.rows, [&](int r0, int r1) {
    switch (depth) {
      case CV_8U: PhaseRows<uint8_t>(images, co, th, options.all_maps, r0, r1, out); break;
      case CV_16U: PhaseRows<uint16_t>(images, co, th, options.all_maps, r0, r1, out); break;
      default: PhaseRows<float>(images, co, th, options.all_maps, r0, r1, out); break;
    }
  });
  return Status::Ok();
}

void ComputeWrappedPhaseReference(const std::vector<cv::Mat>& images,
                                  const std::vector<double>& shifts, PhaseMaps* out) {
  const int n = static_cast<int>(images.size());
  const cv::Size size = images[0].size();
  out->phase.create(size, CV_32F);
  out->bias.create(size, CV_32F);
  out->modulation.create(size, CV_32F);
  // Solve the same least-squares problem in double, pixel by pixel.
  Eigen::MatrixXd a(n, 3);
  for (int k = 0; k < n; ++k) a.row(k) << 1.0, std::cos(shifts[k]), std::sin(shifts[k]);
  const Eigen::MatrixXd pinv = (a.transpose() * a).inverse() * a.transpose();
  std::vector<cv::Mat> f(n);
  for (int k = 0; k < n; ++k) images[k].convertTo(f[k], CV_64F);
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      Eigen::VectorXd i(n);
      for (int k = 0; k < n; ++k) i(k) = f[k].at<double>(r, c);
      const Eigen::Vector3d x = pinv * i;
      double phi = std::atan2(-x(2), x(1));
      if (phi < 0) phi += 2 * M_PI;
      out->phase.at<float>(r, c) = static_cast<float>(phi);
      out->bias.at<float>(r, c) = static_cast<float>(x(0));
      out->modulation.at<float>(r, c) = static_cast<float>(std::hypot(x(1), x(2)));
    }
  }
}

cv::Mat DataModulation(const PhaseMaps& maps) {
  cv::Mat gamma(maps.bias.size(), CV_32F);
  for (int r = 0; r < gamma.rows; ++r) {
    const float* b = maps.bias.ptr<float>(r);
    const float* m = maps.modulation.ptr<float>(r);
    float* g = gamma.ptr<float>(r);
    for (int c = 0; c < gamma.cols; ++c) g[c] = b[c] > 0 ? m[c] / b[c] : 0.0f;
  }
  return gamma;
}

cv::Mat Texture(const PhaseMaps& maps) { return maps.bias + maps.modulation; }

}  // namespace fringe::decode
