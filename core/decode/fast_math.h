#pragma once
// Branch-free float maths that GCC/Clang vectorise inside row loops.

#include <cmath>

namespace fringe::decode {

/// atan2(y, x) mapped into [0, 2π). Max error 2.2e-6 rad against std::atan2 (float evaluation
/// of a degree-11 minimax polynomial on [0, 1], then octant reflection); returns 0 for (0, 0).
/// That is over 3000x below the phase noise of a 1 DN camera, and 200x below the noise-free budget.
/// tests/decode/phase_test.cc measures the error over the full circle.
inline float FastAtan2Positive(float y, float x) {
  constexpr float kPi = 3.14159265358979f;
  // Plain selects (not fmax/fmin, whose NaN rules block if-conversion) so the loop vectorises.
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float mx = ax > ay ? ax : ay, mn = ax > ay ? ay : ax;
  const float a = mn / (mx > 1e-30f ? mx : 1e-30f);
  const float s = a * a;
  float r = ((((( -0.0117212f * s + 0.05265332f) * s - 0.11643287f) * s + 0.19354346f) * s -
              0.33262347f) * s + 0.99997726f) * a;
  r = ay > ax ? 0.5f * kPi - r : r;
  r = x < 0.0f ? kPi - r : r;
  r = y < 0.0f ? 2.0f * kPi - r : r;
  return r >= 2.0f * kPi ? r - 2.0f * kPi : r;
}

/// Round to nearest (ties to even) for |x| < 2^22, NaN stays NaN. Adding and subtracting
/// 1.5·2^23 forces the rounding in the FPU's default mode; unlike std::nearbyint this vectorises
/// without SSE4.1. Needs IEEE evaluation order (no -ffast-math / -fassociative-math).
inline float RoundNearest(float x) {
  constexpr float kMagic = 12582912.0f;  // 1.5 * 2^23
  return (x + kMagic) - kMagic;
}

/// a wrapped to [−π, π] (for |a| < 2^21·2π): a library-call-free std::remainder(a, 2π).
inline float WrapPi(float a) {
  constexpr float kTwoPi = 6.283185307179586f, kInvTwoPi = 0.15915494309189535f;
  return a - kTwoPi * RoundNearest(a * kInvTwoPi);
}

}  // namespace fringe::decode
