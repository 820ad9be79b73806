#pragma once
// tanh over an array of doubles, vectorised, within 1 ulp: the hidden layers' activation.
//
// Eigen 3.4 has a vectorised tanh for float only; for double it calls libm once per element,
// which was the whole of the 4-64-2 forward pass's time. SLEEF's u10 functions are accurate to
// 1.0 ulp over the whole double range (subnormals, ±0, ±inf and NaN included).

#include <span>
#include <string_view>

namespace fisherkit::fisher {

/// x[i] = tanh(x[i]) for every i, with the widest SLEEF variant the build's instruction set
/// allows, chosen at compile time (never by the processor at run time), so one build gives the
/// same bits everywhere. The elements past the last full vector go through the same vector
/// function, so a value's tanh does not depend on where in the array it sits.
void tanh_in_place(std::span<double> x);

/// The SLEEF function tanh_in_place uses and its width, e.g. "SLEEF 3.5.1 Sleef_tanhd8_u10avx512f
/// (8 doubles)".
std::string_view tanh_implementation();

/// Doubles per call of that function (1 where no vector variant applies).
int tanh_lanes();

}  // namespace fisherkit::fisher
