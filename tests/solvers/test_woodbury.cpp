// The exact low-rank solve of (s JᵀJ + d I) x = b through the m × m Gram matrix.
#include "fisherkit/solvers/dense_cholesky.hpp"
#include "fisherkit/solvers/matrix_market.hpp"
#include "fisherkit/solvers/woodbury.hpp"

#include <gtest/gtest.h>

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
