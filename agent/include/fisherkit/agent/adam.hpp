#pragma once
// Adam as TensorFlow 1's AdamOptimizer (what Baselines' DQN used): with t counting steps from 1,
//   m ← β1 m + (1 − β1) g,  v ← β2 v + (1 − β2) g²,
//   α_t = α √(1 − β2^t) / (1 − β1^t),  θ ← θ − α_t m / (√v + ε).
// (ε sits outside the bias correction, unlike Kingma & Ba's Algorithm 1.)

#include <Eigen/Core>

#include <cstdint>
#include <iosfwd>

namespace fisherkit::agent {

struct AdamOptions {
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
};

class Adam {
 public:
  Adam(Eigen::Index parameters, AdamOptions options = {});
  /// One step of size `learning_rate` along g (sizes must match, else std::invalid_argument).
  void step(Eigen::Ref<Eigen::VectorXd> theta, const Eigen::Ref<const Eigen::VectorXd>& g,
            double learning_rate);

  std::int64_t steps() const { return t_; }
  const Eigen::VectorXd& first_moment() const { return m_; }
  const Eigen::VectorXd& second_moment() const { return v_; }

  void save(std::ostream& out) const;
  /// Restores what save() wrote; std::runtime_error for moments of another size, a negative step
  /// count or a short stream (the optimiser is then unchanged).
  void load(std::istream& in);

 private:
  AdamOptions o_;
  Eigen::VectorXd m_, v_;
  std::int64_t t_ = 0;
};

}  // namespace fisherkit::agent
