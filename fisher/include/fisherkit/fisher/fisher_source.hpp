#pragma once
// A Fisher operator as a solvers::SystemSource: every solve method can run on it. Products are
// one JVP and one VJP; the explicit F, the explicit J and the layer-wise Gram are built on the
// first request (inside the requesting method's timing) and J is never formed for the Gram, the
// diagonal or the K-FAC factors (fisher_blocks.hpp).

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/solvers/system_source.hpp"

namespace fisherkit::fisher {

/// c = vec(W) in a Fisher operator's Jacobian row order (sample-major): the cotangent of a loss
/// with output weights W (n × k), so that Jᵀ c is the loss's gradient. c keeps its storage when
/// the size repeats.
void cotangent_rows(const Matrix& output_weights, Vector& c);

class FisherSource final : public solvers::SystemSource {
 public:
  /// Views op (it must outlive the source).
  explicit FisherSource(const FisherOperator& op) : op_(&op) {}
  FisherSource(FisherOperator&&) = delete;
  /// The same, for a right-hand side g = Jᵀ c with c given (size n·k, in J's row order: sample
  /// by sample, each sample's outputs in turn — a loss's output weights W, n × k, row by row;
  /// cotangent_rows() writes them so): rhs_cotangent(g) is then c. g must be the vector later
  /// passed as b; op, g and c must outlive the source. std::invalid_argument on a size mismatch.
  FisherSource(const FisherOperator& op, const Vector& g, const Vector& c);

  Eigen::Index size() const override { return op_->size(); }
  bool provides(solvers::Input) const override { return true; }
  void apply(ConstVectorRef x, VectorRef y) override { op_->apply(x, y); }
  const Matrix& matrix() override {
    if (f_.size() == 0) f_ = op_->explicit_matrix();
    return f_;
  }
  const Matrix& factor() override {
    if (j_.size() == 0) j_ = op_->jacobian();
    return j_;
  }
  double factor_scale() const override { return op_->scale(); }
  Eigen::Index factor_rows() const override { return op_->jacobian_rows(); }
  void factor_multiply(ConstVectorRef v, VectorRef u) override { op_->jacobian_times(v, u); }
  void factor_multiply_transpose(ConstVectorRef u, VectorRef v) override {
    op_->jacobian_transpose_times(u, v);
  }
  void gram(Matrix& g) override { op_->gram(g); }
  void diagonal(Vector& d) override { op_->diagonal(d); }
  void kronecker_factors(std::vector<solvers::KroneckerBlock>& blocks) override {
    op_->kronecker_factors(blocks);
  }
  const Vector* rhs_cotangent(ConstVectorRef b) const override {
    return g_ != nullptr && b.data() == g_->data() && b.size() == g_->size() ? c_ : nullptr;
  }

  const FisherOperator& fisher() const { return *op_; }

 private:
  const FisherOperator* op_;
  Matrix f_, j_;
  const Vector* g_ = nullptr;  // the right-hand side c_ belongs to
  const Vector* c_ = nullptr;
};

}  // namespace fisherkit::fisher
