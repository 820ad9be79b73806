#pragma once
// A Fisher operator as a solvers::SystemSource: every solve method can run on it. Products are
// one JVP and one VJP; the explicit F, the explicit J and the layer-wise Gram are built on the
// first request (inside the requesting method's timing) and J is never formed for the Gram, the
// diagonal or the K-FAC factors (fisher_blocks.hpp).

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/solvers/system_source.hpp"

namespace fisherkit::fisher {

class FisherSource final : public solvers::SystemSource {
 public:
  /// Views op (it must outlive the source).
  explicit FisherSource(const FisherOperator& op) : op_(&op) {}
  FisherSource(FisherOperator&&) = delete;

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

  const FisherOperator& fisher() const { return *op_; }

 private:
  const FisherOperator* op_;
  Matrix f_, j_;
};

}  // namespace fisherkit::fisher
