// MINRES-QLP: what it returns on SPD, indefinite, singular (consistent or not) and degenerate
// systems, and how its options, warm start, callback, history and workspace behave.
#include "fisherkit/solvers/minres_qlp.hpp"

#include "krylov_test_problems.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- golden cases ---------------------------------------------------------------------------

class MinresQlpGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(MinresQlpGolden, MeetsTheManifestChecks) {
  const GoldenCase g = load_golden(GetParam());
  const auto& checks = g.entry["checks"];
  MinresQlpOptions opt;
  if (checks.contains("suggested_solver_rtol")) opt.rtol = checks["suggested_solver_rtol"];
  opt.maxit = static_cast<int>(20 * g.a.rows());
  const auto op = make_operator(g.a);
  const SolveResult r = minres_qlp(op, g.b, opt);
  SCOPED_TRACE(r.message);

  if (checks.value("expect_error", false)) {
    EXPECT_EQ(r.status, Status::non_finite);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.message.find("operator output is not finite"), std::string::npos);
    EXPECT_TRUE(r.x.allFinite());
    return;
  }
  if (checks.value("exact", false)) {  // b = 0: flag 0, x = 0 after 0 iterations
    EXPECT_EQ(r.status, Status::zero_rhs);
    EXPECT_EQ(r.stats.iterations, checks["max_krylov_iters"].get<int>());
    EXPECT_EQ((r.x - g.x).cwiseAbs().maxCoeff(), checks["abs_err_x_max"].get<double>());
    return;
  }
  // Every other case expects flag 1/3: Ax = b solved (the minimum-length x on singular ones).
  EXPECT_TRUE(r.status == Status::solved_rtol || r.status == Status::solved_eps)
      << to_string(r.status);
  const double norm2_a = g.entry["norm2_A"];
  EXPECT_LE(relative_error(r.x, g.x), checks["rel_err_x_max"].get<double>());
  EXPECT_LE(relres(g.a, r.x, g.b, norm2_a), checks["rel_resid_max"].get<double>());
  if (checks.contains("mean_x_abs_max")) {
    EXPECT_LE(std::abs(r.x.mean()), checks["mean_x_abs_max"].get<double>());
  }
  EXPECT_NEAR(r.stats.true_residual_norm, (g.b - g.a * r.x).norm(), 1e-12 * g.b.norm());
}

INSTANTIATE_TEST_SUITE_P(SharedGolden, MinresQlpGolden,
                         ::testing::Values("c01_spd_well_n50", "c02_fisher_damped",
                                           "c03_fisher_singular_consistent",
                                           "c06_neumann_laplacian_n500", "c09d_zero_rhs_n20",
                                           "c10a_nan_in_A"));

TEST(MinresQlp, GoldenFisherMatrixFreeWithDampingAsShiftMatchesTheAssembledMatrix) {
  const GoldenCase g = load_golden("c02_fisher_damped");
  const Matrix j = read_matrix_market(golden_dir() + "c02_fisher_damped/J.mtx");
  const double m = static_cast<double>(j.rows());
  const auto fisher = make_operator(j.cols(), [&](ConstVectorRef x, VectorRef y) {
    const Vector u = j * x / m;
    y.noalias() = j.transpose() * u;
  });
  MinresQlpOptions opt;
  opt.rtol = 1e-10;
  opt.damping = g.entry["damping_d"];
  const SolveResult r = minres_qlp(fisher, g.b, opt);
  EXPECT_EQ(r.status, Status::solved_rtol) << r.message;
  EXPECT_LE(relative_error(r.x, g.x), 1e-8);
}

// ---- singular, indefinite, ill-conditioned ------------------------------------------------------

Vector spectrum_with_zeros(int n, int nullity) {
  Vector lam = Vector::LinSpaced(n, 0.5, 4.0);
  lam.head(nullity).setZero();
  return lam;
}

TEST(MinresQlp, SingularConsistentSystemGivesTheMinimumLengthSolution) {
  const Matrix a = symmetric_with_spectrum(spectrum_with_zeros(40, 7), 11);
  const Vector b = a * random_vector(40, 12);  // in range(A)
  MinresQlpOptions opt;
  opt.rtol = 1e-12;
  const SolveResult r = minres_qlp(make_operator(a), b, opt);
  EXPECT_TRUE(r.status == Status::solved_rtol || r.status == Status::solved_eps) << r.message;
  EXPECT_LE(relative_error(r.x, pseudoinverse_solve(a, b)), 1e-9);
}

struct InconsistentCase {
  const char* name;
  bool indefinite;
};

class MinresQlpInconsistent : public ::testing::TestWithParam<InconsistentCase> {
 protected:
  void SetUp() override {
    Vector lam = spectrum_with_zeros(40, 5);
    if (GetParam().indefinite) lam.tail(10).array() *= -1;
    a = symmetric_with_spectrum(lam, 21);
    b = random_vector(40, 22);  // has a null-space component: no exact solution
  }
  Matrix a;
  Vector b;
};

// With the default tight rtol the LS test cannot be met in double precision: the lagged relAres
// bottoms out near 6e-9 once T_k's near-null Ritz value has converged (|γ_k| ~ 1e-8 ‖A‖), then
// grows ~4× per step as rounding is amplified by 1/|γ_k|. The solver stops at that turn, drops
// the new component and reports Status::singular (flag 9, not ok: rtol was not met) with x the
// minimum-length solution to the attainable accuracy: its null-space part is at rounding level,
// its range part within a few 1e-8 of pinv(A) b (the old ‖x‖-limit exit was 1e-6..1e-5 off).
TEST_P(MinresQlpInconsistent, TightToleranceStopsAtTheAttainableMinimumLengthSolution) {
  const SolveResult r = minres_qlp(make_operator(a), b);
  EXPECT_EQ(r.status, Status::singular) << r.message;
  EXPECT_FALSE(r.ok());
  const Vector xpinv = pseudoinverse_solve(a, b);
  EXPECT_LE(relative_error(r.x, xpinv), 5e-8);
  const Vector res = b - a * r.x;
  EXPECT_LE((a * res).norm() / (4.0 * res.norm()), 1e-7);
  // The null-space part of x is at rounding level: A⁺A x = x.
  EXPECT_LE((pseudoinverse_solve(a, a * r.x) - r.x).norm(), 1e-12 * xpinv.norm());
}

// A looser rtol stops on the LS test: x is then a least-squares solution to that tolerance (its
// null-space component is not yet removed, so not the minimum-length one).
TEST_P(MinresQlpInconsistent, LooseToleranceStopsOnTheLeastSquaresTest) {
  MinresQlpOptions opt;
  opt.rtol = 1e-6;
  const SolveResult r = minres_qlp(make_operator(a), b, opt);
  EXPECT_EQ(r.status, Status::least_squares_rtol) << r.message;
  EXPECT_TRUE(r.ok());
  const Vector res = b - a * r.x;
  EXPECT_LE((a * res).norm() / (4.0 * res.norm()), 1e-6);
  EXPECT_NEAR(res.norm(), (b - a * pseudoinverse_solve(a, b)).norm(), 1e-6 * b.norm());
}

INSTANTIATE_TEST_SUITE_P(Spectra, MinresQlpInconsistent,
                         ::testing::Values(InconsistentCase{"psd", false},
                                           InconsistentCase{"indefinite", true}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(MinresQlp, KrylovJlMinimumLengthExample) {
  // A = diag(1, 2, 3, 0): with b = ones the pseudoinverse solution is (1, 1/2, 1/3, 0); with
  // b = (1, 2, 3, 1) it is (1, 1, 1, 0). Both are inconsistent (b₄ ≠ 0).
  const Matrix a = Eigen::Vector4d(1, 2, 3, 0).asDiagonal();
  for (const Vector& b :
       {(Vector(4) << 1, 1, 1, 1).finished(), (Vector(4) << 1, 2, 3, 1).finished()}) {
    const SolveResult r = minres_qlp(make_operator(a), b);
    const Vector expected = (Vector(4) << b(0) / 1, b(1) / 2, b(2) / 3, 0).finished();
    EXPECT_TRUE(r.status == Status::least_squares_rtol || r.status == Status::least_squares_eps)
        << to_string(r.status);
    EXPECT_LE((r.x - expected).norm(), 1e-12) << r.x.transpose();
  }
}

TEST(MinresQlp, IndefiniteNonsingularSystemIsSolved) {
  Vector lam = Vector::LinSpaced(60, -3.0, 5.0);
  for (auto& l : lam) {
    if (std::abs(l) < 0.2) l = 0.2;
  }
  const Matrix a = symmetric_with_spectrum(lam, 31);
  const Vector b = random_vector(60, 32);
  MinresQlpOptions opt;
  opt.rtol = 1e-12;
  const SolveResult r = minres_qlp(make_operator(a), b, opt);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_LE(relative_error(r.x, a.lu().solve(b)), 1e-9);
}

TEST(MinresQlp, SpdWithConditionNumber1e8) {
  const Vector lam = Eigen::pow(10.0, Vector::LinSpaced(50, 0.0, -8.0).array()).matrix();
  const Matrix a = symmetric_with_spectrum(lam, 41);
  const Vector xstar = random_vector(50, 42);
  const Vector b = a * xstar;
  MinresQlpOptions opt;
  opt.rtol = 1e-14;
  opt.maxit = 2000;
  const SolveResult r = minres_qlp(make_operator(a), b, opt);
  EXPECT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  EXPECT_LE(relres(a, r.x, b, 1.0), 1e-11);
  EXPECT_LE(relative_error(r.x, xstar), 1e-4);  // forward error ~ cond · relres
  EXPECT_GT(r.stats.acond, 1e6);                // the estimate sees most of the 1e8
}

TEST(MinresQlp, SolutionLargerThanMaxxnormStopsOnTheLimit) {
  const Vector lam = Eigen::pow(10.0, Vector::LinSpaced(50, 0.0, -8.0).array()).matrix();
  const Matrix a = symmetric_with_spectrum(lam, 41);
  MinresQlpOptions opt;
  opt.maxxnorm = 1e7;  // the SOL default; ours is off (issue 10)
  const SolveResult r =
      minres_qlp(make_operator(a), 1e3 * random_vector(50, 43), opt);  // ‖x*‖ ~ 1e10
  EXPECT_EQ(r.status, Status::xnorm_limit) << r.message;
  EXPECT_FALSE(r.ok());
  EXPECT_LE(r.x.norm(), 1e7 * 1.01);
}

// ---- spectrum and degenerate right-hand sides ------------------------------------------------

class MinresQlpDistinctEigenvalues : public ::testing::TestWithParam<int> {};

TEST_P(MinresQlpDistinctEigenvalues, ConvergesInAtMostKPlusTwoIterations) {
  const int k = GetParam();
  Vector diag(60);
  for (int i = 0; i < 60; ++i) diag(i) = 1.0 + 3.0 * (i % k);
  const Matrix a = diag.asDiagonal();
  MinresQlpOptions opt;
  opt.rtol = 1e-12;
  const SolveResult r = minres_qlp(make_operator(a), random_vector(60, 50 + k), opt);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_LE(r.stats.iterations, k + 2);
}

INSTANTIATE_TEST_SUITE_P(K, MinresQlpDistinctEigenvalues, ::testing::Values(1, 2, 3, 5, 8));

struct OneByOne {
  double a, b;
  Status status;
  double x;
};

class MinresQlpOneByOne : public ::testing::TestWithParam<OneByOne> {};

// [a] x = [b]: b is always an eigenvector, so a ≠ 0 gives x = b / a (flag −1, 1 iteration), and
// a = 0 gives (A b = 0) x = 0, the minimum-length least-squares solution.
TEST_P(MinresQlpOneByOne, ReturnsBOverAOrTheLeastSquaresZero) {
  const auto c = GetParam();
  const Matrix a = Matrix::Constant(1, 1, c.a);
  const SolveResult r = minres_qlp(make_operator(a), Vector::Constant(1, c.b));
  EXPECT_EQ(r.status, c.status) << r.message;
  EXPECT_DOUBLE_EQ(r.x(0), c.x);
  EXPECT_EQ(r.stats.iterations, 1);
}

INSTANTIATE_TEST_SUITE_P(Signs, MinresQlpOneByOne,
                         ::testing::Values(OneByOne{4.0, 2.0, Status::eigenvector, 0.5},
                                           OneByOne{-4.0, 2.0, Status::eigenvector, -0.5},
                                           OneByOne{0.0, 2.0, Status::least_squares_eps, 0.0}));

TEST(MinresQlp, EigenvectorRightHandSideIsSolvedInOneIteration) {
  const Matrix a = Vector::LinSpaced(10, 1.0, 10.0).asDiagonal();
  const Vector b = 3.0 * Vector::Unit(10, 6);  // eigenvalue 7
  const SolveResult r = minres_qlp(make_operator(a), b);
  EXPECT_EQ(r.status, Status::eigenvector);
  EXPECT_EQ(r.stats.iterations, 1);
  EXPECT_LE((r.x - b / 7.0).norm(), 1e-15);
}

TEST(MinresQlp, ZeroRightHandSideReturnsZeroAfterNoIterations) {
  const Matrix a = Matrix::Identity(5, 5);
  MinresQlpOptions opt;
  opt.x0 = Vector::Ones(5);  // ignored: b = 0 means x = 0
  const SolveResult r = minres_qlp(make_operator(a), Vector::Zero(5), opt);
  EXPECT_EQ(r.status, Status::zero_rhs);
  EXPECT_EQ(r.stats.iterations, 0);
  EXPECT_EQ(r.stats.operator_applications, 0);
  EXPECT_TRUE(r.x.isZero(0.0));
}

// ---- bad input --------------------------------------------------------------------------------

TEST(MinresQlp, NonFiniteRightHandSideOrWarmStartIsAnErrorStatus) {
  const Matrix a = Matrix::Identity(4, 4);
  Vector b = Vector::Ones(4);
  b(2) = kNaN;
  SolveResult r = minres_qlp(make_operator(a), b);
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("right-hand side"), std::string::npos);
  MinresQlpOptions opt;
  opt.x0 = Vector::Ones(4);
  opt.x0(1) = std::numeric_limits<double>::infinity();
  r = minres_qlp(make_operator(a), Vector::Ones(4), opt);
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("x0"), std::string::npos);
}

TEST(MinresQlp, NanInOperatorOutputStopsWithTheIterationNamed) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(30, 1.0, 9.0), 61);
  const ProbeOperator op(a, 3);
  const SolveResult r = minres_qlp(op, random_vector(30, 62));
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.message, "operator output is not finite at iteration 3");
  EXPECT_EQ(r.stats.iterations, 2);
  EXPECT_TRUE(r.x.allFinite());
}

TEST(MinresQlp, MisuseThrows) {
  const Matrix a = Matrix::Identity(3, 3);
  const auto op = make_operator(a);
  EXPECT_THROW(minres_qlp(op, Vector::Ones(4)), std::invalid_argument);
  MinresQlpOptions opt;
  opt.x0 = Vector::Ones(2);
  EXPECT_THROW(minres_qlp(op, Vector::Ones(3), opt), std::invalid_argument);
  opt = {};
  opt.damping = -1e-3;
  EXPECT_THROW(minres_qlp(op, Vector::Ones(3), opt), std::invalid_argument);
  opt = {};
  opt.maxit = 0;
  EXPECT_THROW(minres_qlp(op, Vector::Ones(3), opt), std::invalid_argument);
  opt = {};
  opt.rtol = kNaN;
  EXPECT_THROW(minres_qlp(op, Vector::Ones(3), opt), std::invalid_argument);
}

// ---- options ----------------------------------------------------------------------------------

class MinresQlpDamping : public ::testing::TestWithParam<double> {};

TEST_P(MinresQlpDamping, ShiftEqualsSolvingTheShiftedMatrix) {
  const double d = GetParam();
  const Matrix a = symmetric_with_spectrum(spectrum_with_zeros(40, 10), 71);  // PSD, singular
  const Vector b = random_vector(40, 72);
  MinresQlpOptions opt;
  opt.damping = d;
  opt.rtol = 1e-13;
  const SolveResult shifted = minres_qlp(make_operator(a), b, opt);
  const Matrix ad = a + d * Matrix::Identity(40, 40);
  opt.damping = 0;
  const SolveResult explicit_matrix = minres_qlp(make_operator(ad), b, opt);
  EXPECT_TRUE(shifted.ok()) << shifted.message;
  EXPECT_LE(relative_error(shifted.x, explicit_matrix.x), 1e-10);
  EXPECT_LE(relative_error(shifted.x, ad.llt().solve(b)), 1e-10);
}

INSTANTIATE_TEST_SUITE_P(Grid, MinresQlpDamping, ::testing::Values(1e-2, 0.3, 1.0, 10.0));

TEST(MinresQlp, AllQlpAndAllMinresAgreeOnAWellConditionedSystem) {
  Vector lam = Vector::LinSpaced(50, 1.0, 6.0);
  lam.head(20).array() *= -1;
  const Matrix a = symmetric_with_spectrum(lam, 81);
  const Vector b = random_vector(50, 82);
  MinresQlpOptions opt;
  opt.rtol = 1e-13;
  opt.trancond = 1;
  const SolveResult qlp = minres_qlp(make_operator(a), b, opt);
  opt.trancond = 1e300;
  const SolveResult minres = minres_qlp(make_operator(a), b, opt);
  EXPECT_EQ(qlp.stats.minres_iterations, 0);
  EXPECT_EQ(qlp.stats.qlp_iterations, qlp.stats.iterations);
  EXPECT_EQ(minres.stats.qlp_iterations, 0);
  EXPECT_EQ(minres.stats.minres_iterations, minres.stats.iterations);
  EXPECT_TRUE(qlp.ok());
  EXPECT_TRUE(minres.ok());
  EXPECT_LE(relative_error(qlp.x, minres.x), 1e-11);
  EXPECT_NEAR(qlp.stats.iterations, minres.stats.iterations, 1);
}

TEST(MinresQlp, SwitchesToQlpOnceTheConditionEstimatePassesTranCond) {
  const Vector lam = Eigen::pow(10.0, Vector::LinSpaced(40, 0.0, -9.0).array()).matrix();
  const Matrix a = symmetric_with_spectrum(lam, 83);
  MinresQlpOptions opt;
  opt.rtol = 1e-15;
  opt.trancond = 1e3;
  const SolveResult r = minres_qlp(make_operator(a), random_vector(40, 84), opt);
  EXPECT_GT(r.stats.minres_iterations, 0);
  EXPECT_GT(r.stats.qlp_iterations, 0);
  EXPECT_EQ(r.stats.iterations, r.stats.minres_iterations + r.stats.qlp_iterations);
}

TEST(MinresQlp, WarmStartWithTheExactSolutionTakesNoIterations) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(20, 1.0, 3.0), 91);
  const Vector b = random_vector(20, 92);
  MinresQlpOptions opt;
  opt.x0 = a.llt().solve(b);
  const SolveResult r = minres_qlp(make_operator(a), b, opt);
  EXPECT_TRUE(r.status == Status::solved_rtol || r.status == Status::solved_eps);
  EXPECT_EQ(r.stats.iterations, 0);
  EXPECT_EQ(r.stats.operator_applications, 1);
  EXPECT_EQ(r.x, opt.x0);
}

TEST(MinresQlp, WarmStartKeepsTheToleranceRelativeToB) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(40, 0.5, 8.0), 93);
  const Vector b = random_vector(40, 94);
  const Vector exact = a.llt().solve(b);
  MinresQlpOptions opt;
  opt.rtol = 1e-6;
  opt.x0 = exact + 1e-5 * random_vector(40, 95);  // ‖r0‖ ≈ 1e-4 ‖b‖
  const SolveResult warm = minres_qlp(make_operator(a), b, opt);
  EXPECT_EQ(warm.status, Status::solved_rtol);
  // Relative to ‖b‖, the warm start needs fewer iterations than a cold start, not more.
  opt.x0.resize(0);
  const SolveResult cold = minres_qlp(make_operator(a), b, opt);
  EXPECT_LT(warm.stats.iterations, cold.stats.iterations);
  EXPECT_LE(relres(a, warm.x, b, 8.0), 1e-6);
  EXPECT_EQ(warm.stats.operator_applications, warm.stats.iterations + 3);
}

TEST(MinresQlp, CallbackSeesEveryIterationAndCanStop) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(30, 1.0, 100.0), 101);
  MinresQlpOptions opt;
  std::vector<int> seen;
  opt.callback = [&](const IterationInfo& info) {
    seen.push_back(info.iteration);
    EXPECT_EQ(info.x.size(), 30);
    EXPECT_GT(info.anorm, 0);
    return info.iteration == 3;
  };
  const SolveResult r = minres_qlp(make_operator(a), random_vector(30, 102), opt);
  EXPECT_EQ(r.status, Status::user_stopped);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.stats.iterations, 3);
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 3}));
}

TEST(MinresQlp, HistoryHoldsOneResidualPerIterationPlusTheStart) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(30, 1.0, 50.0), 111);
  const Vector b = random_vector(30, 112);
  MinresQlpOptions opt;
  opt.record_history = true;
  const SolveResult r = minres_qlp(make_operator(a), b, opt);
  ASSERT_EQ(r.stats.residual_history.size(), static_cast<std::size_t>(r.stats.iterations) + 1);
  EXPECT_DOUBLE_EQ(r.stats.residual_history.front(), b.norm());
  EXPECT_DOUBLE_EQ(r.stats.residual_history.back(), r.stats.rnorm);
  for (std::size_t k = 1; k < r.stats.residual_history.size(); ++k)  // MINRES: monotone
    EXPECT_LE(r.stats.residual_history[k], r.stats.residual_history[k - 1] * (1 + 1e-12));
  // Also when the solver backs up (least-squares exit on diag(1, 2, 3, 0)).
  const Matrix s = Eigen::Vector4d(1, 2, 3, 0).asDiagonal();
  const SolveResult ls = minres_qlp(make_operator(s), Vector::Ones(4), opt);
  EXPECT_EQ(ls.stats.residual_history.size(), static_cast<std::size_t>(ls.stats.iterations) + 1);
}

TEST(MinresQlp, CountsEveryOperatorApplication) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(25, 1.0, 5.0), 121);
  const ProbeOperator probe(a);
  const SolveResult r = minres_qlp(probe, random_vector(25, 122));
  EXPECT_EQ(r.stats.operator_applications, probe.calls());
  EXPECT_EQ(r.stats.operator_applications, r.stats.iterations + 2);  // + r and A r at exit
  MinresQlpOptions opt;
  opt.verify_at_exit = false;
  const SolveResult quick = minres_qlp(make_operator(a), random_vector(25, 122), opt);
  EXPECT_EQ(quick.stats.operator_applications, quick.stats.iterations);
  EXPECT_EQ(quick.stats.true_residual_norm, -1);
}

TEST(MinresQlp, JacobiPreconditionerCutsIterationsOnABadlyScaledSystem) {
  const Vector scale = Eigen::pow(10.0, Vector::LinSpaced(40, 0.0, 4.0).array()).matrix();
  const Matrix core = symmetric_with_spectrum(Vector::LinSpaced(40, 1.0, 2.0), 131);
  const Matrix a = scale.asDiagonal() * core * scale.asDiagonal();
  const Vector b = random_vector(40, 132);
  const Vector inv_diag = a.diagonal().cwiseInverse();
  MinresQlpOptions opt;
  opt.rtol = 1e-12;
  opt.maxit = 2000;
  const SolveResult plain = minres_qlp(make_operator(a), b, opt);
  opt.preconditioner = [&](ConstVectorRef r, VectorRef z) { z = inv_diag.cwiseProduct(r); };
  const SolveResult pre = minres_qlp(make_operator(a), b, opt);
  EXPECT_TRUE(pre.ok()) << pre.message;
  EXPECT_LT(pre.stats.iterations, plain.stats.iterations);
  EXPECT_LE(relative_error(pre.x, a.llt().solve(b)), 1e-8);
}

TEST(MinresQlp, IndefinitePreconditionerIsABreakdown) {
  const Matrix a = Matrix::Identity(6, 6) * 2.0;
  MinresQlpOptions opt;
  opt.preconditioner = [](ConstVectorRef r, VectorRef z) { z = -r; };
  const SolveResult r = minres_qlp(make_operator(a), Vector::Ones(6), opt);
  EXPECT_EQ(r.status, Status::breakdown);
  EXPECT_NE(r.message.find("not positive definite"), std::string::npos);
}

// ---- workspace ----------------------------------------------------------------------------------

TEST(MinresQlp, WorkspaceReuseGivesIdenticalResultsAndTheSameStorage) {
  const Matrix a1 = symmetric_with_spectrum(Vector::LinSpaced(35, -2.0, 5.0), 141);
  const Matrix a2 = symmetric_with_spectrum(Vector::LinSpaced(35, 0.1, 9.0), 142);
  const Vector b1 = random_vector(35, 143), b2 = random_vector(35, 144);
  MinresQlpOptions opt;
  opt.record_history = true;
  const SolveResult fresh = minres_qlp(make_operator(a1), b1, opt);

  MinresQlpWorkspace ws;
  SolveResult result;
  const ProbeOperator first(a1), second(a2), third(a1);
  minres_qlp(first, b1, opt, ws, result);
  const double* x_data = result.x.data();
  minres_qlp(second, b2, opt, ws, result);
  minres_qlp(third, b1, opt, ws, result);
  EXPECT_EQ(result.x, fresh.x);
  EXPECT_EQ(result.status, fresh.status);
  EXPECT_EQ(result.stats.iterations, fresh.stats.iterations);
  EXPECT_EQ(result.stats.residual_history, fresh.stats.residual_history);
  EXPECT_EQ(result.x.data(), x_data);
  // Later solves only ever hand the operator the vectors the first one did.
  for (const double* p : third.addresses()) EXPECT_TRUE(first.addresses().count(p)) << p;
}

}  // namespace
