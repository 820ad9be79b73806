// The Jacobi-preconditioned Krylov methods (cg-jacobi, minres-qlp-jacobi): the sources' diagonals,
// M = diag(A) + d I exactly, fewer iterations on a badly scaled system, the preconditioner's
// build inside the reported time, and the safeguards that keep M SPD.
#include "exact_problems.hpp"
#include "fisherkit/solvers/method_registry.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace fisherkit::solvers {
namespace {

using ::testing::HasSubstr;
using testing::random_matrix;
using testing::random_vector;
using testing::relative_error;
using testing::spd_with_condition;

const char* const kJacobi[] = {"cg-jacobi", "minres-qlp-jacobi"};

TEST(SourceDiagonal, MatrixAndFactorSystemsGiveADiagonal) {
  const Matrix j = random_matrix(9, 6, 1);
  for (double scale : {0.0, 0.7}) {
    FactorSystem factor(j, scale);
    ASSERT_TRUE(factor.provides(Input::diagonal));
    EXPECT_FALSE(factor.provides(Input::kronecker));
    Vector d;
    factor.diagonal(d);
    EXPECT_LT(relative_error(d, factor.matrix().diagonal()), 1e-15) << scale;
  }
  const Matrix a = spd_with_condition(7, 50, 2);
  MatrixSystem matrix(a);
  ASSERT_TRUE(matrix.provides(Input::diagonal));
  EXPECT_FALSE(matrix.provides(Input::kronecker));
  Vector d;
  matrix.diagonal(d);
  EXPECT_TRUE(d == a.diagonal());
}

// D S D with S well conditioned and D spanning six orders of magnitude: the scales alone make
// A ill conditioned, and diag(A) undoes them.
Matrix badly_scaled(Eigen::Index n, std::uint64_t seed) {
  const Matrix s = spd_with_condition(n, 4, seed);
  const Vector scales =
      Vector::LinSpaced(n, -3, 3).unaryExpr([](double e) { return std::pow(10.0, e); });
  return scales.asDiagonal() * s * scales.asDiagonal();
}

TEST(JacobiKrylov, SolvesABadlyScaledSystemInFarFewerIterations) {
  const Matrix a = badly_scaled(60, 3);
  const Vector b = random_vector(60, 4);
  const double d = 1e-4;
  Matrix shifted = a;
  shifted.diagonal().array() += d;
  const Vector reference = shifted.llt().solve(b);
  MatrixSystem system(a);
  for (auto [plain, jacobi] : {std::pair{"cg", "cg-jacobi"}, {"minres-qlp", "minres-qlp-jacobi"}}) {
    SCOPED_TRACE(jacobi);
    MethodSettings s;
    s.rtol = 1e-10;
    s.maxit = 2000;
    SolveResult p, j;
    make_method(plain, s)->solve(system, b, d, p);
    make_method(jacobi, s)->solve(system, b, d, j);
    ASSERT_TRUE(j.ok()) << j.message;
    EXPECT_LT(relative_error(j.x, reference), 1e-6);
    EXPECT_LT(5 * j.stats.iterations, p.stats.iterations);
    EXPECT_LE(j.stats.iterations, 40);
    EXPECT_GE(j.stats.operator_applications, j.stats.iterations);
  }
}

// With a diagonal A, M = A + d I is the system itself: one iteration, whatever d — unless the
// preconditioner left d out.
TEST(JacobiKrylov, ThePreconditionerIsTheDiagonalPlusTheDamping) {
  const Matrix a = Vector::LinSpaced(30, 0.01, 100.0).asDiagonal();
  const Vector b = random_vector(30, 5);
  MatrixSystem system(a);
  for (const char* name : kJacobi)
    for (double d : {0.0, 3.0, 300.0}) {
      SCOPED_TRACE(std::string(name) + " d " + std::to_string(d));
      MethodSettings s;
      s.rtol = 1e-12;
      SolveResult r;
      make_method(name, s)->solve(system, b, d, r);
      ASSERT_TRUE(r.ok()) << r.message;
      EXPECT_EQ(r.stats.iterations, 1);
      const Vector expect = b.array() / (a.diagonal().array() + d);
      EXPECT_LT(relative_error(r.x, expect), 1e-13);
    }
}

// A source whose diagonal takes 30 ms to build: that time is the method's.
class SlowDiagonal final : public SystemSource {
 public:
  explicit SlowDiagonal(const Matrix& a) : a_(&a) {}
  Eigen::Index size() const override { return a_->rows(); }
  bool provides(Input i) const override { return i == Input::products || i == Input::diagonal; }
  void apply(ConstVectorRef x, VectorRef y) override { y.noalias() = (*a_) * x; }
  void diagonal(Vector& d) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    d = a_->diagonal();
    ++calls;
  }
  int calls = 0;

 private:
  const Matrix* a_;
};

TEST(JacobiKrylov, TheDiagonalIsAskedOnEverySolveAndItsTimeIsReported) {
  const Matrix a = spd_with_condition(20, 100, 6);
  SlowDiagonal source(a);
  for (const char* name : kJacobi) {
    SCOPED_TRACE(name);
    source.calls = 0;
    auto m = make_method(name, {});
    SolveResult r;
    for (int k = 0; k < 2; ++k) {
      m->solve(source, random_vector(20, 7 + k), 0.5, r);
      ASSERT_TRUE(r.ok()) << r.message;
      EXPECT_GE(r.stats.seconds, 0.03);
    }
    EXPECT_EQ(source.calls, 2);
  }
}

TEST(JacobiKrylov, MSTaysPositiveDefiniteOnIndefiniteAndZeroDiagonals) {
  // Indefinite (MINRES-QLP's domain): negative diagonal entries are taken by magnitude.
  Vector eig = Vector::LinSpaced(25, -5, 5);
  eig[12] = 0.5;
  const Matrix a = testing::with_eigenvalues(eig, 8);
  const Vector b = random_vector(25, 9);
  MatrixSystem indefinite(a);
  MethodSettings s;
  s.rtol = 1e-12;
  SolveResult r;
  make_method("minres-qlp-jacobi", s)->solve(indefinite, b, 0.0, r);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(relative_error(r.x, a.lu().solve(b)), 1e-8);

  // A zero row and column at d = 0 (a parameter no sample moves): M = 1 there.
  Matrix j = random_matrix(40, 8, 10);
  j.col(3).setZero();
  FactorSystem factor(j);
  Vector rhs = random_vector(8, 11);
  rhs[3] = 0;  // consistent
  make_method("cg-jacobi", s)->solve(factor, rhs, 0.0, r);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.x[3], 0.0);
  Vector ar(8);
  factor.apply(r.x, ar);
  EXPECT_LT((ar - rhs).norm(), 1e-10 * rhs.norm());
}

TEST(JacobiKrylov, ANonFiniteDiagonalIsAStatus) {
  Matrix a = spd_with_condition(10, 10, 12);
  a(4, 4) = std::nan("");
  MatrixSystem system(a);
  for (const char* name : kJacobi) {
    SolveResult r;
    make_method(name, {})->solve(system, random_vector(10, 13), 1.0, r);
    EXPECT_EQ(r.status, Status::non_finite) << name << ": " << r.message;
  }
}

TEST(JacobiKrylov, ASourceWithoutADiagonalIsRefused) {
  class ProductsOnly final : public SystemSource {
   public:
    Eigen::Index size() const override { return 3; }
    void apply(ConstVectorRef x, VectorRef y) override { y = 2 * x; }
  } products;
  for (const char* name : kJacobi) {
    SolveResult r;
    try {
      make_method(name, {})->solve(products, Vector::Ones(3), 1.0, r);
      ADD_FAILURE() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(std::string(to_string(Input::diagonal))));
    }
  }
}

}  // namespace
}  // namespace fisherkit::solvers
