#pragma once
// Seeded test matrices for the exact solvers' tests.
#include "fisherkit/solvers/linear_operator.hpp"

#include <Eigen/QR>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

namespace fisherkit::solvers::testing {

inline const std::string kGoldenSolvers = std::string(FISHERKIT_SHARED_DIR) + "/golden/solvers/";

inline Matrix random_matrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal;
  Matrix a(rows, cols);
  for (auto& v : a.reshaped()) v = normal(engine);
  return a;
}

inline Vector random_vector(Eigen::Index n, std::uint64_t seed) {
  return random_matrix(n, 1, seed).col(0);
}

/// A random orthogonal matrix (Q of a Gaussian matrix).
inline Matrix random_orthogonal(Eigen::Index n, std::uint64_t seed) {
  return Eigen::HouseholderQR<Matrix>(random_matrix(n, n, seed)).householderQ();
}

/// Q diag(eigenvalues) Qᵀ with a random orthogonal Q.
inline Matrix with_eigenvalues(const Vector& eigenvalues, std::uint64_t seed) {
  const Matrix q = random_orthogonal(eigenvalues.size(), seed);
  Matrix a = q * eigenvalues.asDiagonal() * q.transpose();
  return (0.5 * (a + a.transpose())).eval();
}

/// SPD with eigenvalues spaced logarithmically from 1 to `condition`.
inline Matrix spd_with_condition(Eigen::Index n, double condition, std::uint64_t seed) {
  Vector eigenvalues(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    eigenvalues[i] = std::pow(condition, n > 1 ? static_cast<double>(i) / (n - 1) : 0.0);
  }
  return with_eigenvalues(eigenvalues, seed);
}

/// s JᵀJ + d I
inline Matrix fisher_matrix(const Matrix& j, double s, double d) {
  Matrix a = s * j.transpose() * j;
  a.diagonal().array() += d;
  return a;
}

inline double relative_error(const Vector& x, const Vector& reference) {
  return (x - reference).norm() / reference.norm();
}

}  // namespace fisherkit::solvers::testing
