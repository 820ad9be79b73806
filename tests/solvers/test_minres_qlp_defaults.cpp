// Defaults that must not refuse a solution (issue 10): MINRES-QLP's maxxnorm and acondlim are off
// by default, so an ill-conditioned nonsingular system with a long solution is solved.
#include "fisherkit/solvers/minres_qlp.hpp"

#include "krylov_test_problems.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <limits>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

// SPD, n = 300, eigenvalues 10^(−8 i / 299) (condition number 1e8), b ~ N(0, I): ‖b‖ ≈ 17 and
// ‖x*‖ ≈ 3e8, thirty times the SOL default maxxnorm = 1e7.
struct IllConditioned {
  Matrix a;
  Vector b, xstar;
};

IllConditioned spd_condition_1e8() {
  const int n = 300;
  Vector lam(n);
  for (int i = 0; i < n; ++i) lam[i] = std::pow(10.0, -8.0 * i / (n - 1));
  const Matrix q = random_orthogonal(n, 4242);
  IllConditioned s;
  s.a = q * lam.asDiagonal() * q.transpose();
  s.a = (0.5 * (s.a + s.a.transpose())).eval();
  s.b = random_vector(n, 99);
  s.xstar = q * (q.transpose() * s.b).cwiseQuotient(lam);
  return s;
}

TEST(MinresQlpDefaults, TheNormAndConditionLimitsAreOff) {
  const MinresQlpOptions opt;
  EXPECT_EQ(opt.maxxnorm, std::numeric_limits<double>::infinity());
  EXPECT_EQ(opt.acondlim, std::numeric_limits<double>::infinity());
  EXPECT_EQ(opt.trancond, 1e7);
}

TEST(MinresQlpDefaults, SpdConditionNumber1e8IsSolvedNotRefused) {
  const IllConditioned s = spd_condition_1e8();
  ASSERT_NEAR(s.b.norm(), 17.0, 3.0);
  ASSERT_GT(s.xstar.norm(), 1e8);
  ASSERT_LT(s.xstar.norm(), 1e9);
  const auto op = make_operator(s.a);

  // With every default, nothing refuses the solution: the solve runs to its iteration cap (4 n)
  // on the way to rtol = 1e-10, with ‖x‖ already past the old 1e7 limit.
  const SolveResult by_default = minres_qlp(op, s.b);
  EXPECT_NE(by_default.status, Status::xnorm_limit) << by_default.message;
  EXPECT_NE(by_default.status, Status::acond_limit) << by_default.message;
  EXPECT_GT(by_default.x.norm(), 1e7);
  EXPECT_TRUE(by_default.x.allFinite());

  // Given the iterations, it is solved: relres ≤ rtol, ‖x‖ ≥ 1e8, and closer to x* than
  // the first digit.
  MinresQlpOptions opt;
  opt.rtol = 1e-8;
  opt.maxit = 20 * 300;
  const SolveResult r = minres_qlp(op, s.b, opt);
  EXPECT_EQ(r.status, Status::solved_rtol) << r.message;
  EXPECT_LE(relres(s.a, r.x, s.b, 1.0), 1e-8);
  EXPECT_GT(r.x.norm(), 1e8);
  EXPECT_LT(relative_error(r.x, s.xstar), 0.5);

  // The SOL default maxxnorm = 1e7, asked for explicitly, still stops it.
  opt.maxxnorm = 1e7;
  const SolveResult limited = minres_qlp(op, s.b, opt);
  EXPECT_EQ(limited.status, Status::xnorm_limit) << limited.message;
  EXPECT_FALSE(limited.ok());
}

TEST(MinresQlpDefaults, AnExplicitConditionLimitIsHonoured) {
  const IllConditioned s = spd_condition_1e8();
  MinresQlpOptions opt;
  opt.acondlim = 1e4;
  const SolveResult r = minres_qlp(make_operator(s.a), s.b, opt);
  EXPECT_EQ(r.status, Status::acond_limit) << r.message;
  EXPECT_FALSE(r.ok());
}

}  // namespace
