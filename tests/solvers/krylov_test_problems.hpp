#pragma once
// Test systems for the Krylov solver suites: matrices with a chosen spectrum, the pseudoinverse
// solution as ground truth, the golden cases of ../shared/golden/solvers and an operator that
// injects NaN or records the vectors it sees.

#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/matrix_market.hpp"

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <string>

namespace fisherkit::solvers::testing {

inline Matrix random_orthogonal(Eigen::Index n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Matrix g(n, n);
  for (auto& v : g.reshaped()) v = normal(rng);
  Eigen::HouseholderQR<Matrix> qr(g);
  return qr.householderQ() * Matrix::Identity(n, n);
}

/// Q diag(eigenvalues) Qᵀ with a seeded random orthogonal Q.
inline Matrix symmetric_with_spectrum(const Vector& eigenvalues, std::uint64_t seed) {
  const Matrix q = random_orthogonal(eigenvalues.size(), seed);
  Matrix a = q * eigenvalues.asDiagonal() * q.transpose();
  return (0.5 * (a + a.transpose())).eval();
}

inline Vector random_vector(Eigen::Index n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Vector v(n);
  for (auto& e : v) e = normal(rng);
  return v;
}

/// The minimum-length least-squares solution pinv(A) b, eigenvalues below rcond·max|λ| dropped.
inline Vector pseudoinverse_solve(const Matrix& a, const Vector& b, double rcond = 1e-10) {
  Eigen::SelfAdjointEigenSolver<Matrix> es(a);
  const Vector& lam = es.eigenvalues();
  const double cut = rcond * lam.cwiseAbs().maxCoeff();
  Vector coef = es.eigenvectors().transpose() * b;
  for (Eigen::Index i = 0; i < lam.size(); ++i)
    coef(i) = std::abs(lam(i)) > cut ? coef(i) / lam(i) : 0.0;
  return es.eigenvectors() * coef;
}

inline double relative_error(const Vector& x, const Vector& reference) {
  return (x - reference).norm() / reference.norm();
}

/// minresQLP's RELRES with the true 2-norm of A: ‖b − A x‖ / (‖A‖₂ ‖x‖ + ‖b‖).
inline double relres(const Matrix& a, const Vector& x, const Vector& b, double norm2_a) {
  return (b - a * x).norm() / (norm2_a * x.norm() + b.norm());
}

/// A golden case of ../shared/golden/solvers with its manifest entry.
struct GoldenCase {
  std::string id;
  Matrix a;
  Vector b;
  Vector x;  // empty when the case has no solution
  nlohmann::json entry;
};

inline std::string golden_dir() {
  return std::string(FISHERKIT_SHARED_DIR) + "/golden/solvers/";
}

inline nlohmann::json golden_manifest() {
  std::ifstream in(golden_dir() + "manifest.json");
  return nlohmann::json::parse(in);
}

inline GoldenCase load_golden(const std::string& id) {
  const nlohmann::json manifest = golden_manifest();
  for (const auto& c : manifest["cases"]) {
    if (c["id"] != id) continue;
    GoldenCase g;
    g.id = id;
    g.entry = c;
    const auto& files = c["files"];
    g.a = read_matrix_market(golden_dir() + files["A"].get<std::string>());
    g.b = read_matrix_market_vector(golden_dir() + files["b"].get<std::string>());
    if (files.contains("x"))
      g.x = read_matrix_market_vector(golden_dir() + files["x"].get<std::string>());
    return g;
  }
  throw std::runtime_error("no golden case " + id);
}

/// Wraps a matrix; from the `nan_at`-th application on (1-based, 0 = never) its output holds a NaN.
/// Records every input and output address it is given.
class ProbeOperator {
 public:
  explicit ProbeOperator(const Matrix& a, int nan_at = 0) : a_(&a), nan_at_(nan_at) {}
  Eigen::Index size() const { return a_->rows(); }
  void apply(ConstVectorRef x, VectorRef y) const {
    ++calls_;
    addresses_.insert(x.data());
    addresses_.insert(y.data());
    y.noalias() = (*a_) * x;
    if (nan_at_ > 0 && calls_ >= nan_at_)
      y(y.size() / 2) = std::numeric_limits<double>::quiet_NaN();
  }
  int calls() const { return calls_; }
  const std::set<const double*>& addresses() const { return addresses_; }

 private:
  const Matrix* a_;
  int nan_at_;
  mutable int calls_ = 0;
  mutable std::set<const double*> addresses_;
};

}  // namespace fisherkit::solvers::testing
