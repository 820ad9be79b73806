// Krylov.jl's (v0.10.8) tests of minres_qlp and cg, ported with their own problems (generated in
// peer_problems.hpp from test/test_utils.jl) and their own assertions; each test names the
// Krylov.jl file and test set it comes from. Krylov.jl's `stats.solved` is our solved_rtol /
// solved_eps, `stats.inconsistent` a least-squares status, and its tolerances (atol = rtol = √eps)
// are replaced by our defaults unless the test sets its own.
#include "fisherkit/solvers/cg.hpp"
#include "fisherkit/solvers/minres_qlp.hpp"

#include "krylov_test_problems.hpp"
#include "peer_problems.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;
using namespace fisherkit::solvers::testing::peers;

namespace {

bool solved(const SolveResult& r) {
  return r.status == Status::solved_rtol || r.status == Status::solved_eps;
}
bool inconsistent(const SolveResult& r) {
  return r.status == Status::least_squares_rtol || r.status == Status::least_squares_eps;
}

constexpr double kMinresQlpTol = 1e-6;  // test_minres_qlp.jl: minres_qlp_tol
constexpr double kCgTol = 1e-6;         // test_cg.jl: cg_tol

// test_minres_qlp.jl: `resid = norm(r) / norm(b); @test(resid ≤ minres_qlp_tol * norm(A) *
// norm(x));
// @test(stats.solved)` (norm(A) is Julia's Frobenius norm).
template <class MatrixType>
void expect_minres_qlp_solves(const MatrixType& a, const Vector& b,
                              const MinresQlpOptions& opt = {}, double shift = 0) {
  const SolveResult r = minres_qlp(make_operator(a), b, opt);
  const Vector res = b - a * r.x - shift * r.x;
  EXPECT_LE(res.norm() / b.norm(), kMinresQlpTol * frobenius_norm(a) * r.x.norm()) << r.message;
  EXPECT_TRUE(solved(r)) << to_string(r.status) << ": " << r.message;
}

// ---- test/test_minres_qlp.jl
// ---------------------------------------------------------------------

TEST(KrylovJlMinresQlp, CubicSplineMatrix) {  // "Cubic spline matrix." (symmetric_definite)
  const System s = symmetric_definite();
  expect_minres_qlp_solves(s.a, s.b);
}

TEST(KrylovJlMinresQlp, SymmetricIndefinite) {  // "Symmetric indefinite variant."
  const System s = symmetric_indefinite();
  expect_minres_qlp_solves(s.a, s.b);
}

TEST(KrylovJlMinresQlp, SparseLaplacian) {  // "Sparse Laplacian." (get_div_grad(16, 16, 16))
  const System s = sparse_laplacian();
  ASSERT_EQ(s.a.rows(), 4096);
  expect_minres_qlp_solves(s.a, s.b);
}

TEST(KrylovJlMinresQlp, AlmostSingular) {  // "Symmetric indefinite variant, almost singular."
  const System s = almost_singular();
  expect_minres_qlp_solves(s.a, s.b);
}

TEST(KrylovJlMinresQlp, ZeroRightHandSide) {  // "Test b == 0" (zero_rhs: A = rand(10, 10))
  const Matrix a = uniform_matrix(10, 10, 17);
  const SolveResult r = minres_qlp(make_operator(a), Vector::Zero(10));
  EXPECT_EQ(r.x.norm(), 0.0);
  EXPECT_EQ(r.status, Status::zero_rhs);  // "x is a zero-residual solution"
}

// "Singular inconsistent system": `Aresid = norm(A*r) / norm(A*b); @test(Aresid ≤ minres_qlp_tol);
// @test stats.inconsistent`. square_inconsistent is the issue-10 counterexample (it used to stop
// on xnorm_limit after one iteration).
TEST(KrylovJlMinresQlp, SingularInconsistentSystem) {
  const System s = square_inconsistent();
  const SolveResult r = minres_qlp(make_operator(s.a), s.b);
  const Vector res = s.b - s.a * r.x;
  EXPECT_LE((s.a * res).norm() / (s.a * s.b).norm(), kMinresQlpTol) << r.message;
  EXPECT_TRUE(inconsistent(r)) << to_string(r.status) << ": " << r.message;
}

TEST(KrylovJlMinresQlp, SymmetricInconsistentSystem) {  // "Symmetric inconsistent system"
  const System s = symmetric_inconsistent();
  const SolveResult r = minres_qlp(make_operator(s.a), s.b);
  const Vector res = s.b - s.a * r.x;
  EXPECT_LE((s.a * res).norm() / (s.a * s.b).norm(), kMinresQlpTol) << r.message;
  EXPECT_TRUE(inconsistent(r)) << to_string(r.status) << ": " << r.message;
  // Beyond the peer's checks: x is the minimum-length solution.
  const Matrix dense(s.a);
  EXPECT_LE(relative_error(r.x, pseudoinverse_solve(dense, s.b)), 1e-10);
}

TEST(KrylovJlMinresQlp, ShiftedSystem) {  // "Shifted system", λ = 2: (A + λI) x = b
  const System s = symmetric_indefinite();
  MinresQlpOptions opt;
  opt.damping = 2.0;
  expect_minres_qlp_solves(s.a, s.b, opt, 2.0);
}

// "Test with Jacobi (or diagonal) preconditioner": `resid = sqrt(real(dot(r, M * r))) / norm(b);
// @test(resid ≤ minres_qlp_tol * norm(A) * norm(x))` with M = M⁻¹ = I / n.
TEST(KrylovJlMinresQlp, JacobiPreconditioner) {
  const PreconditionedSystem s = square_preconditioned();
  MinresQlpOptions opt;
  const double c = s.minv_scale;
  opt.preconditioner = [c](ConstVectorRef r, VectorRef z) { z = c * r; };
  const SolveResult r = minres_qlp(make_operator(s.a), s.b, opt);
  const Vector res = s.b - s.a * r.x;
  EXPECT_LE(std::sqrt(res.dot(c * res)) / s.b.norm(), kMinresQlpTol * s.a.norm() * r.x.norm());
  EXPECT_TRUE(solved(r)) << r.message;
}

// "test callback function": atol = rtol = Artol = 0 and a callback that stops once
// ‖A x − b‖ ≤ 1 (TestCallbackN2, tol = 1.0): "user-requested exit" and the callback holds at exit.
TEST(KrylovJlMinresQlp, CallbackStopsTheSolve) {
  const System s = sparse_laplacian();
  MinresQlpOptions opt;
  opt.rtol = 0;
  const auto cb_n2 = [&](const Vector& x) { return (s.a * x - s.b).norm() <= 1.0; };
  opt.callback = [&](const IterationInfo& info) { return cb_n2(info.x); };
  const SolveResult r = minres_qlp(make_operator(s.a), s.b, opt);
  EXPECT_EQ(r.status, Status::user_stopped);
  EXPECT_TRUE(cb_n2(r.x));
}

// "Test: Ensure stats are reset when reusing workspace": a solve on an indefinite diagonal matrix,
// then the same workspace on a positive definite one. (The peer runs both with linesearch, which we
// do not have; what carries over is that nothing of the first solve leaks into the second.)
TEST(KrylovJlMinresQlp, WorkspaceReuseResetsTheStatistics) {
  const Matrix a1 = Eigen::Vector4d(10, 8, 5, -1).asDiagonal();
  const Matrix a2 = Eigen::Vector4d(10, 8, 5, 1).asDiagonal();
  MinresQlpWorkspace ws;
  SolveResult result;
  minres_qlp(make_operator(a1), (Vector(4) << 1, 1, 1, 0.1).finished(), {}, ws, result);
  minres_qlp(make_operator(a2), Vector::Ones(4), {}, ws, result);
  const SolveResult fresh = minres_qlp(make_operator(a2), Vector::Ones(4));
  EXPECT_TRUE(solved(result)) << result.message;
  EXPECT_EQ(result.x, fresh.x);
  EXPECT_EQ(result.stats.iterations, fresh.stats.iterations);
  EXPECT_EQ(result.stats.operator_applications, fresh.stats.operator_applications);
}

// ---- test/test_cg.jl
// ------------------------------------------------------------------------------

template <class MatrixType>
void expect_cg_solves(const MatrixType& a, const Vector& b, const CgOptions& opt = {}) {
  const SolveResult r = cg(make_operator(a), b, opt);
  EXPECT_LE((b - a * r.x).norm() / b.norm(), kCgTol) << r.message;  // resid ≤ cg_tol
  EXPECT_TRUE(solved(r)) << to_string(r.status) << ": " << r.message;
}

TEST(KrylovJlCg, CubicSplineMatrixInTenIterations) {  // "Cubic spline matrix.", itmax = 10
  const System s = symmetric_definite();
  CgOptions opt;
  opt.maxit = 10;
  expect_cg_solves(s.a, s.b, opt);
}

TEST(KrylovJlCg, SparseLaplacian) {  // "Sparse Laplacian."
  const System s = sparse_laplacian();
  expect_cg_solves(s.a, s.b);
}

TEST(KrylovJlCg, ZeroRightHandSide) {  // "Test b == 0"
  const Matrix a = uniform_matrix(10, 10, 18);
  const SolveResult r = cg(make_operator(a), Vector::Zero(10));
  EXPECT_EQ(r.x.norm(), 0.0);
  EXPECT_EQ(r.status, Status::zero_rhs);
}

// "Test with Jacobi (or diagonal) preconditioner": resid = √(rᵀMr) / √(bᵀMb) ≤ cg_tol.
TEST(KrylovJlCg, JacobiPreconditioner) {
  const PreconditionedSystem s = square_preconditioned();
  CgOptions opt;
  const double c = s.minv_scale;
  opt.preconditioner = [c](ConstVectorRef r, VectorRef z) { z = c * r; };
  const SolveResult r = cg(make_operator(s.a), s.b, opt);
  const Vector res = s.b - s.a * r.x;
  EXPECT_LE(std::sqrt(res.dot(c * res)) / std::sqrt(s.b.dot(c * s.b)), kCgTol);
  EXPECT_TRUE(solved(r)) << r.message;
}

// "Test line search with A indefinite; in this example, CG should stop at the first iteration"
// (symmetric_indefinite with shift 10, negative definite): Krylov.jl's linesearch returns the
// nonpositive-curvature direction after 0 iterations; our CG stops with nonpositive_curvature
// there too, and never calls it converged.
TEST(KrylovJlCg, NegativeDefiniteStopsAtTheFirstIterationOnNonpositiveCurvature) {
  const System s = symmetric_indefinite(10, 10.0);
  const SolveResult r = cg(make_operator(s.a), s.b);
  EXPECT_EQ(r.status, Status::nonpositive_curvature);
  EXPECT_EQ(r.stats.iterations, 0);
  EXPECT_FALSE(r.ok());
}

TEST(KrylovJlCg, SingularConsistentSystem) {  // "Test singular and consistent system"
  const System s = singular_consistent();
  const SolveResult r = cg(make_operator(s.a), s.b);
  EXPECT_LE((s.b - s.a * r.x).norm() / s.b.norm(), kCgTol);
  EXPECT_FALSE(inconsistent(r));  // @test !stats.inconsistent
  EXPECT_TRUE(r.ok()) << r.message;
}

// "Test inconsistent system": @test stats.inconsistent — CG has no least-squares answer; ours
// never reports a solution there.
TEST(KrylovJlCg, InconsistentSystemIsNeverASolution) {
  const System s = square_inconsistent();
  const SolveResult r = cg(make_operator(s.a), s.b);
  EXPECT_FALSE(r.ok()) << to_string(r.status) << ": " << r.message;
}

// "Poisson equation in cartesian coordinates." Krylov.jl's matrix is negative definite, which its
// CG accepts (pᵀAp < 0 is only checked with linesearch); ours stops on nonpositive curvature by
// contract, so the peer's assertion is run on −A x = −b, and A itself must not be "converged".
TEST(KrylovJlCg, CartesianPoisson) {
  const System s = cartesian_poisson();
  const SparseMatrix neg = -s.a;
  expect_cg_solves(neg, Vector(-s.b));
  EXPECT_EQ(cg(make_operator(s.a), s.b).status, Status::nonpositive_curvature);
}

// "test callback function", TestCallbackN2 with tol = 0.1. b is an eigenvector of this A, so CG
// meets any tolerance after one iteration; Krylov.jl then reports the callback's exit (its status
// order puts it last), ours the convergence, so the port sets rtol = 0 to leave the stop to the
// callback, as Krylov.jl's own minres_qlp callback test does.
TEST(KrylovJlCg, CallbackStopsTheSolve) {
  const System s = cartesian_poisson();
  const SparseMatrix a = -s.a;
  const Vector b = -s.b;
  const auto cb_n2 = [&](const Vector& x) { return (a * x - b).norm() <= 0.1; };
  CgOptions opt;
  opt.rtol = 0;
  opt.callback = [&](const IterationInfo& info) { return cb_n2(info.x); };
  const SolveResult r = cg(make_operator(a), b, opt);
  EXPECT_EQ(r.status, Status::user_stopped);
  EXPECT_TRUE(cb_n2(r.x));
}

// ---- test/test_warm_start.jl --------------------------------------------------------------------
// warm_start(8): A = get_div_grad(8, 8, 8), b = A ones, x0 = 1.2 ones, tol = 1e-6:
// resid = norm(b − A x) / norm(b) ≤ tol, through the one-shot call and a reused workspace; then the
// workspace on J = 5 I, d = −10 ones with the exact start z0 = −2 ones.

TEST(KrylovJlWarmStart, MinresQlp) {
  const System s = warm_start();
  const Eigen::Index n = s.a.rows();
  MinresQlpOptions opt;
  opt.x0 = Vector::Constant(n, 1.2);
  const SolveResult r = minres_qlp(make_operator(s.a), s.b, opt);
  EXPECT_LE((s.b - s.a * r.x).norm() / s.b.norm(), 1e-6) << r.message;
  MinresQlpWorkspace ws;
  SolveResult reused;
  minres_qlp(make_operator(s.a), s.b, opt, ws, reused);
  EXPECT_LE((s.b - s.a * reused.x).norm() / s.b.norm(), 1e-6);
  const Matrix j = 5.0 * Matrix::Identity(n, n);
  const Vector d = Vector::Constant(n, -10.0);
  opt.x0 = Vector::Constant(n, -2.0);
  minres_qlp(make_operator(j), d, opt, ws, reused);
  EXPECT_LE((d - j * reused.x).norm() / d.norm(), 1e-6);
}

TEST(KrylovJlWarmStart, Cg) {
  const System s = warm_start();
  const Eigen::Index n = s.a.rows();
  CgOptions opt;
  opt.x0 = Vector::Constant(n, 1.2);
  const SolveResult r = cg(make_operator(s.a), s.b, opt);
  EXPECT_LE((s.b - s.a * r.x).norm() / s.b.norm(), 1e-6) << r.message;
  CgWorkspace ws;
  SolveResult reused;
  cg(make_operator(s.a), s.b, opt, ws, reused);
  EXPECT_LE((s.b - s.a * reused.x).norm() / s.b.norm(), 1e-6);
  const Matrix j = 5.0 * Matrix::Identity(n, n);
  const Vector d = Vector::Constant(n, -10.0);
  opt.x0 = Vector::Constant(n, -2.0);
  cg(make_operator(j), d, opt, ws, reused);
  EXPECT_LE((d - j * reused.x).norm() / d.norm(), 1e-6);
}

// ---- rectangular systems as normal equations
// ------------------------------------------------------ test_utils.jl's under/over/square
// consistent and inconsistent systems, solved by MINRES-QLP on AᵀA x = Aᵀb (always consistent, PSD
// and singular here: A has rank 1 or 2) and, for the underdetermined ones, on AAᵀ y = b with x = Aᵀ
// y (inconsistent when Ax = b is). Assertions: test_lsqr.jl's `resid = norm(A' * r) / norm(b);
// @test(resid ≤ lsqr_tol)` (1e-4) and test_cgne.jl's check_min_norm, `norm(xI − xmin) ≤ cond(A) *
// cgne_tol * xmin_norm` — cond(A) is infinite for these rank-deficient A, so the bound used here is
// the finite 1e-6 ‖xmin‖.

struct NormalCase {
  const char* name;
  Rectangular (*make)();
};

class KrylovJlNormalEquations : public ::testing::TestWithParam<NormalCase> {};

Vector minimum_norm_solution(const Matrix& a, const Vector& b) {
  return a.completeOrthogonalDecomposition().pseudoInverse() * b;
}

TEST_P(KrylovJlNormalEquations, FirstKindGivesTheMinimumNormLeastSquaresSolution) {
  const Rectangular s = GetParam().make();
  const Matrix ata = s.a.transpose() * s.a;
  const Vector atb = s.a.transpose() * s.b;
  const SolveResult r = minres_qlp(make_operator(ata), atb);
  EXPECT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  const Vector res = s.b - s.a * r.x;
  EXPECT_LE((s.a.transpose() * res).norm() / s.b.norm(), 1e-4);  // test_lsqr.jl
  const Vector xmin = minimum_norm_solution(s.a, s.b);           // check_min_norm
  EXPECT_LE((r.x - xmin).norm(), 1e-6 * xmin.norm());
}

// A y = b of the second kind, x = Aᵀ y: for underdetermined A only, as in Krylov.jl.
class KrylovJlUnderdetermined : public KrylovJlNormalEquations {};

TEST_P(KrylovJlUnderdetermined, SecondKindGivesTheMinimumNormSolution) {
  const Rectangular s = GetParam().make();
  ASSERT_LT(s.a.rows(), s.a.cols());
  const Matrix aat = s.a * s.a.transpose();
  const SolveResult r = minres_qlp(make_operator(aat), s.b);
  EXPECT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  const Vector x = s.a.transpose() * r.x;
  const Vector res = s.b - s.a * x;
  EXPECT_LE((s.a.transpose() * res).norm() / s.b.norm(), 1e-4);
  const Vector xmin = minimum_norm_solution(s.a, s.b);
  EXPECT_LE((x - xmin).norm(), 1e-6 * xmin.norm());
}

const NormalCase kUnderConsistent{"under_consistent", [] { return ratio_consistent(10, 25); }};
const NormalCase kUnderInconsistent{"under_inconsistent", [] { return ones_inconsistent(10, 25); }};

INSTANTIATE_TEST_SUITE_P(
    TestUtils, KrylovJlNormalEquations,
    ::testing::Values(kUnderConsistent, kUnderInconsistent,
                      NormalCase{"square_consistent", [] { return ratio_consistent(10, 10); }},
                      NormalCase{"over_consistent", [] { return ratio_consistent(25, 10); }},
                      NormalCase{"over_inconsistent", [] { return ones_inconsistent(25, 10); }}),
    [](const auto& info) { return std::string(info.param.name); });
INSTANTIATE_TEST_SUITE_P(TestUtils, KrylovJlUnderdetermined,
                         ::testing::Values(kUnderConsistent, kUnderInconsistent),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
