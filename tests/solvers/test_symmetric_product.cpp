// symmetric_product_lower: y = A x from A's lower triangle, against the product of the full
// symmetric matrix at every size a 4-column pass and its 8-row slices can leave a remainder
// (n = 1 … 41), at p = 450 (the golden systems' order), on a block with an outer stride; the
// upper triangle and y's prior contents are never read; bad shapes throw.
#include "fisherkit/solvers/symmetric_product.hpp"

#include "fisherkit/solvers/system_source.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

using namespace fisherkit::solvers;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A random symmetric matrix, returned with its strict upper triangle overwritten by NaN (what
// the kernel must not read), and its full symmetric form in `full`.
Matrix lower_only(Eigen::Index n, std::mt19937_64& rng, Matrix& full) {
  std::normal_distribution<double> normal;
  full.resize(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j; i < n; ++i) full(i, j) = full(j, i) = normal(rng);
  Matrix a = full;
  a.triangularView<Eigen::StrictlyUpper>().setConstant(kNaN);
  return a;
}

Vector random_vector(Eigen::Index n, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Vector v(n);
  for (auto& e : v) e = normal(rng);
  return v;
}

// ‖y − A x‖∞ within a few roundings of the sums' magnitudes Σ|A_ij||x_j|.
void expect_product(const Matrix& full, const Vector& x, const Vector& y) {
  const Vector expected = full * x;
  const Vector scale = full.cwiseAbs() * x.cwiseAbs();
  const double eps = std::numeric_limits<double>::epsilon();
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    ASSERT_TRUE(std::isfinite(y(i))) << "row " << i << " of " << y.size();
    EXPECT_LE(std::abs(y(i) - expected(i)), 4 * eps * static_cast<double>(y.size()) * scale(i))
        << "row " << i << " of " << y.size();
  }
}

// A random order-n problem through symmetric_product_lower, against the full product.
void expect_product_at(Eigen::Index n, std::mt19937_64& rng) {
  Matrix full;
  const Matrix a = lower_only(n, rng, full);
  const Vector x = random_vector(n, rng);
  Vector y = Vector::Constant(n, kNaN);  // overwritten, never read
  symmetric_product_lower(a, x, y);
  expect_product(full, x, y);
}

TEST(SymmetricProductLower, MatchesTheFullProductAtEveryRemainder) {
  std::mt19937_64 rng(7);
  for (Eigen::Index n = 1; n <= 41; ++n) expect_product_at(n, rng);
}

TEST(SymmetricProductLower, MatchesTheFullProductAtTheGoldenSystemsOrder) {
  std::mt19937_64 rng(11);
  expect_product_at(450, rng);
}

TEST(SymmetricProductLower, ReadsABlockThroughItsOuterStride) {
  std::mt19937_64 rng(13);
  Matrix full;
  const Matrix big = lower_only(61, rng, full);
  // The trailing 37 × 37 block starts on the diagonal: its lower triangle is big's.
  const Eigen::Index off = 24, n = 37;
  const Vector x = random_vector(n, rng);
  Vector y(n);
  symmetric_product_lower(big.block(off, off, n, n), x, y);
  expect_product(full.block(off, off, n, n), x, y);
}

TEST(SymmetricProductLower, MatchesTheFullProductAboveTheKernelsOrder) {
  std::mt19937_64 rng(23);
  expect_product_at(1031, rng);
}

TEST(SymmetricProductLower, AgreesWithDsymv) {
  std::mt19937_64 rng(17);
  Matrix full;
  const Matrix a = lower_only(203, rng, full);
  const Vector x = random_vector(203, rng);
  Vector ours(203), theirs(203);
  symmetric_product_lower(a, x, ours);
  blas::symv_lower(1.0, a, x, 0.0, theirs);
  EXPECT_LE((ours - theirs).lpNorm<Eigen::Infinity>(), 1e-12 * theirs.lpNorm<Eigen::Infinity>());
}

TEST(SymmetricProductLower, IsWhatAMatrixSystemApplies) {
  std::mt19937_64 rng(19);
  Matrix full;
  const Matrix a = lower_only(29, rng, full);
  const Vector x = random_vector(29, rng);
  Vector direct(29), through(29);
  symmetric_product_lower(a, x, direct);
  MatrixSystem system(a);
  system.apply(x, through);
  EXPECT_EQ(direct, through);
}

TEST(SymmetricProductLower, EmptyIsANoOpAndBadShapesThrow) {
  Matrix empty(0, 0);
  Vector none(0);
  EXPECT_NO_THROW(symmetric_product_lower(empty, none, none));
  Matrix a = Matrix::Identity(3, 3);
  Vector x = Vector::Ones(3), short_y(2), y(3);
  EXPECT_THROW(symmetric_product_lower(a, x, short_y), std::invalid_argument);
  EXPECT_THROW(symmetric_product_lower(a, short_y, y), std::invalid_argument);
  Matrix wide(3, 4);
  EXPECT_THROW(symmetric_product_lower(wide, x, y), std::invalid_argument);
}

TEST(SymmetricProductLower, NamesItsKernel) {
#if defined(__AVX512F__)
  EXPECT_EQ(symmetric_product_kernel(),
            "AVX-512, 4 columns per pass, to order 1024; BLAS dsymv above");
#else
  EXPECT_EQ(symmetric_product_kernel(), "BLAS dsymv");
#endif
}

}  // namespace
