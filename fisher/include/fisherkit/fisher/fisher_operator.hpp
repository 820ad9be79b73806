#pragma once
// The Fisher (Gauss-Newton) matrix of an MLP Q-network over a batch of states,
//   F = (β²/n) Σ_j J_jᵀ J_j = (β²/n) JᵀJ,
// with J_j the Jacobian of all k outputs at state s_j (ngdqn.md §1; β = 1 in the paper).
// Damping is not part of the operator: the solvers take it as their shift.

#include "fisherkit/fisher/jacobian.hpp"
#include "fisherkit/fisher/mlp.hpp"
#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/low_rank_factor.hpp"
#include "fisherkit/solvers/system_source.hpp"

#include <vector>

namespace fisherkit::fisher {

class FisherFactor;

/// F as a solvers::LinearOperator, bound to (net, θ, S) by reference: θ and S are never copied,
/// so they must outlive the operator. The forward pass runs once at construction (and on
/// refresh()); each apply is one JVP and one VJP reusing it. Not for concurrent use.
class FisherOperator {
 public:
  FisherOperator(const Mlp& net, const Vector& theta, const Matrix& states, double beta = 1.0);
  // θ and S are kept by reference: temporaries would dangle.
  FisherOperator(const Mlp&, Vector&&, const Matrix&, double = 1.0) = delete;
  FisherOperator(const Mlp&, const Vector&, Matrix&&, double = 1.0) = delete;

  /// F on a forward pass already computed: `forward` holds Mlp::forward at θ on the states S
  /// (e.g. TdLossWorkspace::net after td_loss_and_gradient), and the operator runs no forward pass
  /// of its own — the products are those of the other constructor, bit for bit, one forward pass
  /// cheaper. The operator is bound to `forward` by reference: the products write their scratch
  /// space into it (never its cached activations), it must outlive the operator, and S is the
  /// states it was last run on. A later Mlp::forward into it at θ (on the same or other states of
  /// the same batch size) moves the operator there; refresh() re-runs it at θ on its states.
  /// std::invalid_argument when `forward` holds no forward pass of `net`.
  FisherOperator(const Mlp& net, const Vector& theta, MlpWorkspace& forward, double beta = 1.0);
  FisherOperator(const Mlp&, Vector&&, MlpWorkspace&, double = 1.0) = delete;

  Eigen::Index size() const { return net_->num_params(); }
  /// y = F v.
  void apply(ConstVectorRef v, VectorRef y) const;

  /// Re-runs the forward pass after θ or S changed in place (same sizes).
  void refresh();

  const Mlp& network() const { return *net_; }
  const Vector& theta() const { return *theta_; }
  const Matrix& states() const { return external_ ? external_->layer_input(0) : *states_; }
  double beta() const { return beta_; }
  Eigen::Index batch_size() const { return states().rows(); }
  /// Rows of J: n·k.
  Eigen::Index jacobian_rows() const { return batch_size() * net_->outputs(); }
  /// β²/n, so that F = scale() · JᵀJ (the Woodbury solver's s).
  double scale() const { return beta_ * beta_ / static_cast<double>(batch_size()); }

  /// u = J v, u of size n·k in J's row order (sample-major, then output).
  void jacobian_times(ConstVectorRef v, VectorRef u) const;
  /// v = Jᵀ u, u in J's row order.
  void jacobian_transpose_times(ConstVectorRef u, VectorRef v) const;
  /// Explicit J (n·k × p); for small networks.
  Matrix jacobian() const;
  /// Explicit F (p × p); for small networks.
  Matrix explicit_matrix() const;
  /// J Jᵀ (n·k × n·k) computed layer by layer without forming J.
  void gram(Matrix& g) const;
  /// diag(F) from per-sample Jacobian squares, layer by layer (fisher_blocks.hpp); J not formed.
  void diagonal(Vector& d) const;
  /// The K-FAC factors of F's layer blocks (fisher_blocks.hpp), one block per layer.
  void kronecker_factors(std::vector<solvers::KroneckerBlock>& blocks) const;
  /// J as a solvers::LowRankFactor (views this operator: it must outlive the factor).
  FisherFactor factor() const;

 private:
  // The forward pass the products use: the borrowed one, or the operator's own.
  MlpWorkspace& ws() const { return external_ ? *external_ : own_; }

  const Mlp* net_;
  const Vector* theta_;
  const Matrix* states_ = nullptr;  // the own forward pass's states (unused when borrowing)
  double beta_;
  MlpWorkspace* external_ = nullptr;  // a borrowed forward pass
  mutable MlpWorkspace own_;
  mutable Matrix jv_;
  mutable Matrix u_;
};

/// J = ∂Q(S)/∂θ as the Woodbury solver's factor (A = s JᵀJ + d I with s = scale()):
/// multiply is a JVP, multiply_transpose a VJP, gram the layer-wise Gram. J is never formed.
class FisherFactor {
 public:
  explicit FisherFactor(const FisherOperator& op) : op_(&op) {}
  Eigen::Index rows() const { return op_->jacobian_rows(); }
  Eigen::Index cols() const { return op_->size(); }
  void multiply(ConstVectorRef v, VectorRef u) const { op_->jacobian_times(v, u); }
  void multiply_transpose(ConstVectorRef u, VectorRef v) const {
    op_->jacobian_transpose_times(u, v);
  }
  void gram(Matrix& g) const { op_->gram(g); }
  double scale() const { return op_->scale(); }

 private:
  const FisherOperator* op_;
};

inline FisherFactor FisherOperator::factor() const {
  return FisherFactor(*this);
}

static_assert(solvers::LinearOperator<FisherOperator>);
static_assert(solvers::LowRankFactor<FisherFactor>);

}  // namespace fisherkit::fisher
