// The exact low-rank solve of (s JᵀJ + d I) x = b through the m × m Gram matrix.
#include "fisherkit/solvers/dense_cholesky.hpp"
#include "fisherkit/solvers/matrix_market.hpp"
#include "fisherkit/solvers/woodbury.hpp"

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

using namespace fisherkit::solvers;

namespace {

Matrix random_matrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal;
  Matrix a(rows, cols);
  for (auto& v : a.reshaped()) v = normal(engine);
  return a;
}

Matrix fisher(const Matrix& j, double s, double d) {
  Matrix a = s * j.transpose() * j;
  a.diagonal().array() += d;
  return a;
}

double relative_error(const Vector& x, const Vector& reference) {
  return (x - reference).norm() / reference.norm();
}

// A factor that never exposes J: it counts its products, as the fisher library's operators do.
struct ImplicitFactor {
  const Matrix* j;
  mutable int products = 0;
  Eigen::Index rows() const { return j->rows(); }
  Eigen::Index cols() const { return j->cols(); }
  void multiply(ConstVectorRef v, VectorRef u) const {
    ++products;
    u.noalias() = (*j) * v;
  }
  void multiply_transpose(ConstVectorRef u, VectorRef v) const {
    ++products;
    v.noalias() = j->transpose() * u;
  }
  void gram(Matrix& g) const { g = (*j) * j->transpose(); }
};
static_assert(LowRankFactor<ImplicitFactor>);
static_assert(LowRankFactor<DenseFactor>);

struct WoodburyCase {
  Eigen::Index m, p;
  double damping;
};

class WoodburyAgreesWithDenseCholesky : public ::testing::TestWithParam<WoodburyCase> {};

TEST_P(WoodburyAgreesWithDenseCholesky, ToOneInTenBillion) {
  const auto c = GetParam();
  const Matrix j = random_matrix(c.m, c.p, 100 + c.m);
  const Vector b = random_matrix(c.p, 1, 200 + c.p).col(0);
  const double s = 1.0 / static_cast<double>(c.m);
  const auto reference = dense_cholesky(fisher(j, s, c.damping), b);
  ASSERT_TRUE(reference.ok()) << reference.message;

  const DenseFactor factor(j);
  WoodburyOptions options;
  options.refinement_steps = 1;
  options.compute_residual = true;
  const auto r = woodbury_solve(factor, b, c.damping, options);
  ASSERT_EQ(r.status, Status::solved_rtol) << r.message;
  EXPECT_LE(relative_error(r.x, reference.x), 1e-10);
  EXPECT_LE(r.stats.true_residual_norm, 1e-10 * b.norm() + 1e-12 * r.x.norm());
}

INSTANTIATE_TEST_SUITE_P(FisherLike, WoodburyAgreesWithDenseCholesky,
                         ::testing::Values(WoodburyCase{1, 5, 1e-2}, WoodburyCase{8, 40, 1.0},
                                           WoodburyCase{16, 120, 1e-3}, WoodburyCase{32, 200, 1e-4},
                                           WoodburyCase{64, 450, 1e-4},
                                           WoodburyCase{64, 450, 10.0}));

TEST(Woodbury, WithoutRefinementTheFormulaAloneMatchesDenseCholeskyAtModerateDamping) {
  const Matrix j = random_matrix(48, 300, 3);
  const Vector b = random_matrix(300, 1, 4).col(0);
  for (double d : {1e-2, 1e-1, 1.0, 10.0}) {
    SCOPED_TRACE(d);
    const auto reference = dense_cholesky(fisher(j, 1.0 / 48, d), b);
    const auto r = woodbury_solve(DenseFactor(j), b, d);
    ASSERT_TRUE(r.ok());
    EXPECT_LE(relative_error(r.x, reference.x), 1e-10);
  }
}

TEST(Woodbury, TheDefaultScaleIsTheFisherAverageOneOverM) {
  const Matrix j = random_matrix(10, 30, 5);
  const Vector b = random_matrix(30, 1, 6).col(0);
  WoodburyOptions explicit_scale;
  explicit_scale.scale = 0.1;
  const auto a = woodbury_solve(DenseFactor(j), b, 0.5);
  const auto c = woodbury_solve(DenseFactor(j), b, 0.5, explicit_scale);
  EXPECT_EQ(a.x, c.x);
  WoodburyOptions unit;
  unit.scale = 1.0;
  const auto u = woodbury_solve(DenseFactor(j), b, 0.5, unit);
  EXPECT_LE(relative_error(u.x, dense_cholesky(fisher(j, 1.0, 0.5), b).x), 1e-12);
}

TEST(Woodbury, TheSolverReusesItsGramAcrossADampingSweep) {
  const Matrix j = random_matrix(20, 90, 8);
  const Vector b = random_matrix(90, 1, 9).col(0);
  const ImplicitFactor factor{&j};
  WoodburySolver solver(factor);
  EXPECT_EQ(solver.rows(), 20);
  EXPECT_EQ(solver.size(), 90);
  EXPECT_DOUBLE_EQ(solver.scale(), 1.0 / 20);
  EXPECT_LE((solver.gram() - j * j.transpose()).norm(), 1e-12 * solver.gram().norm());
  for (double d : {1e-3, 1e-2, 1e-1, 1e-2}) {
    SCOPED_TRACE(d);
    factor.products = 0;
    const auto r = solver.solve(b, d);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(factor.products, 2);  // one J b and one Jᵀ y, nothing else
    EXPECT_LE(relative_error(r.x, dense_cholesky(fisher(j, 1.0 / 20, d), b).x), 1e-10);
  }
}

// (s JᵀJ + d I) x = Jᵀ c with b = Jᵀ c formed and the system solved in long double: the reference
// for b exactly in J's row space. (A b rounded to double has a part outside it, of relative size
// eps, which the p − m eigenvalues equal to d amplify by 1/d: a reference from it would measure
// that rounding, not the solver.)
Vector long_double_solve_cotangent(const Matrix& j, double s, double d, const Vector& c) {
  using L = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const L jl = j.cast<long double>();
  L a = static_cast<long double>(s) * jl.transpose() * jl;
  a.diagonal().array() += static_cast<long double>(d);
  const L b = jl.transpose() * c.cast<long double>();
  const L x = a.llt().solve(b);
  return x.col(0).cast<double>();
}

// The same solution as Jᵀ (s J Jᵀ + d I)⁻¹ c in long double: the m × m system keeps the
// condition number of s J Jᵀ + d I, where the p × p one has (s‖G‖ + d) / d (1e7 at d = 1e-6,
// too much even for long double's 64-bit mantissa to give 1e-13).
Vector long_double_push_through(const Matrix& j, double s, double d, const Vector& c) {
  using L = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const L jl = j.cast<long double>();
  L k = static_cast<long double>(s) * jl * jl.transpose();
  k.diagonal().array() += static_cast<long double>(d);
  const L u = k.llt().solve(c.cast<long double>());
  return (jl.transpose() * u).col(0).cast<double>();
}

// Given b = Jᵀ c through c, x = Jᵀ (s J Jᵀ + d I)⁻¹ c takes one product and loses nothing to
// cancellation: at d = 1e-6 it is accurate to the last digits, where the plain formula — handed
// b rounded to double, and forming a difference of two vectors of b's size divided by d — is not.
TEST(Woodbury, FromTheCotangentOneProductAndNoCancellation) {
  const Matrix j = random_matrix(32, 200, 11);
  const Vector c = random_matrix(32, 1, 12).col(0);
  const Vector b = j.transpose() * c;
  const ImplicitFactor factor{&j};
  WoodburySolver solver(factor);
  for (double d : {1e-6, 1e-4, 1e-2, 1.0, 10.0}) {
    SCOPED_TRACE(d);
    const Vector reference = long_double_push_through(j, 1.0 / 32, d, c);
    if (d >= 1e-2) {  // where the p × p reference is accurate enough to check the identity
      EXPECT_LE(relative_error(long_double_solve_cotangent(j, 1.0 / 32, d, c), reference), 1e-15);
    }
    factor.products = 0;
    SolveResult r;
    solver.solve_cotangent(c, d, r);
    ASSERT_EQ(r.status, Status::solved_rtol) << r.message;
    EXPECT_EQ(factor.products, 1);  // Jᵀ u alone
    EXPECT_NE(r.message.find("from b = Jᵀ c"), std::string::npos) << r.message;
    EXPECT_LE(relative_error(r.x, reference), 1e-13);
    const auto plain = solver.solve(b, d);
    ASSERT_TRUE(plain.ok());
    if (d == 1e-6) {
      EXPECT_GT(relative_error(plain.x, reference), 100 * relative_error(r.x, reference));
    }
  }
}

TEST(Woodbury, FromTheCotangentRefinesInTheGramsSpaceAndReportsTheResidual) {
  const Matrix j = random_matrix(24, 150, 13);
  const Vector c = random_matrix(24, 1, 14).col(0);
  const Vector b = j.transpose() * c;
  const ImplicitFactor factor{&j};
  WoodburyOptions options;
  options.refinement_steps = 2;
  options.compute_residual = true;
  WoodburySolver solver(factor, options);
  SolveResult r;
  solver.solve_cotangent(c, 1e-3, r);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.stats.iterations, 3);
  EXPECT_EQ(factor.products, 1 + 3);  // the step, then b = Jᵀ c, J x and Jᵀ(J x) for the residual
  EXPECT_LE(relative_error(r.x, long_double_push_through(j, 1.0 / 24, 1e-3, c)), 1e-13);
  EXPECT_LE(r.stats.true_residual_norm, 1e-12 * b.norm());
}

TEST(Woodbury, FromTheCotangentBadInputIsAStatusOrAnError) {
  const Matrix j = random_matrix(4, 10, 1);
  const DenseFactor factor(j);
  WoodburySolver solver(factor);
  SolveResult r;
  solver.solve_cotangent(Vector::Zero(4), 1.0, r);
  EXPECT_EQ(r.status, Status::zero_rhs);
  Vector c = Vector::Ones(4);
  c[2] = std::numeric_limits<double>::infinity();
  solver.solve_cotangent(c, 1.0, r);
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("cotangent"), std::string::npos) << r.message;
  EXPECT_THROW(solver.solve_cotangent(Vector::Ones(10), 1.0, r), std::invalid_argument);
  EXPECT_THROW(solver.solve_cotangent(Vector::Ones(4), 0.0, r), std::invalid_argument);
}

TEST(Woodbury, MatchesTheGoldenFisherSystem) {
  const std::string dir = std::string(FISHERKIT_SHARED_DIR) + "/golden/solvers/c02_fisher_damped/";
  const Matrix j = read_matrix_market(dir + "J.mtx");
  const Vector b = read_matrix_market_vector(dir + "b.mtx");
  const Vector x = read_matrix_market_vector(dir + "x.mtx");
  WoodburyOptions options;
  options.refinement_steps = 1;
  const auto r = woodbury_solve(DenseFactor(j), b, 1e-4, options);
  ASSERT_TRUE(r.ok());
  EXPECT_LE(relative_error(r.x, x), 1e-8);
}

TEST(Woodbury, ZeroRightHandSideGivesZero) {
  const Matrix j = random_matrix(4, 10, 1);
  const auto r = woodbury_solve(DenseFactor(j), Vector::Zero(10), 1.0);
  EXPECT_EQ(r.status, Status::zero_rhs);
  EXPECT_TRUE(r.x.isZero(0));
  EXPECT_EQ(r.stats.iterations, 0);
}

TEST(Woodbury, NonFiniteInputIsAStatusNamingIt) {
  Matrix j = random_matrix(4, 10, 1);
  Vector b = Vector::Ones(10);
  b[3] = std::numeric_limits<double>::quiet_NaN();
  auto r = woodbury_solve(DenseFactor(j), b, 1.0);
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("right-hand side"), std::string::npos);
  EXPECT_FALSE(r.ok());

  j(2, 7) = std::numeric_limits<double>::infinity();
  r = woodbury_solve(DenseFactor(j), Vector::Ones(10), 1.0);
  EXPECT_EQ(r.status, Status::non_finite);
  EXPECT_NE(r.message.find("Gram"), std::string::npos);
}

TEST(Woodbury, MisuseThrows) {
  const Matrix j = random_matrix(4, 10, 1);
  const DenseFactor f(j);
  EXPECT_THROW(woodbury_solve(f, Vector::Ones(9), 1.0), std::invalid_argument);
  EXPECT_THROW(woodbury_solve(f, Vector::Ones(10), 0.0), std::invalid_argument);
  EXPECT_THROW(woodbury_solve(f, Vector::Ones(10), -1.0), std::invalid_argument);
  EXPECT_THROW(woodbury_solve(f, Vector::Ones(10), std::nan("")), std::invalid_argument);
  WoodburyOptions bad;
  bad.refinement_steps = -1;
  EXPECT_THROW(woodbury_solve(f, Vector::Ones(10), 1.0, bad), std::invalid_argument);
}

TEST(Woodbury, DampingNegligibleAgainstTheGramIsNotPositiveDefinite) {
  // More rows than columns: G = J Jᵀ is singular, so s G + d I is singular to working precision.
  const Matrix j = random_matrix(6, 3, 2);
  const auto r = woodbury_solve(DenseFactor(j), Vector::Ones(3), 1e-30);
  EXPECT_EQ(r.status, Status::not_positive_definite);
  EXPECT_FALSE(r.ok());
}

}  // namespace
