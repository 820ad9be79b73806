// tanh_in_place (SLEEF) against glibc's long double tanhl, in ulps of the double result, over the
// whole double range: a dense sweep where tanh bends, tiny and subnormal inputs where tanh(x) = x
// to within rounding, the saturated range, the special values, and random bit patterns. Also: the
// variant matches the build's instruction set, and an element's result does not depend on where
// in the array it sits (vector body or tail).

#include "fisherkit/fisher/mlp.hpp"
#include "fisherkit/fisher/vector_tanh.hpp"
#include "fisherkit/solvers/build_info.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fisherkit::fisher {
namespace {

using Limits = std::numeric_limits<double>;

// SLEEF's u10 bound is 1.0 ulp against the exact value; tanhl, the stand-in for it here, is
// itself off by a few long double ulps, each 2^-11 of a double ulp.
constexpr long double kMaxUlps = 1.0L + 0x1p-8L;

// |y - tanh(x)| in units of the spacing of doubles at tanh(x) (at the binade of the exact value,
// so a result rounded up to a power of two is not measured with the coarser spacing above it).
long double ulp_error(double x, double y) {
  const long double exact = tanhl(static_cast<long double>(x));
  const long double err = fabsl(static_cast<long double>(y) - exact);
  if (exact == 0) return err == 0 ? 0 : Limits::infinity();
  const int binade = std::max(ilogbl(exact), Limits::min_exponent - 1);
  return err / ldexpl(1.0L, binade - (Limits::digits - 1));
}

std::vector<double> sleef_tanh(std::vector<double> x) {
  tanh_in_place(x);
  return x;
}

// Every input in xs (finite ones) within kMaxUlps, or the worst one named.
::testing::AssertionResult within_one_ulp(const std::vector<double>& xs) {
  const std::vector<double> ys = sleef_tanh(xs);
  long double worst = 0;
  std::size_t at = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const long double e = ulp_error(xs[i], ys[i]);
    if (!(e <= worst)) {  // a NaN error counts as the worst
      worst = e;
      at = i;
    }
  }
  if (worst <= kMaxUlps) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s.precision(17);
  s << static_cast<double>(worst) << " ulp at x = " << xs[at] << ": got " << ys[at] << ", tanhl "
    << static_cast<double>(tanhl(static_cast<long double>(xs[at])));
  return ::testing::AssertionFailure() << s.str();
}

TEST(VectorTanh, DenseSweepOverMinus20To20) {
  // 2^21 + 1 points, spacing about 1.9e-5: every region where tanh bends, densely.
  const int n = 1 << 21;
  std::vector<double> xs(n + 1);
  for (int i = 0; i <= n; ++i) xs[i] = -20.0 + 40.0 * i / n;
  EXPECT_TRUE(within_one_ulp(xs));
}

TEST(VectorTanh, EveryBinadeFromTheSmallestSubnormalUpTo2To64) {
  // 16 mantissas in each binade, both signs: the tiny range where tanh(x) = x - x³/3 rounds to x,
  // the series-to-exp switch points inside SLEEF, and the saturation at 1.
  std::vector<double> xs;
  for (int e = Limits::min_exponent - Limits::digits; e <= 64; ++e)
    for (int k = 0; k < 16; ++k)
      for (double sign : {1.0, -1.0}) xs.push_back(sign * std::ldexp(1.0 + k / 16.0, e));
  EXPECT_TRUE(within_one_ulp(xs));
}

TEST(VectorTanh, SubnormalsComeBackUnchangedWithTheirSign) {
  std::vector<double> xs = {Limits::denorm_min(),
                            -Limits::denorm_min(),
                            Limits::min() - Limits::denorm_min(),
                            -(Limits::min() - Limits::denorm_min()),
                            Limits::min(),
                            -Limits::min()};
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::uint64_t> mantissa(1, (std::uint64_t{1} << 52) - 1);
  for (int i = 0; i < 4096; ++i) {
    const std::uint64_t sign = (i % 2) ? std::uint64_t{1} << 63 : 0;
    xs.push_back(std::bit_cast<double>(sign | mantissa(rng)));
  }
  const std::vector<double> ys = sleef_tanh(xs);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    // tanh(x) - x ≈ x³/3 is far below half the smallest subnormal: x is the rounded result.
    EXPECT_EQ(ys[i], xs[i]) << "x = " << xs[i];
    EXPECT_EQ(std::signbit(ys[i]), std::signbit(xs[i])) << "x = " << xs[i];
  }
}

TEST(VectorTanh, SignedZerosKeepTheirSign) {
  const std::vector<double> ys = sleef_tanh({0.0, -0.0, 0.0, -0.0, 0.0});
  for (std::size_t i = 0; i < ys.size(); ++i) {
    EXPECT_EQ(ys[i], 0.0);
    EXPECT_EQ(std::signbit(ys[i]), i % 2 == 1) << "element " << i;
  }
}

TEST(VectorTanh, LargeValuesAndInfinitiesSaturateAtExactlyOne) {
  // tanh(x) rounds to 1 from x ≈ 19.06 on: 1 - tanh(x) ≈ 2 e^-2x is below half an ulp of 1.
  const std::vector<double> big = {19.5,  20.0, 22.0,  30.0,          100.0,
                                   710.0, 1e10, 1e300, Limits::max(), Limits::infinity()};
  std::vector<double> xs;
  for (double b : big) {
    xs.push_back(b);
    xs.push_back(-b);
  }
  const std::vector<double> ys = sleef_tanh(xs);
  for (std::size_t i = 0; i < xs.size(); ++i)
    EXPECT_EQ(ys[i], std::copysign(1.0, xs[i])) << "x = " << xs[i];
}

TEST(VectorTanh, NaNsStayNaN) {
  const double payload = std::bit_cast<double>(std::uint64_t{0x7FF8000000000123});
  const std::vector<double> xs = {Limits::quiet_NaN(), -Limits::quiet_NaN(), payload, 1.0,
                                  Limits::quiet_NaN()};
  const std::vector<double> ys = sleef_tanh(xs);
  EXPECT_TRUE(std::isnan(ys[0]));
  EXPECT_TRUE(std::isnan(ys[1]));
  EXPECT_TRUE(std::isnan(ys[2]));
  EXPECT_LE(ulp_error(1.0, ys[3]), kMaxUlps) << "a NaN beside it must not disturb 1.0";
  EXPECT_TRUE(std::isnan(ys[4]));
}

TEST(VectorTanh, RandomBitPatternsOverTheWholeRange) {
  // Uniform in the bit pattern: every exponent equally likely, so mostly huge and tiny values.
  std::mt19937_64 rng(2024);
  std::vector<double> xs;
  while (xs.size() < (1u << 20)) {
    const double x = std::bit_cast<double>(rng());
    if (std::isfinite(x)) xs.push_back(x);
  }
  EXPECT_TRUE(within_one_ulp(xs));
}

TEST(VectorTanh, RandomValuesWhereNetworksLive) {
  // Pre-activations of a trained Q-network: mostly within a few units of zero.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 3.0);
  std::uniform_real_distribution<double> uniform(-40.0, 40.0);
  std::vector<double> xs;
  for (int i = 0; i < (1 << 19); ++i) {
    xs.push_back(normal(rng));
    xs.push_back(uniform(rng));
  }
  EXPECT_TRUE(within_one_ulp(xs));
}

TEST(VectorTanh, AValueGivesTheSameBitsWhereverItSits) {
  // Lengths around the vector width put each value in the vector body and in the tail.
  const std::vector<double> values = {0.3, -1.7, 2.5e-9, 7.25, -0.999, 18.9, 4e-300, -0.0};
  const std::size_t lanes = static_cast<std::size_t>(tanh_lanes());
  for (double v : values) {
    const double alone = sleef_tanh(std::vector<double>(lanes, v))[0];
    for (std::size_t n = 1; n <= 3 * lanes + 1; ++n) {
      for (std::size_t at = 0; at < n; ++at) {
        std::vector<double> xs(n, 0.5);
        xs[at] = v;
        const double got = sleef_tanh(xs)[at];
        EXPECT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(alone))
            << "x = " << v << ", element " << at << " of " << n;
      }
    }
  }
}

TEST(VectorTanh, AnEmptyArrayIsLeftAlone) {
  std::vector<double> none;
  tanh_in_place(none);
  EXPECT_TRUE(none.empty());
  double guard[2] = {0.25, 0.5};
  tanh_in_place(std::span<double>(guard, 0));
  EXPECT_EQ(guard[0], 0.25);
  EXPECT_EQ(guard[1], 0.5);
}

TEST(VectorTanh, UsesTheWidestVariantTheBuildsInstructionSetAllows) {
  // The tree compiles with one set of flags, so what this test was compiled for is what the
  // library was.
  const std::string name(tanh_implementation());
  EXPECT_NE(name.find("SLEEF"), std::string::npos) << name;
#if defined(__AVX512F__)
  EXPECT_EQ(tanh_lanes(), 8) << name;
  EXPECT_NE(name.find("avx512f"), std::string::npos) << name;
#elif defined(__AVX2__) && defined(__FMA__)
  EXPECT_EQ(tanh_lanes(), 4) << name;
  EXPECT_NE(name.find("avx2"), std::string::npos) << name;
#elif defined(__AVX__)
  EXPECT_EQ(tanh_lanes(), 4) << name;
#elif defined(__SSE2__)
  EXPECT_EQ(tanh_lanes(), 2) << name;
#else
  EXPECT_EQ(tanh_lanes(), 1) << name;
#endif
  const std::string features = solvers::build_info().features;
  if (tanh_lanes() == 8) {
    EXPECT_NE(features.find("avx512f"), std::string::npos) << features;
  }
}

TEST(VectorTanh, TheMlpsHiddenLayersUseIt) {
  // One hidden layer of width 5 with identity weights on a 5-input network: the hidden
  // activations are tanh of the states, and the linear head with weights e_j reads them out.
  const int width = 5;
  const Mlp net({{width, width, width}, Activation::tanh});
  Vector theta = Vector::Zero(net.num_params());
  for (int l = 0; l < 2; ++l)
    for (int j = 0; j < width; ++j) theta[net.weight_offset(l) + j * width + j] = 1.0;
  Matrix states(3, width);
  states << 0.1, -2.0, 3.5, 1e-3, -7.0, 19.0, -0.5, 0.75, 2e-8, 1.25, -4.0, 0.0, 6.0, -1e-5, 0.3;
  MlpWorkspace ws;
  net.forward(theta, states, ws);
  std::vector<double> expected(states.data(), states.data() + states.size());
  tanh_in_place(expected);
  for (Eigen::Index k = 0; k < states.size(); ++k) {
    EXPECT_EQ(ws.layer_input(1).data()[k], expected[k]) << "element " << k;
    EXPECT_EQ(ws.output().data()[k], expected[k]) << "element " << k;
    // The derivative comes from the stored activation, not from a second tanh.
    const double h = expected[k];
    EXPECT_DOUBLE_EQ(ws.derivative(1).data()[k], 1.0 - h * h) << "element " << k;
  }
}

}  // namespace
}  // namespace fisherkit::fisher
