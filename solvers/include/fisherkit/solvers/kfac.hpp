#pragma once
// K-FAC (Martens & Grosse, "Optimizing neural networks with Kronecker-factored approximate
// curvature", ICML 2015): the damped system (A + d I) x = b with A modelled block-diagonally, each
// block a Kronecker product a ⊗ g (KroneckerBlock in system_source.hpp), and the damping factored
// into the two factors (§6.3):
//
//   per block   (a + π √d I) ⊗ (g + (√d / π) I),   so   V_x = (g + (√d/π) I)⁻¹ V_b (a + π √d I)⁻¹,
//   π = sqrt((tr a / dim a) / (tr g / dim g)),
//
// V_b and V_x being the block's part of b and x arranged as its r × c matrix. The factored damping
// is a ⊗ g + d I plus the cross terms (√d/π) a ⊗ I + π √d I ⊗ g; this π minimises their trace,
// √d (tr a · dim g / π + π tr g · dim a), and makes x invariant under a → c a, g → g / c, which
// leaves the model a ⊗ g unchanged. (The input-side factor a gets π √d: swapping the two would
// lose that invariance.) Each factor is inverted by a Cholesky of its damped self.
//
// K-FAC is approximate: x solves the model exactly (Status::approximate), not A + d I. A block
// with a zero factor (zero trace: a layer whose output sensitivities all vanish) is a zero block
// of the model, so its x is V_b / d, the limit of the formula as that trace goes to 0.
//
// Statuses: approximate; zero_rhs (b = 0, x = 0); non_finite (NaN or Inf in b or a factor);
// not_positive_definite (a damped factor has a pivot at or below n · eps · its largest entry, as
// in dense_cholesky.hpp — at d = 0, a singular factor; or a zero block at d = 0). On failure x is
// NaN. Misuse throws std::invalid_argument: a negative or non-finite d, or blocks that are not
// square, whose index maps have the wrong length, or that do not cover each of b's entries once.

#include "fisherkit/solvers/solve_result.hpp"
#include "fisherkit/solvers/system_source.hpp"

#include <Eigen/Cholesky>

#include <vector>

namespace fisherkit::solvers {

/// π of the factored damping: sqrt((tr a / dim a) / (tr g / dim g)). Both traces must be > 0.
double kfac_pi(const Matrix& a, const Matrix& g);

/// Per-block storage reused across solves of the same block shapes.
struct KfacWorkspace {
  std::vector<Eigen::LLT<Matrix>> a, g;
  std::vector<Matrix> shifted, v;
  std::vector<char> covered;
};

/// x = the K-FAC step for b at damping d into result (its storage reused). stats.iterations and
/// stats.operator_applications are 0: the factors are all it uses.
void kfac_solve(const std::vector<KroneckerBlock>& blocks, ConstVectorRef b, double damping,
                KfacWorkspace& workspace, SolveResult& result);

inline SolveResult kfac_solve(const std::vector<KroneckerBlock>& blocks, ConstVectorRef b,
                              double damping) {
  KfacWorkspace ws;
  SolveResult r;
  kfac_solve(blocks, b, damping, ws, r);
  return r;
}

}  // namespace fisherkit::solvers
