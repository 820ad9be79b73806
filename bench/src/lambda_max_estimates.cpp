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

}  // namespace

EigenMetrics estimate_lambda_max(const FisherSystem& s, const ReferenceStep& ref,
                                 const StudyOptions& o) {
  // The undamped F, matrix-free: every estimator pays in Fisher products, as the paper's did.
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

  auto paper_engine = engine_for(o.seed, s.update, 3);
  const solvers::EigenvalueEstimate paper = solvers::rayleigh_ascent(
      op, paper_engine,
      solvers::RayleighAscentOptions{o.paper_learning_rate, o.paper_max_steps, o.paper_stop});
  e.lambda_max_paper = paper.value;
  e.paper_operator_applications = paper.operator_applications;
  return e;
}

}  // namespace fisherkit::bench
