#include "fisherkit/agent/huber.hpp"

#include <cmath>
#include <stdexcept>

namespace fisherkit::agent {

double huber(double e, double delta) {
  const double a = std::abs(e);
  return a <= delta ? 0.5 * e * e : delta * (a - 0.5 * delta);
}

double huber_derivative(double e, double delta) {
  return e > delta ? delta : (e < -delta ? -delta : e);
}

double clip_global_norm(Eigen::Ref<Eigen::VectorXd> g, double max_norm) {
  if (!(max_norm > 0)) throw std::invalid_argument("clip_global_norm: max_norm must be > 0");
  const double norm = g.norm();
  if (norm > max_norm) g *= max_norm / norm;
  return norm;
}

void clip_per_tensor(Eigen::Ref<Eigen::VectorXd> g,
                     const std::vector<std::pair<Eigen::Index, Eigen::Index>>& segments,
                     double max_norm) {
  if (!(max_norm > 0)) throw std::invalid_argument("clip_per_tensor: max_norm must be > 0");
  for (const auto& [offset, length] : segments) {
    if (offset < 0 || length < 0 || offset + length > g.size())
      throw std::invalid_argument("clip_per_tensor: segment outside the vector");
    auto seg = g.segment(offset, length);
    const double norm = seg.norm();
    if (norm > max_norm) seg *= max_norm / norm;
  }
}

std::vector<std::pair<Eigen::Index, Eigen::Index>> mlp_tensor_segments(
    const std::vector<int>& layers) {
  if (layers.size() < 2) throw std::invalid_argument("mlp_tensor_segments: needs >= 2 layer sizes");
  std::vector<std::pair<Eigen::Index, Eigen::Index>> out;
  Eigen::Index offset = 0;
  for (std::size_t l = 0; l + 1 < layers.size(); ++l) {
    const Eigen::Index w = static_cast<Eigen::Index>(layers[l]) * layers[l + 1];
    out.emplace_back(offset, w);
    offset += w;
    out.emplace_back(offset, layers[l + 1]);
    offset += layers[l + 1];
  }
  return out;
}

}  // namespace fisherkit::agent
