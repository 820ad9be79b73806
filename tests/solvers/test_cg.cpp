// Conjugate gradients: SPD systems solved to ‖r‖ ≤ rtol ‖b‖; indefinite, singular-inconsistent and
// bad input never reported as converged; options, warm start, callback, history, workspace.
#include "fisherkit/solvers/cg.hpp"

#include "krylov_test_problems.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class CgGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(CgGolden, MeetsTheManifestChecks) {
  const GoldenCase g = load_golden(GetParam());
  const auto& checks = g.entry["checks"];
  CgOptions opt;
  if (checks.contains("suggested_solver_rtol")) opt.rtol = checks["suggested_solver_rtol"];
  opt.maxit = static_cast<int>(20 * g.a.rows());
  const SolveResult r = cg(make_operator(g.a), g.b, opt);
  SCOPED_TRACE(r.message);
  if (checks.value("expect_error", false)) {
    EXPECT_EQ(r.status, Status::non_finite);
    EXPECT_NE(r.message.find("operator output is not finite"), std::string::npos);
    EXPECT_TRUE(r.x.allFinite());
    return;
  }
  if (checks.value("exact", false)) {
    EXPECT_EQ(r.status, Status::zero_rhs);
    EXPECT_EQ(r.stats.iterations, checks["max_krylov_iters"].get<int>());
    EXPECT_EQ((r.x - g.x).cwiseAbs().maxCoeff(), checks["abs_err_x_max"].get<double>());
    return;
  }
  EXPECT_EQ(r.status, Status::solved_rtol);  // "converges" (to x* = pinv(A) b on singular ones)
  EXPECT_LE(relative_error(r.x, g.x), checks["rel_err_x_max"].get<double>());
  EXPECT_LE(relres(g.a, r.x, g.b, g.entry["norm2_A"]), checks["rel_resid_max"].get<double>());
  if (checks.contains("mean_x_abs_max")) {
    EXPECT_LE(std::abs(r.x.mean()), checks["mean_x_abs_max"].get<double>());
  }
}

INSTANTIATE_TEST_SUITE_P(SharedGolden, CgGolden,
                         ::testing::Values("c01_spd_well_n50", "c02_fisher_damped",
                                           "c03_fisher_singular_consistent",
                                           "c06_neumann_laplacian_n500", "c09d_zero_rhs_n20",
                                           "c10a_nan_in_A"));

TEST(Cg, StopsWhenTheResidualIsBelowRtolTimesB) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(60, 0.1, 10.0), 1);
  const Vector b = random_vector(60, 2);
  CgOptions opt;
  opt.rtol = 1e-9;
  const SolveResult r = cg(make_operator(a), b, opt);
  EXPECT_EQ(r.status, Status::solved_rtol);
  EXPECT_LE(r.stats.rnorm, 1e-9 * b.norm());
  EXPECT_NEAR(r.stats.true_residual_norm, (b - a * r.x).norm(), 1e-13 * b.norm());
  EXPECT_LE(r.stats.true_residual_norm, 2e-9 * b.norm());
  EXPECT_EQ(r.stats.operator_applications, r.stats.iterations + 1);
}

TEST(Cg, SpdWithConditionNumber1e8) {
  const Vector lam = Eigen::pow(10.0, Vector::LinSpaced(50, 0.0, -8.0).array()).matrix();
  const Matrix a = symmetric_with_spectrum(lam, 3);
  const Vector xstar = random_vector(50, 4);
  const Vector b = a * xstar;
  CgOptions opt;
  opt.rtol = 1e-12;
  opt.maxit = 5000;
  const SolveResult r = cg(make_operator(a), b, opt);
  EXPECT_EQ(r.status, Status::solved_rtol) << r.message;
  EXPECT_LE(r.stats.true_residual_norm, 1e-10 * b.norm());
  EXPECT_LE(relative_error(r.x, xstar), 1e-3);
}

class CgDistinctEigenvalues : public ::testing::TestWithParam<int> {};

TEST_P(CgDistinctEigenvalues, ConvergesInAtMostKPlusTwoIterations) {
  const int k = GetParam();
  Vector diag(60);
  for (int i = 0; i < 60; ++i) diag(i) = 1.0 + 3.0 * (i % k);
  const Matrix a = diag.asDiagonal();
  CgOptions opt;
  opt.rtol = 1e-12;
  const SolveResult r = cg(make_operator(a), random_vector(60, 10 + k), opt);
  EXPECT_EQ(r.status, Status::solved_rtol);
  EXPECT_LE(r.stats.iterations, k + 2);
}

INSTANTIATE_TEST_SUITE_P(K, CgDistinctEigenvalues, ::testing::Values(1, 2, 3, 5, 8));

struct OneByOne {
  double a;
  Status status;
  double x;
};

class CgOneByOne : public ::testing::TestWithParam<OneByOne> {};

// [a] x = [2]: a > 0 is solved in one iteration; a ≤ 0 is nonpositive curvature with x = 0.
TEST_P(CgOneByOne, SolvesPositiveAndRefusesTheRest) {
  const auto c = GetParam();
  const Matrix a = Matrix::Constant(1, 1, c.a);
  const SolveResult r = cg(make_operator(a), Vector::Constant(1, 2.0));
  EXPECT_EQ(r.status, c.status) << r.message;
  EXPECT_DOUBLE_EQ(r.x(0), c.x);
}

INSTANTIATE_TEST_SUITE_P(Signs, CgOneByOne,
                         ::testing::Values(OneByOne{4.0, Status::solved_rtol, 0.5},
                                           OneByOne{-4.0, Status::nonpositive_curvature, 0.0},
                                           OneByOne{0.0, Status::nonpositive_curvature, 0.0}));

TEST(Cg, IndefiniteMatrixIsNonpositiveCurvatureNeverConverged) {
  Vector lam = Vector::LinSpaced(30, 1.0, 5.0);
  lam.head(3).array() *= -1;
  const Matrix a = symmetric_with_spectrum(lam, 5);
  const SolveResult r = cg(make_operator(a), random_vector(30, 6));
  EXPECT_EQ(r.status, Status::nonpositive_curvature) << r.message;
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.x.allFinite());
}

TEST(Cg, EigenvectorRightHandSideIsSolvedInOneIteration) {
  const Matrix a = Vector::LinSpaced(10, 1.0, 10.0).asDiagonal();
  const Vector b = Vector::Unit(10, 3);
  const SolveResult r = cg(make_operator(a), b);
  EXPECT_EQ(r.status, Status::solved_rtol);
  EXPECT_EQ(r.stats.iterations, 1);
  EXPECT_LE((r.x - b / 4.0).norm(), 1e-15);
}

TEST(Cg, ZeroRightHandSideReturnsZeroAfterNoIterations) {
  CgOptions opt;
  opt.x0 = Vector::Ones(5);
  const SolveResult r = cg(make_operator(Matrix::Identity(5, 5).eval()), Vector::Zero(5), opt);
  EXPECT_EQ(r.status, Status::zero_rhs);
  EXPECT_EQ(r.stats.iterations, 0);
  EXPECT_TRUE(r.x.isZero(0.0));
}

TEST(Cg, NonFiniteInputIsAnErrorStatus) {
  const Matrix a = Matrix::Identity(4, 4);
  Vector b = Vector::Ones(4);
  b(0) = kNaN;
  EXPECT_EQ(cg(make_operator(a), b).status, Status::non_finite);
  CgOptions opt;
  opt.x0 = Vector::Constant(4, kNaN);
  const SolveResult r = cg(make_operator(a), Vector::Ones(4), opt);
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("x0"), std::string::npos);
}

TEST(Cg, NanInOperatorOutputStopsWithTheIterationNamed) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(30, 1.0, 9.0), 7);
  const ProbeOperator op(a, 3);
  const SolveResult r = cg(op, random_vector(30, 8));
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_EQ(r.message, "operator output is not finite at iteration 3");
  EXPECT_EQ(r.stats.iterations, 2);
  EXPECT_TRUE(r.x.allFinite());
}

TEST(Cg, MisuseThrows) {
  const Matrix a = Matrix::Identity(3, 3);
  const auto op = make_operator(a);
  EXPECT_THROW(cg(op, Vector::Ones(2)), std::invalid_argument);
  CgOptions opt;
  opt.x0 = Vector::Ones(4);
  EXPECT_THROW(cg(op, Vector::Ones(3), opt), std::invalid_argument);
  opt = {};
  opt.damping = -1;
  EXPECT_THROW(cg(op, Vector::Ones(3), opt), std::invalid_argument);
  opt = {};
  opt.maxit = -5;
  EXPECT_THROW(cg(op, Vector::Ones(3), opt), std::invalid_argument);
}

class CgDamping : public ::testing::TestWithParam<double> {};

TEST_P(CgDamping, ShiftEqualsSolvingTheShiftedMatrix) {
  const double d = GetParam();
  Vector lam = Vector::LinSpaced(40, 0.0, 4.0);
  lam.head(10).setZero();  // PSD singular: only the damping makes it SPD
  const Matrix a = symmetric_with_spectrum(lam, 9);
  const Vector b = random_vector(40, 10);
  CgOptions opt;
  opt.damping = d;
  opt.rtol = 1e-13;
  const SolveResult r = cg(make_operator(a), b, opt);
  const Matrix ad = a + d * Matrix::Identity(40, 40);
  EXPECT_EQ(r.status, Status::solved_rtol);
  EXPECT_LE(relative_error(r.x, ad.llt().solve(b)), 1e-10);
}

INSTANTIATE_TEST_SUITE_P(Grid, CgDamping, ::testing::Values(1e-2, 0.3, 1.0, 10.0));

TEST(Cg, WarmStartWithTheExactSolutionTakesNoIterations) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(20, 1.0, 3.0), 11);
  const Vector b = random_vector(20, 12);
  CgOptions opt;
  opt.x0 = a.llt().solve(b);
  const SolveResult r = cg(make_operator(a), b, opt);
  EXPECT_TRUE(r.status == Status::solved_rtol || r.status == Status::solved_eps);
  EXPECT_EQ(r.stats.iterations, 0);
  EXPECT_EQ(r.x, opt.x0);
}

TEST(Cg, WarmStartKeepsTheToleranceRelativeToB) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(40, 0.5, 8.0), 13);
  const Vector b = random_vector(40, 14);
  CgOptions opt;
  opt.rtol = 1e-6;
  opt.x0 = a.llt().solve(b) + 1e-5 * random_vector(40, 15);
  const SolveResult warm = cg(make_operator(a), b, opt);
  EXPECT_EQ(warm.status, Status::solved_rtol);
  EXPECT_LE(warm.stats.rnorm, 1e-6 * b.norm());
  opt.x0.resize(0);
  EXPECT_LT(warm.stats.iterations, cg(make_operator(a), b, opt).stats.iterations);
}

TEST(Cg, CallbackCanStopTheSolve) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(30, 1.0, 100.0), 16);
  CgOptions opt;
  int calls = 0;
  opt.callback = [&](const IterationInfo& info) {
    ++calls;
    EXPECT_EQ(info.iteration, calls);
    EXPECT_DOUBLE_EQ(info.xnorm, info.x.norm());
    return info.iteration == 4;
  };
  const SolveResult r = cg(make_operator(a), random_vector(30, 17), opt);
  EXPECT_EQ(r.status, Status::user_stopped);
  EXPECT_EQ(r.stats.iterations, 4);
  EXPECT_EQ(calls, 4);
}

TEST(Cg, HistoryHoldsOneResidualPerIterationPlusTheStart) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(30, 1.0, 50.0), 18);
  const Vector b = random_vector(30, 19);
  CgOptions opt;
  opt.record_history = true;
  const SolveResult r = cg(make_operator(a), b, opt);
  ASSERT_EQ(r.stats.residual_history.size(), static_cast<std::size_t>(r.stats.iterations) + 1);
  EXPECT_DOUBLE_EQ(r.stats.residual_history.front(), b.norm());
  EXPECT_DOUBLE_EQ(r.stats.residual_history.back(), r.stats.rnorm);
}

TEST(Cg, JacobiPreconditionerCutsIterationsOnABadlyScaledSystem) {
  const Vector scale = Eigen::pow(10.0, Vector::LinSpaced(40, 0.0, 3.0).array()).matrix();
  const Matrix core = symmetric_with_spectrum(Vector::LinSpaced(40, 1.0, 2.0), 20);
  const Matrix a = scale.asDiagonal() * core * scale.asDiagonal();
  const Vector b = random_vector(40, 21);
  const Vector inv_diag = a.diagonal().cwiseInverse();
  CgOptions opt;
  opt.rtol = 1e-10;
  opt.maxit = 5000;
  const SolveResult plain = cg(make_operator(a), b, opt);
  opt.preconditioner = [&](ConstVectorRef r, VectorRef z) { z = inv_diag.cwiseProduct(r); };
  const SolveResult pre = cg(make_operator(a), b, opt);
  EXPECT_EQ(pre.status, Status::solved_rtol) << pre.message;
  EXPECT_LT(pre.stats.iterations, plain.stats.iterations);
  EXPECT_LE(relative_error(pre.x, a.llt().solve(b)), 1e-7);
}

TEST(Cg, IndefinitePreconditionerIsABreakdown) {
  CgOptions opt;
  opt.preconditioner = [](ConstVectorRef r, VectorRef z) { z = -r; };
  const SolveResult r = cg(make_operator(Matrix::Identity(6, 6).eval()), Vector::Ones(6), opt);
  EXPECT_EQ(r.status, Status::breakdown);
  EXPECT_FALSE(r.ok());
}

TEST(Cg, WorkspaceReuseGivesIdenticalResultsAndTheSameStorage) {
  const Matrix a1 = symmetric_with_spectrum(Vector::LinSpaced(35, 0.5, 5.0), 22);
  const Matrix a2 = symmetric_with_spectrum(Vector::LinSpaced(35, 0.1, 9.0), 23);
  const Vector b1 = random_vector(35, 24), b2 = random_vector(35, 25);
  const SolveResult fresh = cg(make_operator(a1), b1);
  CgWorkspace ws;
  SolveResult result;
  const ProbeOperator first(a1), second(a2), third(a1);
  cg(first, b1, {}, ws, result);
  cg(second, b2, {}, ws, result);
  cg(third, b1, {}, ws, result);
  EXPECT_EQ(result.x, fresh.x);
  EXPECT_EQ(result.stats.iterations, fresh.stats.iterations);
  for (const double* p : third.addresses()) EXPECT_TRUE(first.addresses().count(p)) << p;
}

}  // namespace
