#include "fisherkit/fisher/fisher_source.hpp"

#include <stdexcept>
#include <string>

namespace fisherkit::fisher {

void cotangent_rows(const Matrix& output_weights, Vector& c) {
  c.resize(output_weights.size());
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      c.data(), output_weights.rows(), output_weights.cols()) = output_weights;
}

FisherSource::FisherSource(const FisherOperator& op, const Vector& g, const Vector& c)
    : op_(&op), g_(&g), c_(&c) {
  if (g.size() != op.size())
    throw std::invalid_argument("FisherSource: the gradient has size " + std::to_string(g.size()) +
                                ", expected the " + std::to_string(op.size()) + " parameters");
  if (c.size() != op.jacobian_rows())
    throw std::invalid_argument(
        "FisherSource: the cotangent has size " + std::to_string(c.size()) +
        ", expected batch x outputs = " + std::to_string(op.jacobian_rows()));
}

}  // namespace fisherkit::fisher
