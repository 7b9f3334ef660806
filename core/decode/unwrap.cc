#include "core/decode/unwrap.h"

#include <cmath>

#include "core/base/parallel.h"
#include "core/decode/fast_math.h"
#include "core/decode/graycode.h"

namespace fringe::decode {

namespace {
constexpr float kTwoPi = 6.283185307179586f;
constexpr float kInvTwoPi = 0.15915494309189535f;
}  // namespace

void UnwrapTemporal(const cv::Mat& coarse, double ratio, const cv::Mat& fine, double max_residual,
                    cv::Mat* out) {
  CV_Assert(coarse.type() == CV_32F && fine.type() == CV_32F && coarse.size() == fine.size());
  out->create(fine.size(), CV_32F);
  const float r = static_cast<float>(ratio), limit = static_cast<float>(max_residual);
  base::ParallelForRows(fine.rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const float* __restrict pc = coarse.ptr<float>(y);
      const float* __restrict pf = fine.ptr<float>(y);
      float* __restrict po = out->ptr<float>(y);
      for (int x = 0; x < fine.cols; ++x) {
        const float predicted = pc[x] * r;
        const float order = RoundNearest((predicted - pf[x]) * kInvTwoPi);
        const float phi = pf[x] + kTwoPi * order;
        // NaN inputs fail the comparison and stay NaN.
        po[x] = std::fabs(phi - predicted) <= limit ? phi : NAN;
      }
    }
  });
}

base::Status DecodeGrayCode(const std::vector<cv::Mat>& images, int bits, bool inverse,
                            double min_contrast, const cv::Mat& threshold, cv::Mat* stripe) {
  const size_t expected = inverse ? 2 * bits : bits;
  if (images.size() != expected)
    return base::Status::BadInput("Gray code: expected " + std::to_string(expected) +
                                  " images, got " + std::to_string(images.size()));
  if (!inverse && (threshold.empty() || threshold.type() != CV_32F))
    return base::Status::InvalidArgument("Gray code without inverses needs a CV_32F threshold image");
  const cv::Size size = images[0].size();
  std::vector<cv::Mat> f(images.size());
  for (size_t i = 0; i < images.size(); ++i) {
    if (images[i].size() != size || images[i].channels() != 1)
      return base::Status::BadInput("Gray code frame " + std::to_string(i) +
                                    ": size or channels differ from frame 0");
    images[i].convertTo(f[i], CV_32F);
  }
  stripe->create(size, CV_32S);
  const float mc = static_cast<float>(min_contrast);
  base::ParallelForRows(size.height, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      int* out = stripe->ptr<int>(y);
      for (int x = 0; x < size.width; ++x) {
        unsigned gray = 0;
        int weak = 0;
        for (int b = 0; b < bits; ++b) {
          float d;
          if (inverse) {
            d = f[2 * b].ptr<float>(y)[x] - f[2 * b + 1].ptr<float>(y)[x];
          } else {
            d = f[b].ptr<float>(y)[x] - threshold.ptr<float>(y)[x];
          }
          weak += std::fabs(d) < mc;
          gray = (gray << 1) | (d > 0 ? 1u : 0u);
        }
        const unsigned binary = IndexFromGray(gray);
        // Across a stripe edge exactly one Gray bit changes, so one weak bit is expected there;
        // its wrong value moves the stripe by one, which the half-period scheme tolerates.
        out[x] = weak <= 1 ? static_cast<int>(binary) : -1;
      }
    }
  });
  return base::Status::Ok();
}

void UnwrapWithGrayCode(const cv::Mat& wrapped, const cv::Mat& stripe, cv::Mat* absolute) {
  CV_Assert(wrapped.type() == CV_32F && stripe.type() == CV_32S && wrapped.size() == stripe.size());
  absolute->create(wrapped.size(), CV_32F);
  constexpr float kPi = 3.14159265358979f;
  base::ParallelForRows(wrapped.rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const float* pw = wrapped.ptr<float>(y);
      const int* ps = stripe.ptr<int>(y);
      float* po = absolute->ptr<float>(y);
      for (int x = 0; x < wrapped.cols; ++x) {
        const float coarse = kPi * (static_cast<float>(ps[x]) + 0.5f);
        const float phi = pw[x] + kTwoPi * RoundNearest((coarse - pw[x]) * kInvTwoPi);
        po[x] = ps[x] >= 0 ? phi : NAN;
      }
    }
  });
}

void PhaseToProjectorCoordinate(const cv::Mat& absolute, double pitch_px, int extent,
                                cv::Mat* coordinate) {
  CV_Assert(absolute.type() == CV_32F);
  coordinate->create(absolute.size(), CV_32F);
  const float scale = static_cast<float>(pitch_px / (2.0 * M_PI));
  const float hi = static_cast<float>(extent) - 0.5f;
  base::ParallelForRows(absolute.rows, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      const float* pa = absolute.ptr<float>(y);
      float* pu = coordinate->ptr<float>(y);
      for (int x = 0; x < absolute.cols; ++x) {
        const float u = pa[x] * scale;
        pu[x] = (u >= -0.5f && u <= hi) ? u : NAN;
      }
    }
  });
}

}  // namespace fringe::decode
