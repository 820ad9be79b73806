// MINRES-QLP and CG on the Fisher-like operator v ↦ (1/m) Jᵀ(J v) (explicit J) at the paper's
// sizes: full solves over a damping grid (iterations, operator applications, relative residual,
// angle to the exact Woodbury step), the cost of one iteration against one bare operator
// application, and the same per-iteration cost for Eigen's MINRES and ConjugateGradient driven
// matrix-free through the same operator.
#include "fisher_like.hpp"
#include "fisherkit/solvers/cg.hpp"
#include "fisherkit/solvers/minres_qlp.hpp"

#include <benchmark/benchmark.h>
#include <Eigen/IterativeLinearSolvers>
#include <unsupported/Eigen/IterativeSolvers>

#include <time.h>

#include <chrono>
#include <map>
#include <memory>

namespace fb = fisherkit::bench;
namespace fs = fisherkit::solvers;

// ---- Eigen matrix-free wrapper (the pattern of Eigen's doc/examples/matrixfree_cg.cpp) -------
class DampedFisherReplacement;
namespace Eigen::internal {
template <>
struct traits<DampedFisherReplacement> : public traits<Eigen::SparseMatrix<double>> {};
}  // namespace Eigen::internal

class DampedFisherReplacement : public Eigen::EigenBase<DampedFisherReplacement> {
 public:
  using Scalar = double;
  using RealScalar = double;
  using StorageIndex = int;
  enum {
    ColsAtCompileTime = Eigen::Dynamic,
    MaxColsAtCompileTime = Eigen::Dynamic,
    IsRowMajor = false
  };
  DampedFisherReplacement(const fb::FisherLikeOperator& op, double d)
      : op_(&op), d_(d), y_(op.size()) {}
  Eigen::Index rows() const { return op_->size(); }
  Eigen::Index cols() const { return op_->size(); }
  template <class Rhs>
  Eigen::Product<DampedFisherReplacement, Rhs, Eigen::AliasFreeProduct> operator*(
      const Eigen::MatrixBase<Rhs>& x) const {
    return Eigen::Product<DampedFisherReplacement, Rhs, Eigen::AliasFreeProduct>(*this,
                                                                                 x.derived());
  }
  // dst += alpha (F + d I) x
  template <class Dst, class Rhs>
  void add_product(Dst& dst, const Rhs& x, double alpha) const {
    op_->apply(x, y_);
    dst += alpha * (y_ + d_ * x);
  }

 private:
  const fb::FisherLikeOperator* op_;
  double d_;
  mutable fs::Vector y_;
};

namespace Eigen::internal {
template <class Rhs>
struct generic_product_impl<DampedFisherReplacement, Rhs, SparseShape, DenseShape, GemvProduct>
    : generic_product_impl_base<DampedFisherReplacement, Rhs,
                                generic_product_impl<DampedFisherReplacement, Rhs>> {
  using Scalar = typename Product<DampedFisherReplacement, Rhs>::Scalar;
  template <class Dest>
  static void scaleAndAddTo(Dest& dst, const DampedFisherReplacement& lhs, const Rhs& rhs,
                            const Scalar& alpha) {
    lhs.add_product(dst, rhs, alpha);
  }
};
}  // namespace Eigen::internal

namespace {

// The machine is shared: compare CPU time of this thread, not wall time, for the cost ratios.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// ---- problems, built once per size ----------------------------------------------------------
struct Problem {
  fb::FisherLikeProblem data;
  std::unique_ptr<fb::FisherLikeOperator> op;
  std::unique_ptr<fb::ExactFisherStep> exact;
  double op_seconds = 0;  // one bare operator application (thread CPU time)
};

Problem& problem(Eigen::Index p) {
  static std::map<Eigen::Index, std::unique_ptr<Problem>> cache;
  auto& slot = cache[p];
  if (!slot) {
    slot = std::make_unique<Problem>();
    std::mt19937_64 rng(20181203 + static_cast<std::uint64_t>(p));
    slot->data = fb::make_fisher_like(fb::paper_rows_for(p), p, rng);
    slot->op = std::make_unique<fb::FisherLikeOperator>(slot->data.J);
    slot->exact = std::make_unique<fb::ExactFisherStep>(slot->data.J);
    fs::Vector y(p);
    const int reps = p > 10000 ? 10 : (p > 1000 ? 200 : 4000);
    slot->op->apply(slot->data.g, y);
    const double t0 = thread_cpu_seconds();
    for (int i = 0; i < reps; ++i) slot->op->apply(slot->data.g, y);
    slot->op_seconds = (thread_cpu_seconds() - t0) / reps;
  }
  return *slot;
}

constexpr double kDampings[] = {1e-3, 1e-2, 1e-1};
constexpr int kFixedIterations = 40;

void report_solve(benchmark::State& state, Problem& pr, const fs::SolveResult& r, double d) {
  const fs::Vector x_exact = pr.exact->solve(pr.data.g, d);
  fs::Vector y(pr.data.g.size());
  pr.op->apply(r.x, y);
  state.counters["damping"] = d;
  state.counters["iterations"] = r.stats.iterations;
  state.counters["operator_applications"] = static_cast<double>(r.stats.operator_applications);
  state.counters["relative_residual"] = (pr.data.g - y - d * r.x).norm() / pr.data.g.norm();
  state.counters["angle_to_exact_rad"] = fb::angle_between(r.x, x_exact);
  state.counters["relative_error"] = (r.x - x_exact).norm() / x_exact.norm();
  state.SetLabel(std::string(fs::to_string(r.status)));
}

// ---- full solves over the damping grid -------------------------------------------------------
void BM_MinresQlpSolve(benchmark::State& state) {
  Problem& pr = problem(state.range(0));
  const double d = kDampings[state.range(1)];
  fs::MinresQlpOptions opt;
  opt.damping = d;
  opt.rtol = 1e-8;
  fs::MinresQlpWorkspace ws;
  fs::SolveResult r;
  for (auto _ : state) fs::minres_qlp(*pr.op, pr.data.g, opt, ws, r);
  if (!r.ok()) state.SkipWithError(r.message.c_str());
  report_solve(state, pr, r, d);
}

void BM_CgSolve(benchmark::State& state) {
  Problem& pr = problem(state.range(0));
  const double d = kDampings[state.range(1)];
  fs::CgOptions opt;
  opt.damping = d;
  opt.rtol = 1e-8;
  fs::CgWorkspace ws;
  fs::SolveResult r;
  for (auto _ : state) fs::cg(*pr.op, pr.data.g, opt, ws, r);
  if (!r.ok()) state.SkipWithError(r.message.c_str());
  report_solve(state, pr, r, d);
}

// ---- cost of one iteration: a fixed number of iterations, no exit check -----------------------
// CPU time of `count` bare operator applications, measured right after each solve so that both
// see the same machine load (the cost ratio compares the two).
double bare_operator_seconds(const Problem& pr, int count, fs::Vector& y) {
  const double t0 = thread_cpu_seconds();
  for (int i = 0; i < count; ++i) pr.op->apply(pr.data.g, y);
  benchmark::DoNotOptimize(y.data());
  return thread_cpu_seconds() - t0;
}

// Runs `solve_once` (which returns its iteration count) in the benchmark loop and reports its CPU
// time per iteration beside that of the bare operator product over as many applications.
template <class SolveOnce>
void time_per_iteration(benchmark::State& state, Problem& pr, SolveOnce solve_once) {
  double seconds = 0, op_seconds = 0;
  int iterations = 0;
  fs::Vector y(pr.data.g.size());
  for (auto _ : state) {
    const double t0 = thread_cpu_seconds();
    const int done = solve_once();
    seconds += thread_cpu_seconds() - t0;
    iterations += done;
    op_seconds += bare_operator_seconds(pr, done, y);
  }
  state.counters["iterations"] = iterations;
  state.counters["cpu_seconds_per_iteration"] = seconds / iterations;
  state.counters["operator_cpu_seconds"] = op_seconds / iterations;
  state.counters["per_iteration_over_operator"] = seconds / op_seconds;
}

void BM_BareOperator(benchmark::State& state) {
  Problem& pr = problem(state.range(0));
  fs::Vector y(pr.data.g.size());
  for (auto _ : state) {
    pr.op->apply(pr.data.g, y);
    benchmark::DoNotOptimize(y.data());
  }
}

void BM_MinresQlpPerIteration(benchmark::State& state) {
  Problem& pr = problem(state.range(0));
  fs::MinresQlpOptions opt;
  opt.damping = 1e-2;
  opt.rtol = 0;  // never met: exactly maxit iterations
  opt.maxit = kFixedIterations;
  opt.verify_at_exit = false;
  opt.trancond = state.range(1) ? 1.0 : 1e300;  // 1: QLP iterations, 0: MINRES iterations
  fs::MinresQlpWorkspace ws;
  fs::SolveResult r;
  time_per_iteration(state, pr, [&] {
    fs::minres_qlp(*pr.op, pr.data.g, opt, ws, r);
    return r.stats.iterations;
  });
  if (r.status != fs::Status::max_iterations) state.SkipWithError(r.message.c_str());
}

void BM_CgPerIteration(benchmark::State& state) {
  Problem& pr = problem(state.range(0));
  fs::CgOptions opt;
  opt.damping = 1e-2;
  opt.rtol = 0;
  opt.maxit = kFixedIterations;
  opt.verify_at_exit = false;
  fs::CgWorkspace ws;
  fs::SolveResult r;
  time_per_iteration(state, pr, [&] {
    fs::cg(*pr.op, pr.data.g, opt, ws, r);
    return r.stats.iterations;
  });
  if (r.status != fs::Status::max_iterations) state.SkipWithError(r.message.c_str());
}

template <class Solver>
void eigen_per_iteration(benchmark::State& state) {
  Problem& pr = problem(state.range(0));
  const DampedFisherReplacement a(*pr.op, 1e-2);
  Solver solver;
  solver.setTolerance(0.0);
  solver.setMaxIterations(kFixedIterations);
  solver.compute(a);
  fs::Vector x(pr.data.g.size());
  time_per_iteration(state, pr, [&] {
    x = solver.solve(pr.data.g);
    benchmark::DoNotOptimize(x.data());
    return static_cast<int>(solver.iterations());
  });
}

void BM_EigenMinresPerIteration(benchmark::State& state) {
  eigen_per_iteration<Eigen::MINRES<DampedFisherReplacement, Eigen::Lower | Eigen::Upper,
                                    Eigen::IdentityPreconditioner>>(state);
}

void BM_EigenCgPerIteration(benchmark::State& state) {
  eigen_per_iteration<Eigen::ConjugateGradient<DampedFisherReplacement, Eigen::Lower | Eigen::Upper,
                                               Eigen::IdentityPreconditioner>>(state);
}

void SolveGrid(benchmark::internal::Benchmark* b) {
  b->ArgNames({"p", "damping_index"})->Unit(benchmark::kMillisecond);
  b->ArgsProduct({{450, 4803, 35716}, {0, 1, 2}});
}

void CostSizes(benchmark::internal::Benchmark* b) {
  b->ArgName("p")->Arg(450)->Arg(4803)->Unit(benchmark::kMicrosecond)->MinTime(0.3);
}

}  // namespace

BENCHMARK(BM_MinresQlpSolve)->Apply(SolveGrid)->Iterations(1);
BENCHMARK(BM_CgSolve)->Apply(SolveGrid)->Iterations(1);
BENCHMARK(BM_BareOperator)->Apply(CostSizes);
BENCHMARK(BM_MinresQlpPerIteration)
    ->ArgNames({"p", "qlp"})
    ->ArgsProduct({{450, 4803}, {0, 1}})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.3);
BENCHMARK(BM_CgPerIteration)->Apply(CostSizes);
BENCHMARK(BM_EigenMinresPerIteration)->Apply(CostSizes);
BENCHMARK(BM_EigenCgPerIteration)->Apply(CostSizes);
