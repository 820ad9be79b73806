// The solver grid (the pattern of Ceres' dense_linear_solver_test.cc): every solver on every golden
// case of ../shared/golden/solvers with the outcome its manifest lists, and every exact method on
// Fisher-like systems (1/m) JᵀJ + d I over a damping grid, agreeing to 1e-10 relative.
// Tolerances come from manifest.json (the few numbers needed are read with a tiny scanner); the
// expected outcome per case is written here as the specification.
#include "fisherkit/solvers/cg.hpp"
#include "fisherkit/solvers/cholmod_cholesky.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"
#include "fisherkit/solvers/gauss_jordan.hpp"
#include "fisherkit/solvers/lanczos.hpp"
#include "fisherkit/solvers/lapack_inverse.hpp"
#include "fisherkit/solvers/matrix_market.hpp"
#include "fisherkit/solvers/minres_qlp.hpp"
#include "fisherkit/solvers/power_iteration.hpp"
#include "fisherkit/solvers/symmetric_eigen.hpp"
#include "fisherkit/solvers/woodbury.hpp"

#include "exact_problems.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

// ---- manifest.json: the numbers of one case ------------------------------------------------

std::string manifest_text() {
  std::ifstream in(kGoldenSolvers + "manifest.json");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The text of the case object with this id: from its "id" to the next case's "id".
std::string case_text(const std::string& id) {
  static const std::string text = manifest_text();
  const auto start = text.find("\"id\": \"" + id + "\"");
  if (start == std::string::npos) return "";
  const auto end = text.find("\"id\": \"", start + 1);
  return text.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

// The first number after "key": in the case's text (the "checks" and top-level fields).
std::optional<double> number(const std::string& text, const std::string& key) {
  const auto at = text.find("\"" + key + "\":");
  if (at == std::string::npos) return std::nullopt;
  const char* begin = text.c_str() + at + key.size() + 3;
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin) return std::nullopt;
  return v;
}

// ---- the solvers, run the same way on a matrix ---------------------------------------------

enum class Solver { minres_qlp, cg, dense_cholesky, gauss_jordan, lapack_inverse, cholmod, eigen };
const Solver kAllSolvers[] = {
    Solver::minres_qlp,     Solver::cg,      Solver::dense_cholesky, Solver::gauss_jordan,
    Solver::lapack_inverse, Solver::cholmod, Solver::eigen};

std::string name(Solver s) {
  switch (s) {
    case Solver::minres_qlp: return "MinresQlp";
    case Solver::cg: return "Cg";
    case Solver::dense_cholesky: return "DenseCholesky";
    case Solver::gauss_jordan: return "GaussJordan";
    case Solver::lapack_inverse: return "LapackInverse";
    case Solver::cholmod: return "Cholmod";
    case Solver::eigen: return "Eigen";
  }
  return "";
}

bool krylov(Solver s) {
  return s == Solver::minres_qlp || s == Solver::cg;
}

SolveResult run(Solver s, const Matrix& a, const Vector& b, double damping, double rtol,
                int maxit) {
  switch (s) {
    case Solver::minres_qlp: {
      MinresQlpOptions o;
      o.damping = damping;
      o.rtol = rtol;
      o.maxit = maxit;
      return minres_qlp(make_operator(a), b, o);
    }
    case Solver::cg: {
      CgOptions o;
      o.damping = damping;
      o.rtol = rtol;
      o.maxit = maxit;
      return cg(make_operator(a), b, o);
    }
    case Solver::dense_cholesky: return dense_cholesky(a, b, damping);
    case Solver::gauss_jordan: return gauss_jordan_solve(a, b, damping);
    case Solver::lapack_inverse: return lapack_inverse_solve(a, b, damping);
    case Solver::cholmod: return CholmodCholesky::from_symmetric(a).solve(b, damping);
    case Solver::eigen: return eigen_solve(a, b, damping);
  }
  return {};
}

// ---- golden cases -----------------------------------------------------------------------------

enum class Outcome { solves, fails_not_positive_definite, fails_singular, zero, non_finite };

struct GoldenCase {
  std::string id;
  Outcome direct;  // dense Cholesky and CHOLMOD; the inverses map not-PD to singular
  Outcome others;  // MINRES-QLP, CG and the eigendecomposition
};

// The manifest's "expected" entries, as a specification.
const GoldenCase kGoldenCases[] = {
    {"c01_spd_well_n50", Outcome::solves, Outcome::solves},
    {"c02_fisher_damped", Outcome::solves, Outcome::solves},
    {"c03_fisher_singular_consistent", Outcome::fails_not_positive_definite, Outcome::solves},
    {"c06_neumann_laplacian_n500", Outcome::fails_not_positive_definite, Outcome::solves},
    {"c09d_zero_rhs_n20", Outcome::zero, Outcome::zero},
    {"c10a_nan_in_A", Outcome::non_finite, Outcome::non_finite},
};

using GoldenParam = std::tuple<Solver, GoldenCase>;

class GoldenGrid : public ::testing::TestWithParam<GoldenParam> {};

TEST_P(GoldenGrid, GivesTheManifestsOutcome) {
  const auto& [solver, c] = GetParam();
  const std::string text = case_text(c.id);
  ASSERT_FALSE(text.empty()) << c.id << " is not in manifest.json";
  const Matrix a = read_matrix_market(kGoldenSolvers + c.id + "/A.mtx");
  const Vector b = read_matrix_market_vector(kGoldenSolvers + c.id + "/b.mtx");
  const int n = static_cast<int>(a.rows());
  ASSERT_EQ(number(text, "n").value_or(-1), n);
  const double rtol = number(text, "suggested_solver_rtol").value_or(1e-10);
  const int maxit = static_cast<int>(number(text, "suggested_maxit").value_or(20.0 * n));

  const auto r = run(solver, a, b, 0.0, rtol, maxit);
  Outcome expected = krylov(solver) || solver == Solver::eigen ? c.others : c.direct;
  const bool inverse = solver == Solver::gauss_jordan || solver == Solver::lapack_inverse;
  if (inverse && expected == Outcome::fails_not_positive_definite) {
    expected = Outcome::fails_singular;
  }
  switch (expected) {
    case Outcome::solves: {
      ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
      const Vector xstar = read_matrix_market_vector(kGoldenSolvers + c.id + "/x.mtx");
      const double rel_err_x_max = number(text, "rel_err_x_max").value();
      const double rel_resid_max = number(text, "rel_resid_max").value();
      const double norm2_a = number(text, "norm2_A").value();
      EXPECT_LE(relative_error(r.x, xstar), rel_err_x_max);
      const double rel_resid = (b - a * r.x).norm() / (norm2_a * r.x.norm() + b.norm());
      EXPECT_LE(rel_resid, rel_resid_max);
      if (const auto mean_max = number(text, "mean_x_abs_max")) {
        EXPECT_LE(std::abs(r.x.mean()), *mean_max);  // min-length: no null-space component
      }
      break;
    }
    case Outcome::fails_not_positive_definite:
      EXPECT_EQ(r.status, Status::not_positive_definite) << r.message;
      EXPECT_FALSE(r.ok());
      break;
    case Outcome::fails_singular:
      EXPECT_EQ(r.status, Status::singular) << r.message;
      EXPECT_FALSE(r.ok());
      break;
    case Outcome::zero:
      EXPECT_EQ(r.status, Status::zero_rhs);
      EXPECT_TRUE(r.ok());
      EXPECT_LE(r.x.cwiseAbs().maxCoeff(), number(text, "abs_err_x_max").value());
      EXPECT_LE(r.stats.iterations, number(text, "max_krylov_iters").value());
      break;
    case Outcome::non_finite:
      EXPECT_EQ(r.status, Status::non_finite) << r.message;
      EXPECT_FALSE(r.ok());
      break;
  }
}

std::string golden_name(const ::testing::TestParamInfo<GoldenParam>& info) {
  return name(std::get<0>(info.param)) + "_" + std::get<1>(info.param).id;
}

INSTANTIATE_TEST_SUITE_P(Golden, GoldenGrid,
                         ::testing::Combine(::testing::ValuesIn(kAllSolvers),
                                            ::testing::ValuesIn(kGoldenCases)),
                         golden_name);

// The factor forms on the golden Jacobian: A = J^T J / 64 (+ 1e-4 I in c02).
TEST(GoldenFactor, WoodburyAndCholmodFromJMatchTheGoldenSolution) {
  const std::string text = case_text("c02_fisher_damped");
  const Matrix j = read_matrix_market(kGoldenSolvers + "c02_fisher_damped/J.mtx");
  const Vector b = read_matrix_market_vector(kGoldenSolvers + "c02_fisher_damped/b.mtx");
  const Vector xstar = read_matrix_market_vector(kGoldenSolvers + "c02_fisher_damped/x.mtx");
  const double d = number(text, "damping_d").value();
  const double tol = number(text, "rel_err_x_max").value();
  ASSERT_EQ(number(text, "m").value(), j.rows());
  WoodburyOptions refined;
  refined.refinement_steps = 1;
  const auto w = woodbury_solve(DenseFactor(j), b, d, refined);
  ASSERT_TRUE(w.ok()) << w.message;
  EXPECT_LE(relative_error(w.x, xstar), tol);
  auto chol = CholmodCholesky::from_factor(j);
  const auto c = chol.solve(b, d);
  ASSERT_TRUE(c.ok()) << c.message;
  EXPECT_LE(relative_error(c.x, xstar), tol);
  // c03 is the same J undamped: rank 64 of 450, so the factor form must refuse it.
  const Vector b3 =
      read_matrix_market_vector(kGoldenSolvers + "c03_fisher_singular_consistent/b.mtx");
  EXPECT_EQ(chol.solve(b3, 0.0).status, Status::not_positive_definite);
}

// ---- Fisher-like systems: the exact methods agree -----------------------------------------

struct FisherCase {
  Eigen::Index m, p;
  double damping;
};

class FisherGrid : public ::testing::TestWithParam<FisherCase> {};

TEST_P(FisherGrid, AllExactMethodsAgreeToOneInTenBillion) {
  const auto c = GetParam();
  // Column scales spread over two decades, as in a network's Jacobian.
  Matrix j = random_matrix(c.m, c.p, 1000 + c.p);
  const Vector scales = random_vector(c.p, 2000 + c.p).array().abs().min(2.0) / 2.0;
  for (Eigen::Index k = 0; k < c.p; ++k) j.col(k) *= std::pow(10.0, -2.0 * scales[k]);
  const Vector b = random_vector(c.p, 3000 + c.p);
  const double s = 1.0 / static_cast<double>(c.m);
  const Matrix a = fisher_matrix(j, s, 0.0);

  const auto reference = dense_cholesky(a, b, c.damping);
  ASSERT_TRUE(reference.ok()) << reference.message;
  WoodburyOptions refined;
  refined.refinement_steps = 1;
  auto cholmod_factor = CholmodCholesky::from_factor(j);
  const std::vector<std::pair<std::string, SolveResult>> results = {
      {"gauss_jordan", gauss_jordan_solve(a, b, c.damping)},
      {"lapack_inverse", lapack_inverse_solve(a, b, c.damping)},
      {"cholmod_symmetric", CholmodCholesky::from_symmetric(a).solve(b, c.damping)},
      {"cholmod_factor", cholmod_factor.solve(b, c.damping)},
      {"eigen", eigen_solve(a, b, c.damping)},
      {"woodbury", woodbury_solve(DenseFactor(j), b, c.damping, refined)},
  };
  for (const auto& [method, r] : results) {
    SCOPED_TRACE(method);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LE(relative_error(r.x, reference.x), 1e-10);
  }
}

INSTANTIATE_TEST_SUITE_P(DampingGrid, FisherGrid,
                         ::testing::Values(FisherCase{16, 60, 1e-4}, FisherCase{16, 60, 1e-2},
                                           FisherCase{16, 60, 1.0}, FisherCase{64, 200, 1e-4},
                                           FisherCase{64, 200, 1e-2}, FisherCase{64, 200, 1.0},
                                           FisherCase{32, 450, 1e-3}),
                         [](const ::testing::TestParamInfo<FisherCase>& info) {
                           return "m" + std::to_string(info.param.m) + "_p" +
                                  std::to_string(info.param.p) + "_case" +
                                  std::to_string(info.index);
                         });

// ---- λmax estimators against the exact eigenvalue -------------------------------------------

class LambdaMaxGrid : public ::testing::TestWithParam<FisherCase> {};

TEST_P(LambdaMaxGrid, PowerIterationAndLanczosMatchTheEigendecomposition) {
  const auto c = GetParam();
  const Matrix a = fisher_matrix(random_matrix(c.m, c.p, 4000 + c.p), 1.0 / c.m, c.damping);
  const double exact = SymmetricEigen(a).lambda_max();
  std::mt19937_64 engine(c.p);
  PowerIterationOptions p;
  p.tolerance = 1e-7;
  p.max_iterations = 20000;
  const auto power = power_iteration(make_operator(a), engine, p);
  ASSERT_TRUE(power.converged) << power.message;
  EXPECT_NEAR(power.value, exact, 1e-9 * exact);
  const auto lz = lanczos(make_operator(a), engine);
  ASSERT_TRUE(lz.converged) << lz.message;
  EXPECT_NEAR(lz.lambda_max, exact, 1e-9 * exact);
  EXPECT_LT(lz.operator_applications, power.operator_applications);
}

INSTANTIATE_TEST_SUITE_P(Fisher, LambdaMaxGrid,
                         ::testing::Values(FisherCase{16, 60, 0.0}, FisherCase{64, 200, 1e-3},
                                           FisherCase{32, 450, 0.0}));

// ---- singular matrices are failures, never garbage marked success ---------------------------

TEST(SingularSystems, DirectMethodsReportFailureAndTheEigendecompositionTheMinimumLengthSolution) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    const Matrix j = random_matrix(10, 50, seed);
    const Matrix a = fisher_matrix(j, 0.1, 0.0);
    const Vector b = random_vector(50, seed + 10);
    EXPECT_EQ(dense_cholesky(a, b).status, Status::not_positive_definite);
    EXPECT_EQ(gauss_jordan_solve(a, b).status, Status::singular);
    EXPECT_EQ(lapack_inverse_solve(a, b).status, Status::singular);
    EXPECT_EQ(CholmodCholesky::from_symmetric(a).solve(b).status, Status::not_positive_definite);
    EXPECT_EQ(CholmodCholesky::from_factor(j, 0.1).solve(b).status, Status::not_positive_definite);
    const auto e = eigen_solve(a, b);
    EXPECT_EQ(e.status, Status::least_squares_rtol);  // a random b is inconsistent
    EXPECT_LE((a * (b - a * e.x)).norm(), 1e-10 * a.norm() * b.norm());
  }
}

}  // namespace
