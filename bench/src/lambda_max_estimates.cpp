#include "lambda_max_estimates.hpp"

#include <fisherkit/fisher/fisher_operator.hpp>
#include <fisherkit/solvers/lanczos.hpp>
#include <fisherkit/solvers/power_iteration.hpp>
#include <fisherkit/solvers/rayleigh_ascent.hpp>

#include <random>

namespace fisherkit::bench {

namespace {

// One engine per (run seed, update, estimator): a replay of the log redraws the same starts,
// whatever subset of updates it compares.
std::mt19937_64 engine_for(std::uint64_t seed, std::int64_t update, std::uint64_t estimator) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(update),
                    static_cast<std::uint32_t>(static_cast<std::uint64_t>(update) >> 32),
                    static_cast<std::uint32_t>(estimator)};
  return std::mt19937_64(seq);
}

// F in its own eigenbasis, diag(λ): orthogonally similar to F, so an estimator's iterates on it
// are its iterates on F rotated by the eigenvectors (a rotated standard-normal start is again
// standard normal), at O(p) per product instead of one JVP and one VJP.
class EigenbasisOperator {
 public:
  explicit EigenbasisOperator(const Eigen::VectorXd& lambda) : lambda_(&lambda) {}
  Eigen::Index size() const { return lambda_->size(); }
  void apply(solvers::ConstVectorRef x, solvers::VectorRef y) const {
    y = lambda_->cwiseProduct(x);
  }

 private:
  const Eigen::VectorXd* lambda_;
};

}  // namespace

EigenMetrics estimate_lambda_max(const FisherSystem& s, const ReferenceStep& ref,
                                 const StudyOptions& o) {
  // The undamped F, matrix-free: power iteration and Lanczos pay in Fisher products.
  const fisher::FisherOperator op(s.net, s.theta, s.states, s.beta);
  EigenMetrics e;
  e.damping = s.damping;
  e.lambda_max_exact = ref.lambda_max;
  e.exact_step_norm = ref.x.norm();

  auto power_engine = engine_for(o.seed, s.update, 1);
  const solvers::EigenvalueEstimate power = solvers::power_iteration(
      op, power_engine, solvers::PowerIterationOptions{o.power_tolerance, o.power_maxit});
  e.lambda_max_power = power.value;
  e.power_operator_applications = power.operator_applications;

  auto lanczos_engine = engine_for(o.seed, s.update, 2);
  const solvers::LanczosResult lanczos = solvers::lanczos(
      op, lanczos_engine, solvers::LanczosOptions{o.lanczos_tolerance, o.lanczos_maxit});
  e.lambda_max_lanczos = lanczos.lambda_max;
  e.lanczos_operator_applications = lanczos.operator_applications;

  // The Appendix C ascent takes thousands of steps where Lanczos takes tens: it runs on F in its
  // eigenbasis (see EigenbasisOperator), which gives the same estimate and the same count of
  // operator applications as on F, at a cost the study can afford at every update.
  auto paper_engine = engine_for(o.seed, s.update, 3);
  const EigenbasisOperator diagonal(ref.eigenvalues);
  const solvers::EigenvalueEstimate paper = solvers::rayleigh_ascent(
      diagonal, paper_engine,
      solvers::RayleighAscentOptions{o.paper_learning_rate, o.paper_max_steps, o.paper_stop});
  e.lambda_max_paper = paper.value;
  e.paper_operator_applications = paper.operator_applications;
  return e;
}

}  // namespace fisherkit::bench
