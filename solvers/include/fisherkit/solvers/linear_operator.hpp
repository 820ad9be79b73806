#pragma once
// The operator concept every solver takes: anything that computes y = A x for a known square size.
// Damping is never part of the operator; solvers take it as a shift so (A + d I) is never formed.

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <concepts>
#include <cstdint>
#include <functional>
#include <type_traits>
#include <utility>

namespace fisherkit::solvers {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using VectorRef = Eigen::Ref<Vector>;
using ConstVectorRef = Eigen::Ref<const Vector>;

/// A square linear operator: `size()` and `apply(x, y)` writing y = A x (y is preallocated,
/// never aliases x). Solvers require it to be symmetric; they cannot check that cheaply.
template <class Op>
concept LinearOperator = requires(const Op& op, ConstVectorRef x, VectorRef y) {
  { op.size() } -> std::convertible_to<Eigen::Index>;
  op.apply(x, y);
};

/// Wraps a callable `void(ConstVectorRef x, VectorRef y)` with its size.
template <class F>
class FunctionOperator {
 public:
  FunctionOperator(Eigen::Index n, F f) : n_(n), f_(std::move(f)) {}
  Eigen::Index size() const { return n_; }
  void apply(ConstVectorRef x, VectorRef y) const { f_(x, y); }

 private:
  Eigen::Index n_;
  F f_;
};

template <class F>
FunctionOperator<std::decay_t<F>> make_operator(Eigen::Index n, F&& f) {
  return FunctionOperator<std::decay_t<F>>(n, std::forward<F>(f));
}

/// Views an Eigen dense or sparse matrix (kept by reference: it must outlive the view).
template <class MatrixType>
class MatrixOperator {
 public:
  explicit MatrixOperator(const MatrixType& a) : a_(&a) {}
  Eigen::Index size() const { return a_->rows(); }
  void apply(ConstVectorRef x, VectorRef y) const { y.noalias() = (*a_) * x; }
  const MatrixType& matrix() const { return *a_; }

 private:
  const MatrixType* a_;
};

template <class Derived>
MatrixOperator<Derived> make_operator(const Eigen::MatrixBase<Derived>& a) {
  return MatrixOperator<Derived>(a.derived());
}
template <class Derived>
MatrixOperator<Derived> make_operator(const Eigen::SparseMatrixBase<Derived>& a) {
  return MatrixOperator<Derived>(a.derived());
}

/// Counts applications of an operator it views; every solver reports this count.
template <LinearOperator Op>
class CountingOperator {
 public:
  explicit CountingOperator(const Op& op) : op_(&op) {}
  Eigen::Index size() const { return op_->size(); }
  void apply(ConstVectorRef x, VectorRef y) const {
    ++count_;
    op_->apply(x, y);
  }
  std::int64_t count() const { return count_; }

 private:
  const Op* op_;
  mutable std::int64_t count_ = 0;
};

}  // namespace fisherkit::solvers
