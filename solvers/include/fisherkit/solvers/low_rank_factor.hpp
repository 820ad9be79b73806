#pragma once
// The factor concept of the exact low-rank (Woodbury / Gram) solver, for A = s Jᵀ J + d I with J
// of m rows and p columns. The `fisher` library implements it without ever forming J.

#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/linear_operator.hpp"

namespace fisherkit::solvers {

/// rows() = m, cols() = p; multiply(v, u) writes u = J v (u of size m); multiply_transpose(u, v)
/// writes v = Jᵀ u (v of size p); gram(G) writes the m × m matrix G = J Jᵀ.
template <class F>
concept LowRankFactor = requires(const F& f, ConstVectorRef in, VectorRef out, Matrix& gram) {
  { f.rows() } -> std::convertible_to<Eigen::Index>;
  { f.cols() } -> std::convertible_to<Eigen::Index>;
  f.multiply(in, out);
  f.multiply_transpose(in, out);
  f.gram(gram);
};

/// An explicit dense J as a LowRankFactor (kept by reference).
class DenseFactor {
 public:
  explicit DenseFactor(const Matrix& j) : j_(&j) {}
  Eigen::Index rows() const { return j_->rows(); }
  Eigen::Index cols() const { return j_->cols(); }
  void multiply(ConstVectorRef v, VectorRef u) const { u.noalias() = (*j_) * v; }
  void multiply_transpose(ConstVectorRef u, VectorRef v) const {
    v.noalias() = j_->transpose() * u;
  }
  void gram(Matrix& g) const { scaled_jjt(*j_, 1.0, g); }
  const Matrix& matrix() const { return *j_; }

 private:
  const Matrix* j_;
};

}  // namespace fisherkit::solvers
