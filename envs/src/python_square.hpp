#pragma once
// Gym writes squares as `v**2`, which CPython evaluates with the C library's pow(v, 2.0). glibc's
// pow is accurate to about 0.52 ulp, not correctly rounded, so it differs from the exactly
// rounded v*v about once in 2^15 calls; the golden Acrobot data shows such one-ulp differences.
// GCC folds pow(v, 2.0) into v*v even without -ffast-math, so the exponent is read from a
// volatile to keep the real library call.

#include <cmath>

namespace fisherkit::envs::detail {

inline double python_square(double v) {
  static volatile double two = 2.0;
  return std::pow(v, two);
}

}  // namespace fisherkit::envs::detail
