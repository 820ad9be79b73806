// Power iteration, Lanczos and the paper's Rayleigh-quotient ascent against the exact λmax.
#include "fisherkit/solvers/lanczos.hpp"
#include "fisherkit/solvers/power_iteration.hpp"
#include "fisherkit/solvers/rayleigh_ascent.hpp"
#include "fisherkit/solvers/symmetric_eigen.hpp"

#include "exact_problems.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

// A Fisher-like PSD matrix (1/m) JᵀJ, rank m, with its exact spectrum.
struct FisherProblem {
  Matrix a;
  double lambda_max;
  double lambda_min;
};

FisherProblem fisher_problem(Eigen::Index m, Eigen::Index p, std::uint64_t seed) {
  FisherProblem f;
  f.a = fisher_matrix(random_matrix(m, p, seed), 1.0 / m, 0.0);
  const SymmetricEigen eig(f.a);
  f.lambda_max = eig.lambda_max();
  f.lambda_min = eig.lambda_min();
  return f;
}

TEST(PowerIteration, FindsTheExactLambdaMaxOfAFisherMatrix) {
  const auto f = fisher_problem(32, 200, 1);
  std::mt19937_64 engine(42);
  const auto op = make_operator(f.a);
  const CountingOperator counted(op);
  PowerIterationOptions options;
  options.tolerance = 1e-7;
  options.max_iterations = 5000;
  const auto e = power_iteration(counted, engine, options);
  ASSERT_TRUE(e.converged) << e.message;
  EXPECT_EQ(e.status, Status::solved_rtol);
  EXPECT_NEAR(e.value, f.lambda_max, 1e-10 * f.lambda_max);
  EXPECT_EQ(e.operator_applications, counted.count());
  EXPECT_EQ(e.operator_applications, e.iterations);
  EXPECT_LE(e.residual_norm, 1e-7 * e.value);
  EXPECT_NEAR((f.a * e.vector - e.value * e.vector).norm(), e.residual_norm, 1e-12);
}

TEST(PowerIteration, IsDeterministicForAGivenEngineSeed) {
  const auto f = fisher_problem(8, 40, 2);
  std::mt19937_64 e1(7), e2(7);
  EXPECT_EQ(power_iteration(make_operator(f.a), e1).value,
            power_iteration(make_operator(f.a), e2).value);
}

TEST(PowerIteration, ReportsTheCapWhenNotConverged) {
  Vector eigenvalues(50);
  eigenvalues.setLinSpaced(1.0, 2.0);
  const Matrix a = with_eigenvalues(eigenvalues, 3);  // λ2/λ1 ≈ 0.99: slow
  std::mt19937_64 engine(1);
  PowerIterationOptions options;
  options.max_iterations = 5;
  const auto e = power_iteration(make_operator(a), engine, options);
  EXPECT_FALSE(e.converged);
  EXPECT_EQ(e.status, Status::max_iterations);
  EXPECT_EQ(e.operator_applications, 5);
}

TEST(Lanczos, FindsLambdaMaxAndLambdaMinOfAFisherMatrixToTolerance) {
  const auto f = fisher_problem(32, 200, 1);
  Matrix damped = f.a;
  damped.diagonal().array() += 1e-3;
  std::mt19937_64 engine(42);
  const auto op = make_operator(damped);
  const CountingOperator counted(op);
  const auto r = lanczos(counted, engine);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.lambda_max, f.lambda_max + 1e-3, 1e-9 * f.lambda_max);
  EXPECT_NEAR(r.lambda_min, 1e-3, 1e-9 * f.lambda_max);
  EXPECT_EQ(r.operator_applications, counted.count());
  EXPECT_LE(r.iterations, 200);
  EXPECT_EQ(r.ritz_values.size(), r.iterations);
}

TEST(Lanczos, FullReorthogonalisationFindsEveryEigenvalueOfASmallSpectrum) {
  Vector eigenvalues(6);
  eigenvalues << 1, 2, 3, 4, 5, 6;
  Vector repeated(60);
  for (int i = 0; i < 60; ++i) repeated[i] = eigenvalues[i % 6];  // 6 distinct values
  const Matrix a = with_eigenvalues(repeated, 4);
  std::mt19937_64 engine(3);
  const auto r = lanczos(make_operator(a), engine);
  ASSERT_TRUE(r.converged);
  EXPECT_LE(r.iterations, 7);  // the Krylov space is invariant after 6 steps
  ASSERT_EQ(r.ritz_values.size(), 6);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.ritz_values[i], eigenvalues[i], 1e-12);
}

TEST(Lanczos, ReportsTheCapAndNonFiniteOutput) {
  const auto f = fisher_problem(32, 200, 1);
  std::mt19937_64 engine(42);
  LanczosOptions options;
  options.max_iterations = 3;
  const auto r = lanczos(make_operator(f.a), engine, options);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, Status::max_iterations);
  EXPECT_EQ(r.operator_applications, 3);
  EXPECT_LE(r.lambda_max, f.lambda_max * (1 + 1e-12));  // Ritz values interlace

  const auto nan_op = make_operator(3, [](ConstVectorRef, VectorRef y) {
    y.setConstant(std::numeric_limits<double>::quiet_NaN());
  });
  EXPECT_EQ(lanczos(nan_op, engine).status, Status::non_finite);
  EXPECT_EQ(power_iteration(nan_op, engine).status, Status::non_finite);
  EXPECT_EQ(rayleigh_ascent(nan_op, engine).status, Status::non_finite);
}

TEST(RayleighAscent, WithTheCorrectedStopItApproachesLambdaMaxFromBelow) {
  // A spectrum like the paper's CartPole Fisher (λmax of order 10–100) in a small space.
  Vector eigenvalues(40);
  eigenvalues.setLinSpaced(0.0, 5.0);
  eigenvalues[39] = 20.0;
  const Matrix a = with_eigenvalues(eigenvalues, 5);
  std::mt19937_64 engine(11);
  const auto e = rayleigh_ascent(make_operator(a), engine);
  EXPECT_TRUE(e.converged) << e.message;
  EXPECT_EQ(e.status, Status::solved_rtol);
  EXPECT_LT(e.iterations, 10000);
  EXPECT_EQ(e.operator_applications, e.iterations + 1);
  EXPECT_LE(e.value, 20.0 * (1 + 1e-12));  // a Rayleigh quotient never exceeds λmax
  EXPECT_NEAR(e.value, 20.0, 0.05 * 20.0);
}

TEST(RayleighAscent, ThePapersLiteralTestWouldStopAtOnceFarFromLambdaMax) {
  // With the inverted test ("break if ‖Δv‖² > c") the first, large step ends the ascent; running a
  // single step shows how far off that estimate is, which is why the test is corrected.
  Vector eigenvalues(40);
  eigenvalues.setLinSpaced(0.0, 5.0);
  eigenvalues[39] = 20.0;
  const Matrix a = with_eigenvalues(eigenvalues, 5);
  std::mt19937_64 engine(11);
  RayleighAscentOptions one_step;
  one_step.max_steps = 1;
  const auto e = rayleigh_ascent(make_operator(a), engine, one_step);
  EXPECT_FALSE(e.converged);
  EXPECT_EQ(e.status, Status::max_iterations);
  EXPECT_LT(e.value, 0.5 * 20.0);
}

TEST(EigenvalueEstimators, MisuseThrows) {
  const Matrix a = Matrix::Identity(3, 3);
  std::mt19937_64 engine(1);
  PowerIterationOptions p;
  p.max_iterations = 0;
  EXPECT_THROW(power_iteration(make_operator(a), engine, p), std::invalid_argument);
  p = {};
  p.tolerance = 0;
  EXPECT_THROW(power_iteration(make_operator(a), engine, p), std::invalid_argument);
  LanczosOptions l;
  l.tolerance = -1;
  EXPECT_THROW(lanczos(make_operator(a), engine, l), std::invalid_argument);
  RayleighAscentOptions r;
  r.step = 0;
  EXPECT_THROW(rayleigh_ascent(make_operator(a), engine, r), std::invalid_argument);
  r = {};
  r.max_steps = 0;
  EXPECT_THROW(rayleigh_ascent(make_operator(a), engine, r), std::invalid_argument);
  const Matrix empty(0, 0);
  EXPECT_THROW(power_iteration(make_operator(empty), engine), std::invalid_argument);
}

}  // namespace

// The start vectors come from Marsaglia's polar method on the engine's top 53 bits, not from
// std::normal_distribution, so a seed gives the same estimates with every standard library. The
// expected numbers were computed from that definition alone (an independent mt19937_64 and IEEE
// doubles), in every build: the sum of squares is kept from becoming an FMA.
TEST(StartVector, TheNormalDrawsArePinnedForSeeds0And42) {
  std::mt19937_64 zero(0);
  detail::PortableNormal a(zero);
  EXPECT_EQ(a(), -0x1.ece008b6223b9p-2);
  EXPECT_EQ(a(), 0x1.a17559eca5e3fp-4);
  EXPECT_EQ(a(), 0x1.0a30cee39725bp-4);
  EXPECT_EQ(a(), -0x1.5c78002cd6723p-1);
  std::mt19937_64 forty_two(42);
  detail::PortableNormal b(forty_two);
  EXPECT_EQ(b(), 0x1.4b37d0b4daa8fp+0);
  EXPECT_EQ(b(), 0x1.68f438d8aec29p-1);
  EXPECT_EQ(b(), 0x1.978762f4a05dcp-2);
  EXPECT_EQ(b(), -0x1.25efc127557c4p-1);
}

TEST(StartVector, IsTheNormalisedDrawsInOrder) {
  std::mt19937_64 e(7), f(7);
  const Vector v = detail::random_unit_vector(5, e);
  detail::PortableNormal normal(f);
  Vector w(5);
  for (auto& x : w) x = normal();
  EXPECT_NEAR(v.norm(), 1.0, 1e-15);
  for (Eigen::Index i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(v(i), w(i) / w.norm());
}
