#pragma once
// What a solve method may ask of the system (A + d I) x = b it is handed. Methods differ in what
// they need — products A v (Krylov), the explicit A (dense), a factor J with A = s JᵀJ (CHOLMOD),
// J through products and its Gram matrix J Jᵀ (Woodbury), A's diagonal (Jacobi-preconditioned
// Krylov) or Kronecker factors of A's diagonal blocks (K-FAC) — and sources differ in what they
// can give: a Matrix Market file holds A or J (and so A's diagonal), a Fisher operator
// (fisher::FisherSource) gives all six. A source builds what it is asked for on request, so a
// method's cost includes what it builds.

#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/symmetric_product.hpp"

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace fisherkit::solvers {

enum class Input {
  products,   ///< y = A x, matrix-free
  matrix,     ///< the explicit symmetric A
  factor,     ///< the explicit J of A = s JᵀJ
  gram,       ///< J through J v, Jᵀ u and the Gram J Jᵀ (J never formed)
  diagonal,   ///< the diagonal of A (with the products, which every source gives)
  kronecker,  ///< Kronecker factors of A's diagonal blocks (KroneckerBlock), a model of A
};

inline constexpr std::array<Input, 6> all_inputs = {
    Input::products, Input::matrix, Input::factor, Input::gram, Input::diagonal, Input::kronecker};

constexpr std::string_view to_string(Input i) {
  switch (i) {
    case Input::products: return "products A v";
    case Input::matrix: return "the explicit matrix A";
    case Input::factor: return "the factor J of A = s JᵀJ";
    case Input::gram: return "J through products and its Gram J Jᵀ";
    case Input::diagonal: return "the diagonal of A";
    case Input::kronecker: return "Kronecker factors of A's diagonal blocks";
  }
  return "unknown";
}

/// One diagonal block of A modelled as a Kronecker product, the way K-FAC models a layer's block
/// of a Fisher matrix. The block's unknowns, arranged as the r × c matrix V (r = g.rows(),
/// c = a.rows()) with V(i, j) = x[index[i + j·r]], are coupled by A ≈ a ⊗ g in the column-major
/// vectorisation of V, so that (a ⊗ g) vec(V) = vec(g V a). The index map lets a source keep its
/// own parameter layout (a network's row-major weights with the bias apart, say): the method
/// never assumes one.
struct KroneckerBlock {
  Matrix a;                         ///< c × c symmetric positive semidefinite: couples V's columns
  Matrix g;                         ///< r × r symmetric positive semidefinite: couples V's rows
  std::vector<Eigen::Index> index;  ///< r·c positions in x, column-major over V
};

/// A system's matrix as a method may ask for it. Every source gives size() and the products; the
/// others are given where provides() says so (otherwise they throw std::logic_error).
class SystemSource {
 public:
  virtual ~SystemSource() = default;
  virtual Eigen::Index size() const = 0;
  virtual bool provides(Input input) const { return input == Input::products; }
  /// y = A x.
  virtual void apply(ConstVectorRef x, VectorRef y) = 0;
  /// The explicit A (formed on the first request and kept).
  virtual const Matrix& matrix() { throw missing(Input::matrix); }
  /// The explicit J of A = factor_scale() JᵀJ (formed on the first request and kept).
  virtual const Matrix& factor() { throw missing(Input::factor); }
  /// s in A = s JᵀJ (Input::factor and Input::gram).
  virtual double factor_scale() const { throw missing(Input::factor); }
  /// Input::gram: J's row count, u = J v, v = Jᵀ u and G = J Jᵀ.
  virtual Eigen::Index factor_rows() const { throw missing(Input::gram); }
  virtual void factor_multiply(ConstVectorRef, VectorRef) { throw missing(Input::gram); }
  virtual void factor_multiply_transpose(ConstVectorRef, VectorRef) { throw missing(Input::gram); }
  virtual void gram(Matrix&) { throw missing(Input::gram); }
  /// Input::diagonal: A's diagonal into d (resized to size()).
  virtual void diagonal(Vector&) { throw missing(Input::diagonal); }
  /// Input::kronecker: the blocks, which together cover every unknown exactly once (the vector's
  /// storage is reused from call to call).
  virtual void kronecker_factors(std::vector<KroneckerBlock>&) { throw missing(Input::kronecker); }
  /// Input::gram: the c (of factor_rows()) with b = Jᵀ c when the source was handed b together
  /// with it — b the very vector (a gradient g = Jᵀ c given with its cotangent c) — else nullptr.
  /// An exact low-rank method then takes x = Jᵀ (s J Jᵀ + d I)⁻¹ c: one product fewer than
  /// through b, and no cancellation.
  virtual const Vector* rhs_cotangent(ConstVectorRef /*b*/) const { return nullptr; }

 protected:
  static std::logic_error missing(Input i) {
    return std::logic_error("this system does not provide " + std::string(to_string(i)));
  }
};

/// A system given by its explicit symmetric A (kept by reference). Products read its lower
/// triangle only, as the dense methods do.
class MatrixSystem final : public SystemSource {
 public:
  explicit MatrixSystem(const Matrix& a) : a_(&a) {}
  MatrixSystem(Matrix&&) = delete;  // the matrix must outlive the view
  Eigen::Index size() const override { return a_->rows(); }
  bool provides(Input i) const override {
    return i == Input::products || i == Input::matrix || i == Input::diagonal;
  }
  // One triangle: half the memory traffic of a full GEMV, the product's whole cost (bench_solvers
  // BM_DenseSymmetricProduct compares it with Eigen's full and selfadjointView products and dsymv).
  void apply(ConstVectorRef x, VectorRef y) override { symmetric_product_lower(*a_, x, y); }
  const Matrix& matrix() override { return *a_; }
  void diagonal(Vector& d) override { d = a_->diagonal(); }

 private:
  const Matrix* a_;
};

/// A system A = s JᵀJ given by an explicit J (kept by reference); s = 1/m unless given.
class FactorSystem final : public SystemSource {
 public:
  explicit FactorSystem(const Matrix& j, double scale = 0)
      : j_(&j),
        average_(!(scale > 0)),
        scale_(average_ ? 1.0 / static_cast<double>(j.rows()) : scale) {}
  FactorSystem(Matrix&&, double = 0) = delete;
  Eigen::Index size() const override { return j_->cols(); }
  // A bare J has no layer structure to factor.
  bool provides(Input i) const override { return i != Input::kronecker; }
  void apply(ConstVectorRef x, VectorRef y) override {
    // The average 1/m is applied as a division, the way (1/m) JᵀJ is usually written out.
    if (average_) {
      u_.noalias() = (*j_) * x / static_cast<double>(j_->rows());
    } else {
      u_.noalias() = (*j_) * x * scale_;
    }
    y.noalias() = j_->transpose() * u_;
  }
  const Matrix& matrix() override {
    if (a_.size() == 0) {
      // The average 1/m is applied as a division here too, so A is (JᵀJ)/m entry by entry.
      scaled_jtj(*j_, average_ ? 1.0 : scale_, a_);
      if (average_) a_ /= static_cast<double>(j_->rows());
    }
    return a_;
  }
  const Matrix& factor() override { return *j_; }
  double factor_scale() const override { return scale_; }
  Eigen::Index factor_rows() const override { return j_->rows(); }
  void factor_multiply(ConstVectorRef v, VectorRef u) override { u.noalias() = (*j_) * v; }
  void factor_multiply_transpose(ConstVectorRef u, VectorRef v) override {
    v.noalias() = j_->transpose() * u;
  }
  void gram(Matrix& g) override { scaled_jjt(*j_, 1.0, g); }
  /// s times J's squared column norms, without forming A.
  void diagonal(Vector& d) override {
    if (average_) {
      d = j_->colwise().squaredNorm().transpose() / static_cast<double>(j_->rows());
    } else {
      d = j_->colwise().squaredNorm().transpose() * scale_;
    }
  }

 private:
  const Matrix* j_;
  bool average_;
  double scale_;
  Vector u_;
  Matrix a_;
};

/// The LowRankFactor concept (low_rank_factor.hpp) over a source that provides Input::gram.
class SourceFactor {
 public:
  explicit SourceFactor(SystemSource& s) : s_(&s) {}
  Eigen::Index rows() const { return s_->factor_rows(); }
  Eigen::Index cols() const { return s_->size(); }
  void multiply(ConstVectorRef v, VectorRef u) const { s_->factor_multiply(v, u); }
  void multiply_transpose(ConstVectorRef u, VectorRef v) const {
    s_->factor_multiply_transpose(u, v);
  }
  void gram(Matrix& g) const { s_->gram(g); }

 private:
  SystemSource* s_;
};

}  // namespace fisherkit::solvers
