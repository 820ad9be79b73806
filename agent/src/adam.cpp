#include "fisherkit/agent/adam.hpp"

#include "fisherkit/agent/binary_io.hpp"

#include <cmath>
#include <stdexcept>

namespace fisherkit::agent {

Adam::Adam(Eigen::Index parameters, AdamOptions options)
    : o_(options), m_(Eigen::VectorXd::Zero(parameters)), v_(Eigen::VectorXd::Zero(parameters)) {
  if (parameters < 1) throw std::invalid_argument("Adam: needs at least one parameter");
  if (!(o_.beta1 >= 0 && o_.beta1 < 1) || !(o_.beta2 >= 0 && o_.beta2 < 1) || !(o_.epsilon > 0))
    throw std::invalid_argument("Adam: beta1, beta2 must be in [0, 1) and epsilon > 0");
}

void Adam::step(Eigen::Ref<Eigen::VectorXd> theta, const Eigen::Ref<const Eigen::VectorXd>& g,
                double learning_rate) {
  if (theta.size() != m_.size() || g.size() != m_.size())
    throw std::invalid_argument("Adam::step: theta and g must have the optimiser's size");
  ++t_;
  m_ = o_.beta1 * m_ + (1 - o_.beta1) * g;
  v_ = o_.beta2 * v_ + (1 - o_.beta2) * g.cwiseAbs2();
  const double td = static_cast<double>(t_);
  const double lr_t =
      learning_rate * std::sqrt(1 - std::pow(o_.beta2, td)) / (1 - std::pow(o_.beta1, td));
  theta.array() -= lr_t * m_.array() / (v_.array().sqrt() + o_.epsilon);
}

void Adam::save(std::ostream& out) const {
  binary::write(out, t_);
  binary::write_vector(out, m_);
  binary::write_vector(out, v_);
}

void Adam::load(std::istream& in) {
  const auto t = binary::read_counter(in, "Adam step count");
  auto m = binary::read_eigen(in, "Adam first moment");
  auto v = binary::read_eigen(in, "Adam second moment");
  if (m.size() != m_.size() || v.size() != v_.size())
    throw std::runtime_error("checkpoint Adam state has the wrong size");
  t_ = t;
  m_ = std::move(m);
  v_ = std::move(v);
}

}  // namespace fisherkit::agent
