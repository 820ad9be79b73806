// bench_exact (part of bench_solvers): the exact methods on Fisher-like problems at the paper's
// sizes, over a damping grid. Dense Cholesky runs at several p so its O(p³) time can be fitted
// (t = c p³, least squares over the measured sizes) and extrapolated to p = 35716, where only the
// Woodbury / Gram solve (m = 512) is feasible.
#include "fisher_like.hpp"

#include "fisherkit/solvers/cholmod_cholesky.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"
#include "fisherkit/solvers/gauss_jordan.hpp"
#include "fisherkit/solvers/lanczos.hpp"
#include "fisherkit/solvers/power_iteration.hpp"
#include "fisherkit/solvers/rayleigh_ascent.hpp"
#include "fisherkit/solvers/symmetric_eigen.hpp"
#include "fisherkit/solvers/woodbury.hpp"

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <utility>

namespace fb = fisherkit::bench;
namespace fs = fisherkit::solvers;
using fs::Matrix;
using fs::Vector;

namespace {

// m for a p: the paper's pairs, else 384 (the sizes between the paper's, for the p³ fit).
Eigen::Index rows_for(Eigen::Index p) {
  for (const auto& s : fb::kPaperSizes)
    if (s.p == p) return s.m;
  return 384;
}

// One seeded problem per p, built once and shared by every benchmark (with its explicit Fisher
// matrix, formed only where a dense method needs it).
struct Problem {
  fb::FisherLikeProblem data;
  std::unique_ptr<fb::ExactFisherStep> exact;
  Matrix fisher;  // (1/m) JᵀJ, undamped; empty until needed
  double lambda_max = 0;
};

Problem& problem(Eigen::Index p, bool dense) {
  static std::map<Eigen::Index, Problem> cache;
  auto [it, inserted] = cache.try_emplace(p);
  Problem& pr = it->second;
  if (inserted) {
    std::mt19937_64 rng(20180319 + static_cast<std::uint64_t>(p));
    pr.data = fb::make_fisher_like(rows_for(p), p, rng);
    pr.exact = std::make_unique<fb::ExactFisherStep>(pr.data.J);
    // λmax((1/m) JᵀJ) = λmax((1/m) J Jᵀ), an m × m problem.
    const Matrix gram = pr.data.J * pr.data.J.transpose() / static_cast<double>(pr.data.rows());
    pr.lambda_max = fs::SymmetricEigen(gram).lambda_max();
  }
  if (dense && pr.fisher.size() == 0) {
    pr.fisher.setZero(p, p);
    pr.fisher.selfadjointView<Eigen::Lower>().rankUpdate(pr.data.J.transpose(),
                                                         1.0 / static_cast<double>(pr.data.rows()));
    pr.fisher.triangularView<Eigen::StrictlyUpper>() = pr.fisher.transpose();
  }
  return pr;
}

double damping_of(const benchmark::State& state) {
  return std::pow(10.0, -static_cast<double>(state.range(1)));
}

void report(benchmark::State& state, const Problem& pr, const fs::SolveResult& r, double d) {
  if (!r.ok()) {
    state.SkipWithError(("solver failed: " + r.message).c_str());
    return;
  }
  const Vector x_exact = pr.exact->solve(pr.data.g, d);
  fb::FisherLikeOperator op(pr.data.J);
  Vector y(pr.data.cols());
  op.apply(r.x, y);
  state.counters["p"] = static_cast<double>(pr.data.cols());
  state.counters["m"] = static_cast<double>(pr.data.rows());
  state.counters["damping"] = d;
  state.counters["relative_residual"] = (pr.data.g - y - d * r.x).norm() / pr.data.g.norm();
  state.counters["relative_error"] = (r.x - x_exact).norm() / x_exact.norm();
  state.counters["angle_to_exact_rad"] = fb::angle_between(r.x, x_exact);
  state.counters["iterations"] = r.stats.iterations;
  state.counters["operator_applications"] = static_cast<double>(r.stats.operator_applications);
}

void BM_DenseCholesky(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), true);
  const double d = damping_of(state);
  fs::SolveResult r;
  for (auto _ : state) r = fs::dense_cholesky(pr.fisher, pr.data.g, d);
  report(state, pr, r, d);
}

void BM_GaussJordan(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), true);
  const double d = damping_of(state);
  fs::SolveResult r;
  for (auto _ : state) r = fs::gauss_jordan_solve(pr.fisher, pr.data.g, d);
  report(state, pr, r, d);
}

void BM_SymmetricEigen(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), true);
  const double d = damping_of(state);
  fs::SolveResult r;
  for (auto _ : state) r = fs::eigen_solve(pr.fisher, pr.data.g, d);
  report(state, pr, r, d);
}

// CHOLMOD from J: the one symbolic analysis is outside the timed loop (it serves every damping
// value); each iteration is one numeric factorisation of (1/m) JᵀJ + d I and one solve.
void BM_CholmodFactor(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), false);
  const double d = damping_of(state);
  auto chol = fs::CholmodCholesky::from_factor(pr.data.J);
  fs::SolveResult r;
  int k = 0;
  for (auto _ : state) {
    // Alternate between d and the same d scaled by (1 + 2⁻⁴⁰) so every iteration refactorises.
    r = chol.solve(pr.data.g, (k++ % 2 == 0) ? d : d * (1 + 0x1p-40));
  }
  report(state, pr, r, d);
  state.counters["analysis_seconds"] = chol.analysis_seconds();
}

// J with a precomputed Gram matrix, as the fisher library supplies it (computed layer by layer).
struct PrecomputedGramFactor {
  const Matrix* j;
  const Matrix* g;
  Eigen::Index rows() const { return j->rows(); }
  Eigen::Index cols() const { return j->cols(); }
  void multiply(fs::ConstVectorRef v, fs::VectorRef u) const { u.noalias() = (*j) * v; }
  void multiply_transpose(fs::ConstVectorRef u, fs::VectorRef v) const {
    v.noalias() = j->transpose() * u;
  }
  void gram(Matrix& out) const { out = *g; }
};

// Woodbury with the Gram matrix given: per iteration one m × m Cholesky, one J v, one Jᵀ u.
void BM_WoodburySolve(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), false);
  const double d = damping_of(state);
  const Matrix gram = pr.data.J * pr.data.J.transpose();
  const PrecomputedGramFactor factor{&pr.data.J, &gram};
  fs::SolveResult r;
  for (auto _ : state) r = fs::woodbury_solve(factor, pr.data.g, d);
  report(state, pr, r, d);
}

// Woodbury from an explicit J, the Gram matrix J Jᵀ (m² p flops) included in the time.
void BM_WoodburyWithGram(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), false);
  const double d = damping_of(state);
  const fs::DenseFactor factor(pr.data.J);
  fs::SolveResult r;
  for (auto _ : state) r = fs::woodbury_solve(factor, pr.data.g, d);
  report(state, pr, r, d);
}

template <class Estimate>
void report_lambda(benchmark::State& state, const Problem& pr, double value, bool converged,
                   std::int64_t applications, int iterations) {
  state.counters["p"] = static_cast<double>(pr.data.cols());
  state.counters["lambda_max_exact"] = pr.lambda_max;
  state.counters["relative_error"] = std::abs(value - pr.lambda_max) / pr.lambda_max;
  state.counters["converged"] = converged ? 1 : 0;
  state.counters["operator_applications"] = static_cast<double>(applications);
  state.counters["iterations"] = iterations;
}

void BM_PowerIteration(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), false);
  const fb::FisherLikeOperator op(pr.data.J);
  fs::EigenvalueEstimate e;
  for (auto _ : state) {
    std::mt19937_64 engine(1);
    e = fs::power_iteration(op, engine, {1e-6, 10000});
  }
  report_lambda<fs::EigenvalueEstimate>(state, pr, e.value, e.converged, e.operator_applications,
                                        e.iterations);
}

void BM_Lanczos(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), false);
  const fb::FisherLikeOperator op(pr.data.J);
  fs::LanczosResult l;
  fs::LanczosOptions options;
  options.tolerance = 1e-8;
  for (auto _ : state) {
    std::mt19937_64 engine(1);
    l = fs::lanczos(op, engine, options);
  }
  // λmin of a rank-m Fisher matrix is 0 and converges slowly; λmax is what the study needs.
  report_lambda<fs::LanczosResult>(state, pr, l.lambda_max, l.converged, l.operator_applications,
                                   l.iterations);
  state.counters["lambda_max_residual_bound"] = l.lambda_max_residual;
}

void BM_RayleighAscent(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), false);
  const fb::FisherLikeOperator op(pr.data.J);
  fs::EigenvalueEstimate e;
  for (auto _ : state) {
    std::mt19937_64 engine(1);
    e = fs::rayleigh_ascent(op, engine);
  }
  report_lambda<fs::EigenvalueEstimate>(state, pr, e.value, e.converged, e.operator_applications,
                                        e.iterations);
}

// Arguments: {p, -log10(d)}.
void DampingGrid(benchmark::internal::Benchmark* b, std::initializer_list<int> sizes) {
  b->ArgNames({"p", "neglog10_d"})->Unit(benchmark::kMillisecond);
  for (int p : sizes)
    for (int e : {4, 2, 0}) b->Args({p, e});
}

}  // namespace

BENCHMARK(BM_DenseCholesky)
    ->ArgNames({"p", "neglog10_d"})
    ->Unit(benchmark::kMillisecond)
    ->Args({450, 4})
    ->Args({450, 2})
    ->Args({450, 0})
    ->Args({1000, 2})
    ->Args({2000, 2})
    ->Args({4803, 4})
    ->Args({4803, 2})
    ->Args({4803, 0})
    ->MinTime(0.5);
BENCHMARK(BM_GaussJordan)
    ->ArgNames({"p", "neglog10_d"})
    ->Unit(benchmark::kMillisecond)
    ->Args({450, 4})
    ->Args({450, 2})
    ->Args({450, 0})
    ->Args({4803, 2})
    ->Iterations(1);
BENCHMARK(BM_SymmetricEigen)
    ->ArgNames({"p", "neglog10_d"})
    ->Unit(benchmark::kMillisecond)
    ->Args({450, 4})
    ->Args({450, 2})
    ->Args({450, 0})
    ->Iterations(2);
BENCHMARK(BM_CholmodFactor)->Apply([](auto* b) { DampingGrid(b, {450, 4803}); }) -> Iterations(2);
BENCHMARK(BM_WoodburySolve)->Apply([](auto* b) { DampingGrid(b, {450, 4803, 35716}); });
BENCHMARK(BM_WoodburyWithGram)->Apply([](auto* b) {
                                DampingGrid(b, {450, 4803, 35716});
                              }) -> Iterations(2);
BENCHMARK(BM_PowerIteration)
    ->ArgNames({"p"})
    ->Arg(450)
    ->Arg(4803)
    ->Arg(35716)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_Lanczos)
    ->ArgNames({"p"})
    ->Arg(450)
    ->Arg(4803)
    ->Arg(35716)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_RayleighAscent)
    ->ArgNames({"p"})
    ->Arg(450)
    ->Arg(4803)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
