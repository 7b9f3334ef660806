#include "core/decode/colour.h"

#include <cmath>
#include <limits>

#include "core/base/parallel.h"

namespace fringe::decode {
using base::Status;

bool ColourCompensation::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(mixing.val[i])) return fail("mixing: not finite");
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(black[i])) return fail("black: not finite");
  cv::Mat w;
  cv::SVD::compute(cv::Mat(mixing), w, cv::SVD::NO_UV);
  if (!(w.at<double>(2) > 0 && w.at<double>(0) / w.at<double>(2) < 1e4))
    return fail("mixing: singular or ill-conditioned (the channels cannot be separated)");
  return true;
}

void SplitRgbPacked(const cv::Mat& bgr, const ColourCompensation* comp, double saturation, std::vector<cv::Mat>* rgb) {
  const bool wide = bgr.depth() == CV_16U;
  const double sat = saturation > 0 ? saturation : (wide ? 65535.0 : 255.0);
  rgb->assign(3, cv::Mat());
  for (auto& m : *rgb) m.create(bgr.size(), CV_32F);
  const cv::Matx33d inv = comp ? comp->mixing.inv() : cv::Matx33d::eye();
  const cv::Vec3d black = comp ? comp->black : cv::Vec3d(0, 0, 0);
  base::ParallelForRows(bgr.rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      float* out[3] = {(*rgb)[0].ptr<float>(y), (*rgb)[1].ptr<float>(y), (*rgb)[2].ptr<float>(y)};
      for (int x = 0; x < bgr.cols; ++x) {
        cv::Vec3d c;
        if (wide) {
          const cv::Vec3w v = bgr.ptr<cv::Vec3w>(y)[x];
          c = cv::Vec3d(v[2], v[1], v[0]);
        } else {
          const cv::Vec3b v = bgr.ptr<cv::Vec3b>(y)[x];
          c = cv::Vec3d(v[2], v[1], v[0]);
        }
        const bool saturated = c[0] >= sat || c[1] >= sat || c[2] >= sat;
        const cv::Vec3d p = comp ? cv::Vec3d(inv * (c - black)) : c;
        for (int k = 0; k < 3; ++k) out[k][x] = saturated ? NAN : static_cast<float>(p[k]);
      }
    }
  });
}

base::StatusOr<double> PeriodicPhaseError(const cv::Mat& smooth, const cv::Mat& pattern, const cv::Mat& mask) {
  std::vector<cv::Point> pts;
  for (int y = 0; y < smooth.rows; y += 4)
    for (int x = 0; x < smooth.cols; x += 4)
      if ((mask.empty() || mask.at<uint8_t>(y, x)) && std::isfinite(smooth.at<float>(y, x)) &&
          std::isfinite(pattern.at<float>(y, x)))
        pts.push_back({x, y});
  if (pts.size() < 1000)
    return Status::NoSignal("periodic phase error: " + std::to_string(pts.size()) +
                            " usable pixels of a smooth surface (need 1000)");
  const double cx = 0.5 * smooth.cols, cy = 0.5 * smooth.rows, s = 0.5 * std::max(smooth.cols, smooth.rows);
  const int n = static_cast<int>(pts.size());
  cv::Mat a(n, 10, CV_64F), b(n, 1, CV_64F);
  for (int i = 0; i < n; ++i) {
    const double x = (pts[i].x - cx) / s, y = (pts[i].y - cy) / s;
    const double row[10] = {1, x, y, x * x, x * y, y * y, x * x * x, x * x * y, x * y * y, y * y * y};
    for (int k = 0; k < 10; ++k) a.at<double>(i, k) = row[k];
    b.at<double>(i) = smooth.at<float>(pts[i]);
  }
  cv::Mat coef;
  cv::solve(a, b, coef, cv::DECOMP_SVD);
  const cv::Mat residual = b - a * coef;
  cv::Mat h(n, 7, CV_64F);
  for (int i = 0; i < n; ++i) {
    const double p = pattern.at<float>(pts[i]);
    h.at<double>(i, 0) = 1;
    for (int k = 1; k <= 3; ++k) {
      h.at<double>(i, 2 * k - 1) = std::cos(k * p);
      h.at<double>(i, 2 * k) = std::sin(k * p);
    }
  }
  cv::Mat hc;
  cv::solve(h, residual, hc, cv::DECOMP_SVD);
  double sum = 0;
  for (int k = 1; k < 7; ++k) sum += hc.at<double>(k) * hc.at<double>(k);
  return std::sqrt(sum / 2);
}

}  // namespace fringe::decode
