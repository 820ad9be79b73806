#pragma once
// The networks the fisher tests run on: tanh and ReLU, one, two and three hidden layers.

#include "fisherkit/fisher/mlp.hpp"

#include <random>
#include <string>
#include <vector>

namespace fisherkit::fisher::testing {

struct NetworkCase {
  std::vector<int> layers;
  Activation activation;
};

inline std::vector<NetworkCase> network_cases() {
  std::vector<NetworkCase> cases;
  for (Activation a : {Activation::tanh, Activation::relu}) {
    cases.push_back({{3, 5, 2}, a});
    cases.push_back({{4, 6, 5, 3}, a});
    cases.push_back({{2, 4, 3, 5, 3}, a});
  }
  return cases;
}

inline std::string case_name(const NetworkCase& c) {
  std::string name(to_string(c.activation));
  for (int s : c.layers) {
    name.push_back('_');
    name.append(std::to_string(s));
  }
  return name;
}

inline Matrix random_matrix(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng) {
  std::normal_distribution<double> dist(0.0, 1.0);
  Matrix m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = dist(rng);
  return m;
}

inline Vector random_vector(Eigen::Index size, std::mt19937_64& rng) {
  return random_matrix(size, 1, rng);
}

/// Glorot weights plus small random biases, so the bias paths are exercised too.
inline Vector random_params(const Mlp& net, std::mt19937_64& rng) {
  Vector theta = net.init_params(rng);
  std::uniform_real_distribution<double> dist(-0.3, 0.3);
  for (int l = 0; l < net.num_layers(); ++l)
    for (int j = 0; j < net.fan_out(l); ++j) theta[net.bias_offset(l) + j] = dist(rng);
  return theta;
}

inline double relative_error(const Matrix& a, const Matrix& b) {
  const double scale = std::max(a.norm(), b.norm());
  return scale == 0.0 ? 0.0 : (a - b).norm() / scale;
}

}  // namespace fisherkit::fisher::testing
