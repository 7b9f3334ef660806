#include "core/calib/gamma.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace fringe::calib {

using base::Status;

base::StatusOr<ResponseCurve> MeasureResponse(const std::vector<cv::Mat>& captures, const std::vector<double>& levels,
                                              const ResponseOptions& options) {
  if (captures.size() != levels.size()) return Status::InvalidArgument("one capture per level needed");
  if (captures.size() < 5) return Status::BadInput("a gamma ramp needs at least 5 levels, got " + std::to_string(captures.size()));
  for (size_t i = 1; i < levels.size(); ++i)
    if (!(levels[i] > levels[i - 1])) return Status::BadInput("ramp levels must increase");
  const cv::Size size = captures[0].size();
  const int depth = captures[0].depth();
  if (depth != CV_8U && depth != CV_16U) return Status::BadInput("ramp captures must be 8- or 16-bit");
  std::vector<cv::Mat> grey(captures.size());
  for (size_t i = 0; i < captures.size(); ++i) {
    if (captures[i].size() != size || captures[i].depth() != depth)
      return Status::BadInput("ramp capture " + std::to_string(i) + " differs in size or bit depth from the first");
    cv::Mat g = captures[i];
    if (g.channels() != 1) cv::extractChannel(g, g, 1);  // green: the strongest channel
    g.convertTo(grey[i], CV_32F);
  }
  const double full = depth == CV_8U ? 255.0 : 65535.0;
  const float min_range = static_cast<float>(options.min_range_dn * (depth == CV_8U ? 1.0 : 257.0));
  const float sat = static_cast<float>(options.saturation * full);
  cv::Mat lo = grey.front(), hi = grey.back();
  cv::Mat use = (hi - lo) >= min_range;
  for (const auto& g : grey) use &= g < sat;
  const int n = cv::countNonZero(use);
  if (n < 100) {
    return Status::NoSignal("gamma ramp: only " + std::to_string(n) +
                            " pixels respond to the projector (lens cap on, projector off, or overexposed?)");
  }
  ResponseCurve c;
  c.levels = levels;
  c.pixels = n;
  for (const auto& g : grey) c.response.push_back(cv::mean(g, use)[0]);
  return c;
}

base::StatusOr<GammaCalibration> FitGamma(const ResponseCurve& curve, int lut_size) {
  const size_t n = curve.levels.size();
  if (n < 5 || curve.response.size() != n) return Status::InvalidArgument("gamma: need >= 5 levels with responses");
  if (lut_size < 2 || lut_size > 65536) return Status::InvalidArgument("gamma: lut_size must be in [2, 65536]");
  const double black = curve.response.front(), white = curve.response.back();
  if (!(white - black > 0)) return Status::NoSignal("gamma: the response does not increase with the drive level");
  GammaCalibration g;
  g.levels = curve.levels;
  for (double r : curve.response) g.normalized.push_back((r - black) / (white - black));
  // Monotone: a running maximum removes noise-induced dips (the LUT needs an invertible curve).
  for (size_t i = 1; i < n; ++i) g.normalized[i] = std::max(g.normalized[i], g.normalized[i - 1]);
  // Power law through the normalized curve: minimise Σ (x^γ − y)² by golden-section search on γ.
  const double x0 = curve.levels.front(), x1 = curve.levels.back();
  auto cost = [&](double gamma) {
    double s = 0;
    for (size_t i = 0; i < n; ++i) {
      const double x = (curve.levels[i] - x0) / (x1 - x0);
      s += std::pow(std::pow(x, gamma) - g.normalized[i], 2);
    }
    return s;
  };
  double a = 0.2, b = 5.0;
  const double phi = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 80; ++it) {
    const double c = b - phi * (b - a), d = a + phi * (b - a);
    if (cost(c) < cost(d)) b = d;
    else a = c;
  }
  g.gamma = 0.5 * (a + b);
  g.fit_rms = std::sqrt(cost(g.gamma) / n);
  // LUT: for a wanted output y, the drive level x with curve(x) = y (piecewise-linear inverse).
  g.lut.resize(lut_size);
  for (int k = 0; k < lut_size; ++k) {
    const double y = static_cast<double>(k) / (lut_size - 1);
    size_t i = 1;
    while (i < n - 1 && g.normalized[i] < y) ++i;
    const double y0 = g.normalized[i - 1], y1 = g.normalized[i];
    const double t = y1 > y0 ? std::clamp((y - y0) / (y1 - y0), 0.0, 1.0) : 0.0;
    g.lut[k] = std::clamp(curve.levels[i - 1] + t * (curve.levels[i] - curve.levels[i - 1]), 0.0, 1.0);
    if (k > 0) g.lut[k] = std::max(g.lut[k], g.lut[k - 1]);
  }
  return g;
}

base::StatusOr<PhaseErrorReport> ResidualPhaseError(const cv::Mat& phase, const cv::Mat& mask) {
  if (phase.type() != CV_32F) return Status::InvalidArgument("phase must be CV_32F");
  if (!mask.empty() && (mask.type() != CV_8U || mask.size() != phase.size()))
    return Status::InvalidArgument("mask must be CV_8U of the phase's size");
  PhaseErrorReport r;
  double ss = 0;
  long count = 0, total = 0, outliers = 0;
  std::vector<double> xs, ys;
  for (int y = 0; y < phase.rows; ++y) {
    xs.clear();
    ys.clear();
    const float* p = phase.ptr<float>(y);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    for (int x = 0; x < phase.cols; ++x)
      if ((!m || m[x]) && std::isfinite(p[x])) {
        xs.push_back(x);
        ys.push_back(p[x]);
      }
    if (xs.size() < 50) continue;
    // Cubic in a normalized x (well conditioned); a second fit without the gross outliers.
    const double c = 0.5 * phase.cols;
    std::vector<char> keep(xs.size(), 1);
    Eigen::VectorXd res;
    for (int pass = 0; pass < 2; ++pass) {
      const long m = std::count(keep.begin(), keep.end(), 1);
      if (m < 50) break;
      Eigen::MatrixXd a(m, 4);
      Eigen::VectorXd b(m);
      for (size_t i = 0, j = 0; i < xs.size(); ++i) {
        if (!keep[i]) continue;
        const double t = (xs[i] - c) / c;
        a.row(j) << 1, t, t * t, t * t * t;
        b(j++) = ys[i];
      }
      const Eigen::Vector4d coef = a.colPivHouseholderQr().solve(b);
      res.resize(static_cast<long>(xs.size()));
      for (size_t i = 0; i < xs.size(); ++i) {
        const double t = (xs[i] - c) / c;
        res(i) = coef(0) + t * (coef(1) + t * (coef(2) + t * coef(3))) - ys[i];
        keep[i] = std::abs(res(i)) < M_PI;
      }
    }
    if (res.size() == 0) continue;
    for (long i = 0; i < res.size(); ++i) {
      ++total;
      if (!keep[i]) {
        ++outliers;
        continue;
      }
      ss += res(i) * res(i);
      ++count;
      r.peak_rad = std::max(r.peak_rad, std::abs(res(i)));
    }
    ++r.rows;
  }
  if (r.rows == 0) return Status::NoSignal("no row with at least 50 valid phase pixels");
  r.rms_rad = count ? std::sqrt(ss / count) : 0;
  r.unwrap_error_fraction = total ? static_cast<double>(outliers) / total : 0;
  return r;
}

}  // namespace fringe::calib
