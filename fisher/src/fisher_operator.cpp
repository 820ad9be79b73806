#include "fisherkit/fisher/fisher_operator.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fisherkit::fisher {

FisherOperator::FisherOperator(const Mlp& net, const Vector& theta, const Matrix& states,
                               double beta)
    : net_(&net), theta_(&theta), states_(&states), beta_(beta) {
  if (!std::isfinite(beta) || beta <= 0.0)
    throw std::invalid_argument("FisherOperator: beta must be positive and finite, got " +
                                std::to_string(beta));
  refresh();
}

void FisherOperator::refresh() {
  net_->forward(*theta_, *states_, ws_);
}

void FisherOperator::apply(ConstVectorRef v, VectorRef y) const {
  if (y.size() != size())
    throw std::invalid_argument("FisherOperator::apply: output has size " +
                                std::to_string(y.size()) + ", expected " + std::to_string(size()));
  net_->jvp(*theta_, v, ws_, jv_);
  jv_ *= scale();
  net_->vjp(*theta_, jv_, ws_, y);
}

void FisherOperator::jacobian_times(ConstVectorRef v, VectorRef u) const {
  if (u.size() != jacobian_rows())
    throw std::invalid_argument("FisherOperator::jacobian_times: output has size " +
                                std::to_string(u.size()) + ", expected " +
                                std::to_string(jacobian_rows()));
  net_->jvp(*theta_, v, ws_, jv_);
  Eigen::Map<RowMatrix>(u.data(), batch_size(), net_->outputs()) = jv_;
}

void FisherOperator::jacobian_transpose_times(ConstVectorRef u, VectorRef v) const {
  if (u.size() != jacobian_rows())
    throw std::invalid_argument("FisherOperator::jacobian_transpose_times: input has size " +
                                std::to_string(u.size()) + ", expected " +
                                std::to_string(jacobian_rows()));
  u_.resize(batch_size(), net_->outputs());
  u_ = Eigen::Map<const RowMatrix>(u.data(), batch_size(), net_->outputs());
  net_->vjp(*theta_, u_, ws_, v);
}

Matrix FisherOperator::jacobian() const {
  Matrix j;
  output_jacobian(*net_, *theta_, ws_, j);
  return j;
}

Matrix FisherOperator::explicit_matrix() const {
  return fisher_from_jacobian(jacobian(), batch_size(), beta_);
}

void FisherOperator::gram(Matrix& g) const {
  jacobian_gram(*net_, *theta_, ws_, g);
}

}  // namespace fisherkit::fisher
