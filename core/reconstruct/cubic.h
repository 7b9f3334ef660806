#pragma once
// Real roots of a·x³ + b·x² + c·x + d = 0 by Cardano's method (trigonometric form for three real
// roots), each polished by one Newton step. Degenerates gracefully to the quadratic / linear case
// when the leading coefficients vanish (|a| below 1e-12 of the largest coefficient).

namespace fringe::reconstruct {

/// Writes the real roots to `roots` (up to 3, ascending) and returns how many there are.
int SolveCubic(double a, double b, double c, double d, double roots[3]);

/// The real root of the cubic nearest to `guess`; `guess` itself when there is none.
double CubicRootNearest(double a, double b, double c, double d, double guess);

}  // namespace fringe::reconstruct
