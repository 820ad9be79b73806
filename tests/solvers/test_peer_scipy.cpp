// SciPy's tests of minres and cg (scipy/sparse/linalg/_isolve/tests/test_iterative.py and
// test_minres.py), ported with their own problems (peer_problems.hpp; the RandomState ones are
// numpy's exact numbers) and their own assertions; each test names the SciPy test it comes from.
// SciPy's `info == 0` is ok() here, `info > 0` (no convergence) is !ok(). SciPy's minres runs as
// our minres_qlp, its cg as our cg; both take rtol like SciPy's (relative to ‖b‖; MINRES-QLP's
// test is the same relres test SciPy's minres uses).
#include "fisherkit/solvers/cg.hpp"
#include "fisherkit/solvers/minres_qlp.hpp"

#include "peer_problems.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing::peers;

namespace {

// Generators agree with numpy bit for bit: np.random.seed(1234); np.random.rand(4) and randn(4).
TEST(ScipyGenerators, NumpyLegacyRandomStateIsReproducedExactly) {
  NumpyLegacyRandom r(1234);
  EXPECT_EQ(r.rand(), 0.1915194503788923);
  EXPECT_EQ(r.rand(), 0.6221087710398319);
  EXPECT_EQ(r.rand(), 0.4377277390071145);
  EXPECT_EQ(r.rand(), 0.7853585837137692);
  NumpyLegacyRandom g(1234);
  EXPECT_EQ(g.randn(), 0.47143516373249306);
  EXPECT_EQ(g.randn(), -1.1909756947064645);
  EXPECT_EQ(g.randn(), 1.4327069684260973);
  EXPECT_EQ(g.randn(), -0.3126518960917129);
}

// ---- test_iterative.py: IterativeParams and the tests over its cases
// ------------------------------

enum class Solver { minres, cg };

struct IterativeCase {
  std::string name;
  Matrix a;
  Vector b;
};

// The real double-precision cases of IterativeParams with the solvers SciPy runs on each (minres
// and cg are sym_solvers; cg, the only posdef solver, skips the indefinite cases). SciPy skips
// minres on poisson2d ("minres fails for 2-d poisson problem"), and so does the port: minres stops
// on the relres test ‖r‖ ≤ rtol (‖A‖ ‖x‖ + ‖b‖), ours too, which is looser than the test's
// ‖r‖ < rtol ‖b‖ when ‖A‖ ‖x‖ ≫ ‖b‖.
std::vector<std::pair<IterativeCase, Solver>> iterative_cases() {
  std::vector<std::pair<IterativeCase, Solver>> out;
  const auto add = [&](const std::string& name, Matrix a, std::vector<Solver> solvers,
                       Vector b = Vector()) {
    if (b.size() == 0) b = arange(a.rows());  // Case: b = arange(A.shape[0])
    for (Solver s : solvers) out.push_back({IterativeCase{name, a, b}, s});
  };
  add("poisson1d", Matrix(poisson1d()), {Solver::minres, Solver::cg});
  add("neg_poisson1d", Matrix(-poisson1d()), {Solver::minres});
  add("poisson2d", Matrix(poisson2d()), {Solver::cg});
  add("rand_diag", rand_diag(), {Solver::minres});
  add("rand_sym", rand_sym(), {Solver::minres});
  add("rand_sym_pd", rand_sym_pd(), {Solver::minres, Solver::cg});
  Vector e5 = Vector::Zero(11);
  e5[5] = 1;
  add("sym_nonpd", sym_nonpd(), {Solver::minres}, e5);
  return out;
}

struct SolverRun {
  SolveResult result;
  int callbacks = 0;
};

SolverRun solve(Solver s, const Matrix& a, const Vector& b, double rtol,
                std::optional<int> maxit = {}, const Preconditioner& m = {},
                const Vector& x0 = Vector(), bool matrix_free = false, bool verify_at_exit = true) {
  SolverRun run;
  const auto count = [&run](const IterationInfo&) {
    ++run.callbacks;
    return false;
  };
  const auto dense = make_operator(a);
  const auto free_op =
      make_operator(a.rows(), [&a](ConstVectorRef x, VectorRef y) { y.noalias() = a * x; });
  if (s == Solver::minres) {
    MinresQlpOptions opt;
    opt.rtol = rtol;
    opt.maxit = maxit;
    opt.preconditioner = m;
    opt.x0 = x0;
    opt.callback = count;
    opt.verify_at_exit = verify_at_exit;
    run.result = matrix_free ? minres_qlp(free_op, b, opt) : minres_qlp(dense, b, opt);
  } else {
    CgOptions opt;
    opt.rtol = rtol;
    opt.maxit = maxit;
    opt.preconditioner = m;
    opt.x0 = x0;
    opt.callback = count;
    opt.verify_at_exit = verify_at_exit;
    run.result = matrix_free ? cg(free_op, b, opt) : cg(dense, b, opt);
  }
  return run;
}

// _assert_success: ‖A x − b‖ < atol + rtol ‖b‖ (atol = 0).
void assert_success(const Matrix& a, const Vector& x, const Vector& b, double rtol) {
  EXPECT_LT((a * x - b).norm(), rtol * b.norm());
}

class ScipyIterative : public ::testing::TestWithParam<std::pair<IterativeCase, Solver>> {
 protected:
  const IterativeCase& c() const { return GetParam().first; }
  Solver solver() const { return GetParam().second; }
};

TEST_P(ScipyIterative, MaxIterOneStopsAfterOneIterationUnconverged) {  // test_maxiter
  const SolverRun run = solve(solver(), c().a, c().b, 1e-12, 1);
  EXPECT_EQ(run.callbacks, 1);    // assert len(residuals) == 1
  EXPECT_FALSE(run.result.ok());  // assert info == 1
  EXPECT_EQ(run.result.status, Status::max_iterations);
}

TEST_P(ScipyIterative, Convergence) {  // test_convergence, rtol = 1e-8, x0 = 0
  const SolverRun run = solve(solver(), c().a, c().b, 1e-8, {}, {}, Vector::Zero(c().a.rows()));
  EXPECT_TRUE(run.result.ok()) << run.result.message;  // assert info == 0
  assert_success(c().a, run.result.x, c().b, 1e-8);
}

// test_precond_dummy: the identity preconditioner, then A as a LinearOperator (matrix-free here).
TEST_P(ScipyIterative, PrecondDummy) {
  const Preconditioner identity = [](ConstVectorRef r, VectorRef z) { z = r; };
  SolverRun run = solve(solver(), c().a, c().b, 1e-8, {}, identity, Vector::Zero(c().a.rows()));
  EXPECT_TRUE(run.result.ok()) << run.result.message;
  assert_success(c().a, run.result.x, c().b, 1e-8);
  run = solve(solver(), c().a, c().b, 1e-8, {}, {}, Vector::Zero(c().a.rows()), true);
  EXPECT_TRUE(run.result.ok()) << run.result.message;
  assert_success(c().a, run.result.x, c().b, 1e-8);
}

// test_precond_inverse (poisson1d and poisson2d): M = A⁻¹ makes the solve "nearly instant",
// `assert matvec_count[0] <= 3`, the products of x0 = 0 and of the iterations. SciPy computes no
// residual at exit, so the direct check at exit (verify_at_exit) is off here.
class ScipyPoissonIterative : public ScipyIterative {};

TEST_P(ScipyPoissonIterative, PrecondInverseIsNearlyInstant) {
  const Eigen::LDLT<Matrix> inverse(c().a);
  const Preconditioner m = [&inverse](ConstVectorRef r, VectorRef z) { z = inverse.solve(r); };
  const SolverRun run =
      solve(solver(), c().a, c().b, 1e-8, {}, m, Vector::Zero(c().a.rows()), false, false);
  EXPECT_TRUE(run.result.ok()) << run.result.message;
  assert_success(c().a, run.result.x, c().b, 1e-8);
  EXPECT_LE(run.result.stats.operator_applications, 3);
}

TEST_P(ScipyIterative, X0EqualsMb) {  // test_x0_equals_Mb: x0 = 'Mb' = b (no preconditioner)
  const SolverRun run = solve(solver(), c().a, c().b, 1e-8, {}, {}, c().b);
  EXPECT_TRUE(run.result.ok()) << run.result.message;
  assert_success(c().a, run.result.x, c().b, 1e-8);
}

std::string iterative_case_name(
    const ::testing::TestParamInfo<std::pair<IterativeCase, Solver>>& info) {
  return info.param.first.name + (info.param.second == Solver::minres ? "_minres" : "_cg");
}

std::vector<std::pair<IterativeCase, Solver>> poisson_cases() {
  std::vector<std::pair<IterativeCase, Solver>> out;
  for (auto& c : iterative_cases())
    if (c.first.name == "poisson1d" || c.first.name == "poisson2d") out.push_back(c);
  return out;
}

INSTANTIATE_TEST_SUITE_P(IterativeParams, ScipyIterative, ::testing::ValuesIn(iterative_cases()),
                         iterative_case_name);
// SciPy runs test_precond_inverse on its Poisson cases only.
INSTANTIATE_TEST_SUITE_P(IterativeParams, ScipyPoissonIterative,
                         ::testing::ValuesIn(poisson_cases()), iterative_case_name);

class ScipySolver : public ::testing::TestWithParam<Solver> {};

// test_zero_rhs: A = rand(10, 10) Aᵀ + 10 I (default_rng: other numbers), b = 0, rtol over
// logspace(−10, 2, 7): x == 0 (atol 1e-15), and with x0 = ones still info == 0 and x ≈ 0 to rtol.
TEST_P(ScipySolver, ZeroRhs) {
  const Matrix r = uniform_matrix(10, 10, 1684414984100503ULL);
  Matrix a = r * r.transpose();
  a.diagonal().array() += 10;
  const Vector b = Vector::Zero(10);
  for (int e = -10; e <= 2; e += 2) {
    const double rtol = std::pow(10.0, e);
    SolverRun run = solve(GetParam(), a, b, rtol);
    EXPECT_TRUE(run.result.ok());
    EXPECT_LE(run.result.x.cwiseAbs().maxCoeff(), 1e-15);
    run = solve(GetParam(), a, b, rtol, {}, {}, Vector::Ones(10));
    EXPECT_TRUE(run.result.ok());
    EXPECT_LE(run.result.x.cwiseAbs().maxCoeff(), rtol);
  }
}

// test_x0_working: A = rand(10, 10) Aᵀ, b and x0 rand (default_rng: other numbers); rtol 1e-6:
// success to 1e-6 from zero, to 1e-5 from x0.
TEST_P(ScipySolver, X0Working) {
  const Matrix r = uniform_matrix(10, 10, 1685363802304750ULL);
  const Matrix a = r * r.transpose();
  const Vector b = uniform_matrix(10, 1, 1).col(0), x0 = uniform_matrix(10, 1, 2).col(0);
  SolverRun run = solve(GetParam(), a, b, 1e-6);
  EXPECT_TRUE(run.result.ok()) << run.result.message;
  assert_success(a, run.result.x, b, 1e-6);
  run = solve(GetParam(), a, b, 1e-6, {}, {}, x0);
  EXPECT_TRUE(run.result.ok()) << run.result.message;
  assert_success(a, run.result.x, b, 1e-5);
}

// test_x0_solves_problem_exactly (gh-19948): I₂ x = [−1, −1] from x0 = rhs returns rhs, info 0.
TEST_P(ScipySolver, X0SolvesProblemExactly) {
  const Matrix a = Matrix::Identity(2, 2);
  const Vector rhs = Vector::Constant(2, -1.0);
  const SolverRun run = solve(GetParam(), a, rhs, 1e-5, {}, {}, rhs);
  EXPECT_TRUE(run.result.ok());
  EXPECT_LE((run.result.x - rhs).norm(), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Solvers, ScipySolver, ::testing::Values(Solver::minres, Solver::cg),
                         [](const auto& info) {
                           return std::string(info.param == Solver::minres ? "minres" : "cg");
                         });

// ---- test_minres.py -----------------------------------------------------------------------------

// test_singular: the sample problem with its first row zeroed and b[0] = 0 (A is then no longer
// symmetric, as in SciPy): `assert_equal(info, 0); assert norm(A @ xp - b) <= 1e-5 * norm(b)`.
// The symmetric variant (first row and column zeroed) is run as well.
TEST(ScipyMinres, Singular) {
  auto [a, b] = minres_sample_problem();
  a.row(0).setZero();
  b[0] = 0;
  SolveResult r = minres_qlp(make_operator(a), b);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_LE((a * r.x - b).norm(), 1e-5 * b.norm());
  a.col(0).setZero();
  r = minres_qlp(make_operator(a), b);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_LE((a * r.x - b).norm(), 1e-5 * b.norm());
}

// test_x0_is_used_by: with x0 = RandomState(12345).rand(10) the first iterate differs from the
// one without.
TEST(ScipyMinres, X0IsUsed) {
  const auto [a, b] = minres_sample_problem();
  NumpyLegacyRandom rng(12345);
  MinresQlpOptions opt;
  std::vector<Vector> trace;
  opt.callback = [&](const IterationInfo& info) {
    trace.push_back(info.x);
    return false;
  };
  opt.x0 = rng.rand_vector(10);
  minres_qlp(make_operator(a), b, opt);
  const Vector first_with_x0 = trace.at(0);
  trace.clear();
  opt.x0.resize(0);
  minres_qlp(make_operator(a), b, opt);
  EXPECT_NE(first_with_x0, trace.at(0));
}

// test_shift: SciPy solves (A − shift I) x = b; our shift is the damping d ≥ 0 of (A + dI), so
// the port compares damping 0.5 with the explicitly shifted A + 0.5 I: info 0 and
// assert_allclose(x1, x2, rtol=1e-5).
TEST(ScipyMinres, Shift) {
  const auto [a, b] = minres_sample_problem();
  MinresQlpOptions opt;
  opt.damping = 0.5;
  const SolveResult r1 = minres_qlp(make_operator(a), b, opt);
  const Matrix shifted = a + 0.5 * Matrix::Identity(10, 10);
  const SolveResult r2 = minres_qlp(make_operator(shifted), b);
  EXPECT_TRUE(r1.ok()) << r1.message;
  EXPECT_TRUE(((r1.x - r2.x).array().abs() <= 1e-5 * r2.x.array().abs()).all());
}

// test_minres_non_default_x0: RandomState(1234): a = randn(5, 5) aᵀ, b = randn(5), c = randn(5);
// minres(a, b, x0=c, rtol=1e-6): ‖a x − b‖ ≤ rtol ‖b‖.
TEST(ScipyMinres, NonDefaultX0) {
  NumpyLegacyRandom rng(1234);
  Matrix a = rng.randn(5, 5);
  a = (a * a.transpose()).eval();
  const Vector b = rng.randn_vector(5), c = rng.randn_vector(5);
  MinresQlpOptions opt;
  opt.rtol = 1e-6;
  opt.x0 = c;
  const SolveResult r = minres_qlp(make_operator(a), b, opt);
  EXPECT_LE((a * r.x - b).norm(), 1e-6 * b.norm()) << r.message;
}

// test_minres_precond_non_default_x0: RandomState(12345), as above plus M = m mᵀ (m = randn(5, 5));
// SciPy's M approximates A⁻¹ and is applied as z = M r, as our preconditioner is.
TEST(ScipyMinres, PreconditionedNonDefaultX0) {
  NumpyLegacyRandom rng(12345);
  Matrix a = rng.randn(5, 5);
  a = (a * a.transpose()).eval();
  const Vector b = rng.randn_vector(5), c = rng.randn_vector(5);
  Matrix m = rng.randn(5, 5);
  m = (m * m.transpose()).eval();
  MinresQlpOptions opt;
  opt.rtol = 1e-6;
  opt.x0 = c;
  opt.preconditioner = [&m](ConstVectorRef r, VectorRef z) { z.noalias() = m * r; };
  const SolveResult r = minres_qlp(make_operator(a), b, opt);
  EXPECT_LE((a * r.x - b).norm(), 1e-6 * b.norm()) << r.message;
}

// test_minres_precond_exact_x0: a = I₁₀, b = x0 = ones, M = m mᵀ (RandomState(1234), m =
// randn(10, 10)): ‖a x − b‖ ≤ rtol ‖b‖.
TEST(ScipyMinres, PreconditionedExactX0) {
  NumpyLegacyRandom rng(1234);
  const Matrix a = Matrix::Identity(10, 10);
  const Vector b = Vector::Ones(10);
  Matrix m = rng.randn(10, 10);
  m = (m * m.transpose()).eval();
  MinresQlpOptions opt;
  opt.rtol = 1e-6;
  opt.x0 = b;
  opt.preconditioner = [&m](ConstVectorRef r, VectorRef z) { z.noalias() = m * r; };
  const SolveResult r = minres_qlp(make_operator(a), b, opt);
  EXPECT_LE((a * r.x - b).norm(), 1e-6 * b.norm()) << r.message;
}

// Not ported: test_asymmetric_fail and test_asymmetric_preconditioner_fail (check=True; our
// solvers do not test symmetry), test_atol (we have no atol), the complex and float32 variants.

}  // namespace
