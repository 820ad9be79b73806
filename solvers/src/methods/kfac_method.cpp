// K-FAC (kfac.hpp) on the source's Kronecker factors: the standard approximate natural gradient,
// block-diagonal over the blocks the source gives (a network's layers), each block inverted
// through two small Cholesky factorisations instead of the p × p system.
#include "fisherkit/solvers/kfac.hpp"

#include "fisherkit/solvers/detail/exact_checks.hpp"
#include "fisherkit/solvers/solve_method.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fisherkit::solvers {

double kfac_pi(const Matrix& a, const Matrix& g) {
  const double ta = a.trace() / static_cast<double>(a.rows());
  const double tg = g.trace() / static_cast<double>(g.rows());
  if (!(ta > 0) || !(tg > 0))
    throw std::invalid_argument("kfac_pi: both factors need a positive trace, got tr a / dim a = " +
                                detail::format(ta) + " and tr g / dim g = " + detail::format(tg));
  return std::sqrt(ta / tg);
}

namespace {

// The blocks must tile x: every entry in exactly one block (a source that breaks this is wrong,
// not its system ill-conditioned).
void check_blocks(const std::vector<KroneckerBlock>& blocks, Eigen::Index n,
                  std::vector<char>& covered) {
  covered.assign(static_cast<std::size_t>(n), 0);
  Eigen::Index count = 0;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const KroneckerBlock& blk = blocks[k];
    const std::string which = "kfac: block " + std::to_string(k);
    if (blk.a.rows() != blk.a.cols() || blk.g.rows() != blk.g.cols())
      throw std::invalid_argument(
          which + ": its factors must be square, got a " + std::to_string(blk.a.rows()) + " x " +
          std::to_string(blk.a.cols()) + " and g " + std::to_string(blk.g.rows()) + " x " +
          std::to_string(blk.g.cols()));
    const Eigen::Index size = blk.a.rows() * blk.g.rows();
    if (static_cast<Eigen::Index>(blk.index.size()) != size)
      throw std::invalid_argument(which + ": its index map has " +
                                  std::to_string(blk.index.size()) + " entries, expected " +
                                  std::to_string(size) + " (dim g x dim a)");
    for (Eigen::Index i : blk.index) {
      if (i < 0 || i >= n)
        throw std::invalid_argument(which + ": index " + std::to_string(i) +
                                    " is outside the system of size " + std::to_string(n));
      if (covered[static_cast<std::size_t>(i)]++)
        throw std::invalid_argument(which + ": unknown " + std::to_string(i) +
                                    " is in more than one block");
    }
    count += size;
  }
  if (count != n)
    throw std::invalid_argument("kfac: the blocks cover " + std::to_string(count) + " of the " +
                                std::to_string(n) + " unknowns");
}

// Factorises m + shift I; false when a pivot is at or below n · eps · max|m + shift I|, where
// the solve would amplify rounding into garbage (dense_cholesky.hpp's rule).
bool factorise(const Matrix& m, double shift, Matrix& shifted, Eigen::LLT<Matrix>& llt) {
  shifted = m;
  shifted.diagonal().array() += shift;
  const double tol = detail::pivot_tolerance(shifted.rows(), shifted.cwiseAbs().maxCoeff());
  llt.compute(shifted);
  return llt.info() == Eigen::Success &&
         llt.matrixLLT().diagonal().array().square().minCoeff() > tol;
}

}  // namespace

void kfac_solve(const std::vector<KroneckerBlock>& blocks, ConstVectorRef b, double damping,
                KfacWorkspace& ws, SolveResult& result) {
  const detail::Stopwatch clock;
  detail::require_damping(damping, "kfac");
  const Eigen::Index n = b.size();
  check_blocks(blocks, n, ws.covered);
  result.stats = SolveStats{};
  auto finish = [&](Status s, std::string message) {
    if (!found_solution(s)) result.x.setConstant(n, std::numeric_limits<double>::quiet_NaN());
    result.status = s;
    result.message = std::move(message);
    if (found_solution(s)) result.stats.xnorm = result.x.norm();
    result.stats.seconds = clock.seconds();
  };
  if (!b.allFinite()) return finish(Status::non_finite, "kfac: b has a non-finite entry");
  for (std::size_t k = 0; k < blocks.size(); ++k)
    if (!blocks[k].a.allFinite() || !blocks[k].g.allFinite())
      return finish(Status::non_finite,
                    "kfac: the factors of block " + std::to_string(k) + " have a non-finite entry");
  if (b.isZero(0)) {
    result.x.setZero(n);
    result.stats.true_residual_norm = 0;
    return finish(Status::zero_rhs, "b = 0: x = 0");
  }

  const std::size_t nb = blocks.size();
  ws.a.resize(nb);
  ws.g.resize(nb);
  ws.shifted.resize(nb);
  ws.v.resize(nb);
  result.x.resize(n);
  const double root_d = std::sqrt(damping);
  for (std::size_t k = 0; k < nb; ++k) {
    const KroneckerBlock& blk = blocks[k];
    const Eigen::Index r = blk.g.rows();
    const Eigen::Index c = blk.a.rows();
    if (r == 0 || c == 0) continue;
    Matrix& v = ws.v[k];
    v.resize(r, c);
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i) v(i, j) = b[blk.index[i + j * r]];
    const double ta = blk.a.trace();
    const double tg = blk.g.trace();
    const std::string which = "kfac: block " + std::to_string(k);
    if (ta < 0 || tg < 0)
      return finish(Status::not_positive_definite,
                    which + ": a factor has a negative trace (not positive semidefinite)");
    if (ta == 0 || tg == 0) {
      // A PSD factor of zero trace is zero: the model's block is 0 and (0 + d I)⁻¹ is 1/d.
      if (damping == 0)
        return finish(Status::not_positive_definite,
                      which + ": a factor is zero, so the model's block is singular at d = 0");
      v /= damping;
    } else {
      const double pi = std::sqrt((ta / static_cast<double>(c)) / (tg / static_cast<double>(r)));
      if (!factorise(blk.a, pi * root_d, ws.shifted[k], ws.a[k]))
        return finish(Status::not_positive_definite,
                      which +
                          ": a + pi sqrt(d) I is not positive definite (a pivot is at the "
                          "rounding level of its largest entry)");
      if (!factorise(blk.g, root_d / pi, ws.shifted[k], ws.g[k]))
        return finish(Status::not_positive_definite,
                      which +
                          ": g + (sqrt(d) / pi) I is not positive definite (a pivot is at "
                          "the rounding level of its largest entry)");
      // V ← (g + (√d/π) I)⁻¹ V (a + π√d I)⁻¹: the rows through g, then (a being symmetric) the
      // columns through a, as Vᵀ ← (a + π√d I)⁻¹ Vᵀ in place.
      ws.g[k].solveInPlace(v);
      ws.a[k].solveInPlace(v.transpose());
    }
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i) result.x[blk.index[i + j * r]] = v(i, j);
  }
  finish(Status::approximate,
         "kfac: x solves the Kronecker-factored model with factored damping (Martens & Grosse "
         "2015), not A + d I itself");
}

namespace {

class KfacMethod final : public SolveMethod {
 public:
  KfacMethod(const MethodInfo& info, bool verify) : SolveMethod(info), verify_(verify) {}
  void solve(SystemSource& system, ConstVectorRef b, double damping, SolveResult& result) override {
    const detail::Stopwatch clock;
    choose_input(system);
    detail::require_size(b.size(), system.size(), "kfac", "the right-hand side b");
    system.kronecker_factors(blocks_);
    kfac_solve(blocks_, b, damping, ws_, result);
    // How far the model's step is from solving A + d I: one product, as the Krylov exit check.
    if (verify_ && result.status == Status::approximate) {
      residual_.resize(b.size());
      system.apply(result.x, residual_);
      residual_ = b - residual_ - damping * result.x;
      result.stats.true_residual_norm = residual_.norm();
      result.stats.rnorm = result.stats.true_residual_norm;
      result.stats.operator_applications = 1;
    }
    result.stats.seconds = clock.seconds();
  }

 private:
  bool verify_;
  std::vector<KroneckerBlock> blocks_;
  KfacWorkspace ws_;
  Vector residual_;
};

}  // namespace

extern constinit const MethodInfo kfac_method{
    "kfac",
    "K-FAC (Martens & Grosse 2015): block-diagonal Kronecker-factored model of A, factored "
    "damping; approximate (needs a network's layer factors)",
    {Input::kronecker},
    /*exact=*/false,
    /*singular_ok=*/false,
    /*needs_positive_damping=*/false,
    [](const MethodSettings& s) -> std::unique_ptr<SolveMethod> {
      return std::make_unique<KfacMethod>(kfac_method, s.verify_at_exit);
    },
    /*approximate=*/true};

}  // namespace fisherkit::solvers
