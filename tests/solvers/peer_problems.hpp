#pragma once
// The test problems of two peer projects, generated here so their suites can be run against our
// Krylov solvers with each peer's own assertions:
//  - Krylov.jl v0.10.8, test/test_utils.jl and test/get_div_grad.jl (JuliaSmoothOptimizers);
//  - SciPy, scipy/sparse/linalg/_isolve/tests/test_iterative.py and test_minres.py.
// Where SciPy draws from numpy's legacy RandomState (MT19937, `rand`, `randn`), NumpyLegacyRandom
// reproduces the stream exactly, so those matrices are the peer's own; where it uses
// numpy.random.default_rng (PCG64), a seeded std::mt19937_64 stands in (same distribution, other
// numbers). Julia's norm(A) of a matrix is the Frobenius norm; frobenius_norm() is its port.

#include "fisherkit/solvers/linear_operator.hpp"

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

namespace fisherkit::solvers::testing::peers {

using SparseMatrix = Eigen::SparseMatrix<double>;

// ---- numpy's legacy RandomState -------------------------------------------------------------

/// numpy.random.RandomState(seed): MT19937 seeded by init_genrand (std::mt19937's own seeding),
/// `rand` = random_sample (53 bits from two draws), `randn` = the legacy polar Box-Muller with its
/// cached second value. Matrices are filled in numpy's C (row-major) order.
class NumpyLegacyRandom {
 public:
  explicit NumpyLegacyRandom(std::uint32_t seed) : mt_(seed) {}

  double rand() {
    const std::uint32_t a = static_cast<std::uint32_t>(mt_()) >> 5;
    const std::uint32_t b = static_cast<std::uint32_t>(mt_()) >> 6;
    return (a * 67108864.0 + b) / 9007199254740992.0;
  }

  double randn() {
    if (has_gauss_) {
      has_gauss_ = false;
      return gauss_;
    }
    double x1 = 0, x2 = 0, r2 = 0;
    do {
      x1 = 2.0 * rand() - 1.0;
      x2 = 2.0 * rand() - 1.0;
      r2 = x1 * x1 + x2 * x2;
    } while (r2 >= 1.0 || r2 == 0.0);
    const double f = std::sqrt(-2.0 * std::log(r2) / r2);
    gauss_ = f * x1;
    has_gauss_ = true;
    return f * x2;
  }

  Matrix rand(Eigen::Index rows, Eigen::Index cols) {
    Matrix m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = rand();
    return m;
  }
  Matrix randn(Eigen::Index rows, Eigen::Index cols) {
    Matrix m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = randn();
    return m;
  }
  Vector rand_vector(Eigen::Index n) { return rand(n, 1).col(0); }
  Vector randn_vector(Eigen::Index n) { return randn(n, 1).col(0); }

 private:
  std::mt19937 mt_;
  bool has_gauss_ = false;
  double gauss_ = 0;
};

/// Stand-in for numpy.random.default_rng(seed).random(size): uniform [0, 1), other numbers.
inline Matrix uniform_matrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Matrix m(rows, cols);
  for (auto& v : m.reshaped()) v = uni(rng);
  return m;
}

inline double frobenius_norm(const Matrix& a) {
  return a.norm();
}
inline double frobenius_norm(const SparseMatrix& a) {
  return a.norm();
}

/// [1, 2, …, n] (Julia's FC[1:n;]).
inline Vector one_to_n(Eigen::Index n) {
  return Vector::LinSpaced(n, 1.0, static_cast<double>(n));
}

/// [0, 1, …, n − 1] (numpy's arange(n)).
inline Vector arange(Eigen::Index n) {
  return Vector::LinSpaced(n, 0.0, static_cast<double>(n - 1));
}

inline SparseMatrix tridiagonal(Eigen::Index n, double sub, double diag, double super) {
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index i = 0; i < n; ++i) {
    t.emplace_back(i, i, diag);
    if (i > 0) t.emplace_back(i, i - 1, sub);
    if (i + 1 < n) t.emplace_back(i, i + 1, super);
  }
  SparseMatrix a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

inline SparseMatrix sparse_identity(Eigen::Index n) {
  SparseMatrix i(n, n);
  i.setIdentity();
  return i;
}

inline SparseMatrix kron(const SparseMatrix& a, const SparseMatrix& b) {
  std::vector<Eigen::Triplet<double>> t;
  for (int ka = 0; ka < a.outerSize(); ++ka)
    for (SparseMatrix::InnerIterator ia(a, ka); ia; ++ia)
      for (int kb = 0; kb < b.outerSize(); ++kb)
        for (SparseMatrix::InnerIterator ib(b, kb); ib; ++ib)
          t.emplace_back(ia.row() * b.rows() + ib.row(), ia.col() * b.cols() + ib.col(),
                         ia.value() * ib.value());
  SparseMatrix k(a.rows() * b.rows(), a.cols() * b.cols());
  k.setFromTriplets(t.begin(), t.end());
  return k;
}

// ---- Krylov.jl test/test_utils.jl ---------------------------------------------------------------

struct System {
  SparseMatrix a;
  Vector b;
};

/// symmetric_definite(n = 10): tridiag(1, 4, 1), b = A [1, …, n] (cubic spline matrix).
inline System symmetric_definite(Eigen::Index n = 10) {
  System s{tridiagonal(n, 1, 4, 1), {}};
  s.b = s.a * one_to_n(n);
  return s;
}

/// symmetric_indefinite(n = 10, shift = 0): tridiag(1, 1, 1) − shift I, b = A [1, …, n].
inline System symmetric_indefinite(Eigen::Index n = 10, double shift = 0) {
  System s{tridiagonal(n, 1, 1 - shift, 1), {}};
  s.b = s.a * one_to_n(n);
  return s;
}

/// get_div_grad(n1, n2, n3) = Div Divᵀ with Div = [D1 D2 D3] the staggered-grid divergence: the
/// 3-D Laplacian I⊗I⊗L + I⊗L⊗I + L⊗I⊗I, L = ddx ddxᵀ = tridiag(−1, 2, −1).
inline SparseMatrix get_div_grad(Eigen::Index n1, Eigen::Index n2, Eigen::Index n3) {
  const auto ddx = [](Eigen::Index n) {
    std::vector<Eigen::Triplet<double>> t;
    for (Eigen::Index i = 0; i < n; ++i) {
      t.emplace_back(i, i, -1.0);
      t.emplace_back(i, i + 1, 1.0);
    }
    SparseMatrix d(n, n + 1);
    d.setFromTriplets(t.begin(), t.end());
    return d;
  };
  const SparseMatrix d1 = kron(sparse_identity(n3), kron(sparse_identity(n2), ddx(n1)));
  const SparseMatrix d2 = kron(sparse_identity(n3), kron(ddx(n2), sparse_identity(n1)));
  const SparseMatrix d3 = kron(ddx(n3), kron(sparse_identity(n2), sparse_identity(n1)));
  // Div Divᵀ = D1 D1ᵀ + D2 D2ᵀ + D3 D3ᵀ (the blocks of Div side by side).
  SparseMatrix a = SparseMatrix(d1 * SparseMatrix(d1.transpose())) +
                   SparseMatrix(d2 * SparseMatrix(d2.transpose())) +
                   SparseMatrix(d3 * SparseMatrix(d3.transpose()));
  a.makeCompressed();
  return a;
}

/// sparse_laplacian(n = 16): get_div_grad(n, n, n), b = ones(n³).
inline System sparse_laplacian(Eigen::Index n = 16) {
  System s{get_div_grad(n, n, n), {}};
  s.b = Vector::Ones(s.a.rows());
  return s;
}

/// almost_singular(n = 16): get_div_grad(n, n, n) − 5 I, b = A ones (symmetric indefinite).
inline System almost_singular(Eigen::Index n = 16) {
  System s{get_div_grad(n, n, n) - 5.0 * sparse_identity(n * n * n), {}};
  s.b = s.a * Vector::Ones(s.a.rows());
  return s;
}

/// square_inconsistent(n = 10): A = diag(0, 1, …, 1), b = ones(n).
inline System square_inconsistent(Eigen::Index n = 10) {
  Vector d = Vector::Ones(n);
  d[0] = 0;
  System s{SparseMatrix(n, n), Vector::Ones(n)};
  s.a = Matrix(d.asDiagonal()).sparseView();
  return s;
}

/// symmetric_inconsistent(): a 4 × 4 symmetric singular A and b ∉ range(A).
inline System symmetric_inconsistent() {
  Matrix a(4, 4);
  a << 3, 2, -1, 5, 2, -2, 4, 0, -1, 4, 1, 3, 5, 0, 3, 5;
  return {a.sparseView(), (Vector(4) << 1, -8, 5, 2).finished()};
}

/// square_preconditioned(n = 10): A = ones(n, n) + (n − 1) I, b = 10 [1, …, n], M⁻¹ = I / n.
struct PreconditionedSystem {
  Matrix a;
  Vector b;
  double minv_scale;  // M⁻¹ = minv_scale · I
};
inline PreconditionedSystem square_preconditioned(Eigen::Index n = 10) {
  Matrix a = Matrix::Ones(n, n);
  a.diagonal().array() += static_cast<double>(n - 1);
  return {a, 10.0 * one_to_n(n), 1.0 / static_cast<double>(n)};
}

/// singular_consistent(n = 10): [i j] + 5 I with rows and columns 1 and 2 set to ones, b = A ones.
inline System singular_consistent(Eigen::Index n = 10) {
  Matrix a(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) a(i, j) = static_cast<double>((i + 1) * (j + 1));
  a.diagonal().array() += 5.0;
  a.row(0).setOnes();
  a.row(1).setOnes();
  a.col(0).setOnes();
  a.col(1).setOnes();
  return {a.sparseView(), a * Vector::Ones(n)};
}

/// cartesian_poisson(n = 50, m = 50): the 5-point Laplacian on the unit square (negative
/// definite, as Krylov.jl builds it) with f = −2π² sin(πx) sin(πy) and zero boundary values.
inline System cartesian_poisson(Eigen::Index n = 50, Eigen::Index m = 50) {
  const double dx = 1.0 / static_cast<double>(n + 1), dy = 1.0 / static_cast<double>(m + 1);
  std::vector<Eigen::Triplet<double>> t;
  Vector b(n * m);
  const double pi = std::numbers::pi;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      const Eigen::Index k = i + j * n;
      t.emplace_back(k, k, -2.0 / (dx * dx) - 2.0 / (dy * dy));
      if (i >= 1) t.emplace_back(k, k - 1, 1.0 / (dx * dx));
      if (i + 1 <= n - 1) t.emplace_back(k, k + 1, 1.0 / (dx * dx));
      if (j >= 1) t.emplace_back(k, k - n, 1.0 / (dy * dy));
      if (j + 1 <= m - 1) t.emplace_back(k, k + n, 1.0 / (dy * dy));
      const double x = static_cast<double>(i + 1) * dx, y = static_cast<double>(j + 1) * dy;
      b[k] = -2.0 * pi * pi * std::sin(pi * x) * std::sin(pi * y);
    }
  }
  SparseMatrix a(n * m, n * m);
  a.setFromTriplets(t.begin(), t.end());
  return {a, b};
}

/// warm_start(n = 8): get_div_grad(n, n, n), b = A ones (used with x0 = 1.2 ones).
inline System warm_start(Eigen::Index n = 8) {
  System s{get_div_grad(n, n, n), {}};
  s.b = s.a * Vector::Ones(s.a.rows());
  return s;
}

/// Rectangular systems, solved here through their normal equations.
struct Rectangular {
  Matrix a;
  Vector b;
};
/// under_consistent(n = 10, m = 25) / over_consistent(n = 25, m = 10): A = [i/j − j/i] (rank 2),
/// b = A ones; square_consistent(n = 10) the square one.
inline Rectangular ratio_consistent(Eigen::Index rows, Eigen::Index cols) {
  Matrix a(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) {
      const double ii = static_cast<double>(i + 1), jj = static_cast<double>(j + 1);
      a(i, j) = ii / jj - jj / ii;
    }
  return {a, a * Vector::Ones(cols)};
}
/// under_inconsistent(n = 10, m = 25) / over_inconsistent(n = 25, m = 10): A = ones (rank 1),
/// b = [−1, 2, 3, …, n].
inline Rectangular ones_inconsistent(Eigen::Index rows, Eigen::Index cols) {
  Vector b = one_to_n(rows);
  b[0] = -1;
  return {Matrix::Ones(rows, cols), b};
}

// ---- SciPy sparse/linalg/_isolve/tests/test_iterative.py (IterativeParams) -------------------

/// "poisson1d": tridiag(−1, 2, −1) of size 40.
inline SparseMatrix poisson1d(Eigen::Index n = 40) {
  return tridiagonal(n, -1, 2, -1);
}
/// "poisson2d": kronsum(P1, P1) = P1 ⊗ I + I ⊗ P1.
inline SparseMatrix poisson2d(Eigen::Index n = 40) {
  const SparseMatrix p = poisson1d(n);
  return kron(p, sparse_identity(n)) + kron(sparse_identity(n), p);
}
/// "rand-diag": diag(6, −5, 2, 7, −1, 10, 4, −3, −8, 9).
inline Matrix rand_diag() {
  Vector d(10);
  d << 6, -5, 2, 7, -1, 10, 4, -3, -8, 9;
  return d.asDiagonal();
}
/// "rand-sym": RandomState(1234).rand(4, 4), plus its transpose.
inline Matrix rand_sym() {
  NumpyLegacyRandom rng(1234);
  const Matrix d = rng.rand(4, 4);
  return d + d.transpose();
}
/// "rand-sym-pd": np.random.seed(1234); data = rand(9, 9); data · dataᵀ.
inline Matrix rand_sym_pd() {
  NumpyLegacyRandom rng(1234);
  const Matrix d = rng.rand(9, 9);
  return d * d.transpose();
}
/// "sym-nonpd": the 11 × 11 symmetric saddle matrix that breaks cgs/bicg/qmr, b = e₆.
inline Matrix sym_nonpd() {
  Matrix a = Matrix::Zero(11, 11);
  const double top[5] = {1, 2, 2, 2, 1};
  for (int i = 0; i < 5; ++i) {
    a(i, 5) = a(5, i) = top[i];
    a(i, 6 + i) = a(6 + i, i) = -1;
    a(6 + i, 6 + i) = -1;
  }
  return a;
}

/// test_minres.py's sample problem: RandomState(1234); A = rand(10, 10) + its transpose; b =
/// rand(10).
inline std::pair<Matrix, Vector> minres_sample_problem() {
  NumpyLegacyRandom rng(1234);
  const Matrix m = rng.rand(10, 10);
  return {m + m.transpose(), rng.rand_vector(10)};
}

}  // namespace fisherkit::solvers::testing::peers
