#include "core/reconstruct/cubic.h"

#include <algorithm>
#include <cmath>

namespace fringe::reconstruct {

namespace {

int SolveQuadratic(double a, double b, double c, double roots[2]) {
  const double scale = std::max({std::abs(a), std::abs(b), std::abs(c)});
  if (scale == 0) return 0;
  if (std::abs(a) <= 1e-12 * scale) {
    if (b == 0) return 0;
    roots[0] = -c / b;
    return 1;
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return 0;
  // The numerically stable pair (no cancellation).
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  roots[0] = q / a;
  roots[1] = q != 0 ? c / q : roots[0];
  if (roots[0] > roots[1]) std::swap(roots[0], roots[1]);
  return 2;
}

}  // namespace

int SolveCubic(double a, double b, double c, double d, double roots[3]) {
  const double scale = std::max({std::abs(a), std::abs(b), std::abs(c), std::abs(d)});
  if (scale == 0) return 0;
  if (std::abs(a) <= 1e-12 * scale) return SolveQuadratic(b, c, d, roots);
  // x = t − b/(3a):  t³ + p t + q = 0.
  const double A = b / a, B = c / a, C = d / a;
  const double p = B - A * A / 3, q = 2 * A * A * A / 27 - A * B / 3 + C;
  const double shift = -A / 3;
  const double disc = q * q / 4 + p * p * p / 27;
  int n = 0;
  if (disc > 0) {
    const double s = std::sqrt(disc);
    roots[n++] = std::cbrt(-q / 2 + s) + std::cbrt(-q / 2 - s) + shift;
  } else if (p == 0) {
    roots[n++] = shift;  // triple root
  } else {
    // Three real roots: t = 2√(−p/3) cos(θ/3 − 2πk/3).
    const double m = 2 * std::sqrt(-p / 3);
    const double theta = std::acos(std::clamp(3 * q / (p * m), -1.0, 1.0));
    for (int k = 0; k < 3; ++k) roots[n++] = m * std::cos(theta / 3 - 2 * M_PI * k / 3) + shift;
  }
  for (int i = 0; i < n; ++i) {
    const double x = roots[i];
    const double f = ((a * x + b) * x + c) * x + d, df = (3 * a * x + 2 * b) * x + c;
    if (df != 0) roots[i] = x - f / df;
  }
  std::sort(roots, roots + n);
  return n;
}

double CubicRootNearest(double a, double b, double c, double d, double guess) {
  double r[3];
  const int n = SolveCubic(a, b, c, d, r);
  double best = guess, dist = INFINITY;
  for (int i = 0; i < n; ++i) {
    if (std::abs(r[i] - guess) < dist) {
      dist = std::abs(r[i] - guess);
      best = r[i];
    }
  }
  return best;
}

}  // namespace fringe::reconstruct
