#include "fisherkit/fisher/fisher_operator.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fisherkit::fisher {

namespace {
void check_beta(double beta) {
  if (!std::isfinite(beta) || beta <= 0.0)
    throw std::invalid_argument("FisherOperator: beta must be positive and finite, got " +
                                std::to_string(beta));
}
}  // namespace

FisherOperator::FisherOperator(const Mlp& net, const Vector& theta, const Matrix& states,
                               double beta)
    : net_(&net), theta_(&theta), states_(&states), beta_(beta) {
  check_beta(beta);
  refresh();
}

FisherOperator::FisherOperator(const Mlp& net, const Vector& theta, MlpWorkspace& forward,
                               double beta)
    : net_(&net), theta_(&theta), beta_(beta), external_(&forward) {
  check_beta(beta);
  if (theta.size() != net.num_params())
    throw std::invalid_argument("FisherOperator: parameter vector has size " +
                                std::to_string(theta.size()) + ", the network has " +
                                std::to_string(net.num_params()) + " parameters");
  if (!forward.has_forward() || forward.layer_input(0).cols() != net.inputs() ||
      forward.output().cols() != net.outputs())
    throw std::invalid_argument(
        "FisherOperator: the workspace holds no forward pass of this network");
}

void FisherOperator::refresh() {
  if (external_)
    net_->forward(*theta_, external_->layer_input(0), *external_);
  else
    net_->forward(*theta_, *states_, own_);
}

void FisherOperator::apply(ConstVectorRef v, VectorRef y) const {
  if (y.size() != size())
    throw std::invalid_argument("FisherOperator::apply: output has size " +
                                std::to_string(y.size()) + ", expected " + std::to_string(size()));
  net_->jvp(*theta_, v, ws(), jv_);
  jv_ *= scale();
  net_->vjp(*theta_, jv_, ws(), y);
}

void FisherOperator::jacobian_times(ConstVectorRef v, VectorRef u) const {
  if (u.size() != jacobian_rows())
    throw std::invalid_argument("FisherOperator::jacobian_times: output has size " +
                                std::to_string(u.size()) + ", expected " +
                                std::to_string(jacobian_rows()));
  net_->jvp(*theta_, v, ws(), jv_);
  Eigen::Map<RowMatrix>(u.data(), batch_size(), net_->outputs()) = jv_;
}

void FisherOperator::jacobian_transpose_times(ConstVectorRef u, VectorRef v) const {
  if (u.size() != jacobian_rows())
    throw std::invalid_argument("FisherOperator::jacobian_transpose_times: input has size " +
                                std::to_string(u.size()) + ", expected " +
                                std::to_string(jacobian_rows()));
  u_.resize(batch_size(), net_->outputs());
  u_ = Eigen::Map<const RowMatrix>(u.data(), batch_size(), net_->outputs());
  net_->vjp(*theta_, u_, ws(), v);
}

Matrix FisherOperator::jacobian() const {
  Matrix j;
  output_jacobian(*net_, *theta_, ws(), j);
  return j;
}

Matrix FisherOperator::explicit_matrix() const {
  return fisher_from_jacobian(jacobian(), batch_size(), beta_);
}

void FisherOperator::gram(Matrix& g) const {
  jacobian_gram(*net_, *theta_, ws(), g);
}

}  // namespace fisherkit::fisher
