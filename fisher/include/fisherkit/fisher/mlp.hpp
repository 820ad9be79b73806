#pragma once
// A fully connected Q-network (hidden tanh or ReLU, linear output layer) evaluated on whole
// batches, with forward-mode (J v) and reverse-mode (Jᵀ u) products that reuse a workspace.
//
// Parameters are one flat vector θ. For each layer in turn: the weight matrix (outputs × inputs)
// in row-major order, then the bias vector. This layout is part of the Fisher log format.
//
// Batches are stored with samples in rows: states S are n × inputs, outputs Q are n × outputs.

#include "fisherkit/solvers/linear_operator.hpp"

#include <Eigen/Core>

#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace fisherkit::fisher {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VectorRef = Eigen::Ref<Vector>;
using ConstVectorRef = Eigen::Ref<const Vector>;
using ConstMatrixRef = Eigen::Ref<const Matrix>;

enum class Activation { tanh, relu };

std::string_view to_string(Activation a);
/// "tanh" or "relu"; anything else throws std::invalid_argument.
Activation activation_from_string(std::string_view name);

/// How init_params draws the weights (biases are zero either way): Glorot uniform, the default of
/// Lasagne and Keras; or standard normal N(0, 1), which puts CartPole's inversion study in the
/// paper's Figure 3 regime (λmax of F in the 70s, d = 6 at 5–10 % of it; ngdqn.md §9).
enum class Init { glorot, normal };

std::string_view to_string(Init init);
/// "glorot" or "normal"; anything else throws std::invalid_argument naming both.
Init init_from_string(std::string_view name);

struct MlpSpec {
  std::vector<int> layers;                   ///< {inputs, hidden..., outputs}, e.g. {4, 64, 2}
  Activation activation = Activation::tanh;  ///< of every hidden layer (the output is linear)
};

class Mlp;
class MlpWorkspace;
void jacobian_gram(const Mlp& net, ConstVectorRef theta, MlpWorkspace& ws, Matrix& gram);

/// Buffers for one batch size: the cached forward pass (activations and activation derivatives
/// at the last (θ, S) given to Mlp::forward) and the scratch space of the products. Reused across
/// calls, so a training loop allocates only when the batch size changes.
class MlpWorkspace {
 public:
  /// Q of the last forward pass (n × outputs).
  const Matrix& output() const { return h_.back(); }
  /// The input of dense layer l (l = 0: the states of the last forward pass).
  const Matrix& layer_input(int l) const { return l == 0 ? *states_ : h_[l]; }
  /// σ'(z) of hidden layer output l (1 ≤ l < number of dense layers), n × width.
  const Matrix& derivative(int l) const { return d_[l]; }
  /// After Mlp::backpropagate_outputs: ∂Q_{ia}/∂z_i for the output z of dense layer l, as a
  /// (k·n) × width matrix with rows in output-major order (row a·n + i).
  const Matrix& output_seed(int l) const { return seed_[l]; }
  Eigen::Index batch_size() const { return n_; }
  bool has_forward() const { return states_ != nullptr; }

 private:
  friend class Mlp;
  friend void jacobian_gram(const Mlp&, ConstVectorRef, MlpWorkspace&, Matrix&);
  const Matrix* states_ = nullptr;
  Eigen::Index n_ = 0;
  std::vector<Matrix> h_;      // h_[l], l ≥ 1: input of layer l; h_.back() = Q
  std::vector<Matrix> d_;      // d_[l]: σ' at hidden output l
  std::vector<Matrix> t_;      // tangents (JVP)
  std::vector<Matrix> delta_;  // adjoints (VJP)
  std::vector<Matrix> seed_;   // per-output adjoints (Jacobian, Gram)
  Vector gemm_a_, gemm_b_;     // GEMM packing buffers (see src/gemm.hpp)
  // jacobian_gram's scratch (the m × m seed Gram, the seeds reordered, the n × n input Gram and
  // its rows repeated per output): kept, because fresh pages of that size (2 MB at m = 512) cost
  // more to fault in than the whole Gram takes to compute.
  Matrix gram_om_, gram_dd_, gram_hh_, gram_hx_;
};

class Mlp {
 public:
  /// Throws std::invalid_argument unless there are at least two layer sizes, all positive.
  explicit Mlp(MlpSpec spec);

  const MlpSpec& spec() const { return spec_; }
  int inputs() const { return spec_.layers.front(); }
  int outputs() const { return spec_.layers.back(); }
  /// Number of dense layers (layer sizes minus one).
  int num_layers() const { return static_cast<int>(spec_.layers.size()) - 1; }
  int fan_in(int l) const { return spec_.layers[l]; }
  int fan_out(int l) const { return spec_.layers[l + 1]; }
  Eigen::Index num_params() const { return num_params_; }
  /// Offset in θ of layer l's weight matrix; its bias follows at weight_offset(l) + out·in.
  Eigen::Index weight_offset(int l) const { return offsets_[l]; }
  Eigen::Index bias_offset(int l) const {
    return offsets_[l] + Eigen::Index(fan_out(l)) * fan_in(l);
  }

  /// Weights layer by layer in θ's order, zero biases; the same θ with any standard library.
  /// glorot: U(±√(6/(in+out))), one fisherkit::random::uniform draw each. normal: N(0, 1), from
  /// one fisherkit::random::Normal (Marsaglia's polar method) over the whole network.
  Vector init_params(std::mt19937_64& rng, Init init = Init::glorot) const;

  /// Q = net(S), caching the activations in ws (ws keeps a pointer to S: S must outlive the
  /// products that follow and must not change in between).
  void forward(ConstVectorRef theta, const Matrix& states, MlpWorkspace& ws) const;
  // ws keeps a pointer to S: a temporary (an rvalue, or an Eigen expression converted to one)
  // would dangle, so it does not compile (as FisherOperator's θ and S).
  void forward(ConstVectorRef theta, Matrix&& states, MlpWorkspace& ws) const = delete;
  /// Convenience: a fresh workspace, returns Q (allocates; not for inner loops).
  Matrix operator()(ConstVectorRef theta, const Matrix& states) const;

  /// jv = J v (n × outputs): the change of Q(S) along the parameter direction v, at the (θ, S)
  /// of the last forward pass into ws.
  void jvp(ConstVectorRef theta, ConstVectorRef v, MlpWorkspace& ws, Matrix& jv) const;
  /// grad = Jᵀ u: the gradient of ⟨U, Q(S)⟩ with respect to θ (U is n × outputs), at the (θ, S)
  /// of the last forward pass into ws.
  void vjp(ConstVectorRef theta, const ConstMatrixRef& u, MlpWorkspace& ws, VectorRef grad) const;
  /// Fills ws.output_seed(l) for every layer: the adjoints of all outputs at once.
  void backpropagate_outputs(ConstVectorRef theta, MlpWorkspace& ws) const;

  /// Views of layer l's parameters inside θ (no copies).
  Eigen::Map<const RowMatrix> weights(ConstVectorRef theta, int l) const {
    return {theta.data() + weight_offset(l), fan_out(l), fan_in(l)};
  }
  Eigen::Map<const Vector> bias(ConstVectorRef theta, int l) const {
    return {theta.data() + bias_offset(l), fan_out(l)};
  }

 private:
  void check_theta(Eigen::Index size, const char* what) const;
  void check_forward(const MlpWorkspace& ws, const char* what) const;

  MlpSpec spec_;
  std::vector<Eigen::Index> offsets_;
  Eigen::Index num_params_ = 0;
};

}  // namespace fisherkit::fisher
