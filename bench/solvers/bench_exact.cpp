// bench_exact (part of bench_solvers): the exact methods on Fisher-like problems at the paper's
// sizes, over a damping grid. Dense Cholesky runs at several p so its O(p³) time can be fitted
// (t = c p³, least squares over the measured sizes) and extrapolated to p = 35716, where only the
// Woodbury / Gram solve (m = 512) is feasible.
//
// The dense methods also report their rate: "GFlops", the method's nominal flop count over the
// median time of one call (the whole call: copies and checks included), and "of_dgemm", that
// rate as a fraction of dgemm's at p × p × p on the same BLAS threads, measured in the same
// process (BM_Dgemm, or on first use) — how close each method runs to the machine's GEMM speed.
// On one BLAS thread the time is the calling thread's CPU time, which a descheduling on the shared
// machine does not inflate; on several it is wall time (counter "cpu_timed" says which).
#include "fisher_like.hpp"

#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/cholmod_cholesky.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"
#include "fisherkit/solvers/gauss_jordan.hpp"
#include "fisherkit/solvers/lanczos.hpp"
#include "fisherkit/solvers/lapack_inverse.hpp"
#include "fisherkit/solvers/power_iteration.hpp"
#include "fisherkit/solvers/rayleigh_ascent.hpp"
#include "fisherkit/solvers/symmetric_eigen.hpp"
#include "fisherkit/solvers/symmetric_product.hpp"
#include "fisherkit/solvers/woodbury.hpp"

#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <utility>
#include <vector>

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
    fs::scaled_jtj(pr.data.J, 1.0 / static_cast<double>(pr.data.rows()), pr.fisher);
  }
  return pr;
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The time of f(), once per call, with the median of the calls kept: one call descheduled on the
// shared machine does not move it. Thread CPU time when BLAS runs on this thread alone (then all
// the work is this thread's), wall time otherwise.
class CallTimer {
 public:
  CallTimer() : cpu_(fs::blas_threads() == 1) {}
  template <class F>
  void time(F&& f) {
    if (cpu_) {
      const double start = thread_cpu_seconds();
      f();
      seconds_.push_back(thread_cpu_seconds() - start);
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    f();
    seconds_.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  bool cpu_timed() const { return cpu_; }
  double median() const {
    std::vector<double> s = seconds_;
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2), s.end());
    return s[s.size() / 2];
  }

 private:
  bool cpu_;
  std::vector<double> seconds_;
};

double gemm_flops(Eigen::Index p) {
  return 2.0 * static_cast<double>(p) * static_cast<double>(p) * static_cast<double>(p);
}

// dgemm's GFlop/s at p × p × p, kept per p for this process: BM_Dgemm's measurement when it ran,
// else three calls timed on first use.
std::map<Eigen::Index, double>& dgemm_rates() {
  static std::map<Eigen::Index, double> rates;
  return rates;
}

struct GemmOperands {
  Matrix a, b, c;
  explicit GemmOperands(Eigen::Index p)
      : a(Matrix::Random(p, p)), b(Matrix::Random(p, p)), c(Matrix::Zero(p, p)) {}
  void run() { fs::blas::gemm(fs::blas::Op::none, fs::blas::Op::none, 1.0, a, b, 0.0, c); }
};

double dgemm_gflops(Eigen::Index p) {
  auto& rates = dgemm_rates();
  if (const auto it = rates.find(p); it != rates.end()) return it->second;
  GemmOperands g(p);
  g.run();  // warm up: OpenBLAS's buffers, the pages of c
  CallTimer timer;
  for (int i = 0; i < 3; ++i) timer.time([&] { g.run(); });
  return rates[p] = gemm_flops(p) / timer.median() / 1e9;
}

void rate_counters(benchmark::State& state, Eigen::Index p, double flops, const CallTimer& t) {
  const double gflops = flops / t.median() / 1e9;
  state.counters["GFlops"] = gflops;
  state.counters["of_dgemm"] = gflops / dgemm_gflops(p);
  state.counters["blas_threads"] = fs::blas_threads();
  state.counters["cpu_timed"] = t.cpu_timed() ? 1 : 0;
}

double cube(Eigen::Index p) {
  return static_cast<double>(p) * static_cast<double>(p) * static_cast<double>(p);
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

// The reference rate: C = A B at p × p × p (2p³ flops).
void BM_Dgemm(benchmark::State& state) {
  const Eigen::Index p = state.range(0);
  GemmOperands g(p);
  g.run();
  CallTimer timer;
  for (auto _ : state) {
    timer.time([&] { g.run(); });
    benchmark::DoNotOptimize(g.c.data());
  }
  dgemm_rates()[p] = gemm_flops(p) / timer.median() / 1e9;
  state.counters["p"] = static_cast<double>(p);
  rate_counters(state, p, gemm_flops(p), timer);
}

// Factorisation p³/3 (the two triangular solves, 2p², are left out). One DenseCholesky is kept,
// as the cholesky method keeps it, so the factor's memory is faulted in before the timed calls.
void BM_DenseCholesky(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), true);
  const double d = damping_of(state);
  fs::DenseCholesky chol(pr.fisher, d);
  fs::SolveResult r;
  CallTimer timer;
  for (auto _ : state) {
    timer.time([&] {
      chol.factorize(pr.fisher, d);
      r = chol.solve(pr.data.g);
    });
  }
  report(state, pr, r, d);
  rate_counters(state, pr.data.cols(), cube(pr.data.cols()) / 3, timer);
}

// Both inverses are 2p³: Gauss-Jordan's elimination, or dgetrf's 2p³/3 and dgetri's 4p³/3. The
// inverse's storage is kept across calls, as the registry's methods keep it (and faulted in by
// one untimed call first).
template <class Solve>
void inverse_benchmark(benchmark::State& state, Solve solve) {
  const Problem& pr = problem(state.range(0), true);
  const double d = damping_of(state);
  fs::InverseResult workspace;
  fs::SolveResult r = solve(pr.fisher, pr.data.g, d, workspace);
  CallTimer timer;
  for (auto _ : state) timer.time([&] { r = solve(pr.fisher, pr.data.g, d, workspace); });
  report(state, pr, r, d);
  rate_counters(state, pr.data.cols(), 2 * cube(pr.data.cols()), timer);
}

void BM_GaussJordan(benchmark::State& state) {
  inverse_benchmark(state, [](const Matrix& a, fs::ConstVectorRef b, double d,
                              fs::InverseResult& w) { return fs::gauss_jordan_solve(a, b, d, w); });
}

void BM_LapackInverse(benchmark::State& state) {
  inverse_benchmark(state,
                    [](const Matrix& a, fs::ConstVectorRef b, double d, fs::InverseResult& w) {
                      return fs::lapack_inverse_solve(a, b, d, w);
                    });
}

// Nominal 10p³/3: the tridiagonal reduction (4p³/3) and the back-transformation of the
// eigenvectors (2p³); the divide and conquer's own work, which deflation makes data-dependent, is
// left out, so the rate is a lower bound.
void BM_SymmetricEigen(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), true);
  const double d = damping_of(state);
  fs::SolveResult r;
  CallTimer timer;
  for (auto _ : state) timer.time([&] { r = fs::eigen_solve(pr.fisher, pr.data.g, d); });
  report(state, pr, r, d);
  rate_counters(state, pr.data.cols(), 10 * cube(pr.data.cols()) / 3, timer);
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

// Woodbury from an explicit J, the Gram matrix J Jᵀ (m² p flops) included in the time; with the
// m × m Cholesky (m³/3) and the products J v, Jᵀ u (4mp) that is the nominal count.
void BM_WoodburyWithGram(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), false);
  const double d = damping_of(state);
  const fs::DenseFactor factor(pr.data.J);
  fs::SolveResult r;
  CallTimer timer;
  for (auto _ : state) timer.time([&] { r = fs::woodbury_solve(factor, pr.data.g, d); });
  report(state, pr, r, d);
  const auto m = static_cast<double>(pr.data.rows()), p = static_cast<double>(pr.data.cols());
  rate_counters(state, pr.data.rows(), m * m * p + m * m * m / 3 + 4 * m * p, timer);
}

// The explicit Fisher matrix (1/m) JᵀJ from J (dsyrk: p² m flops for the lower triangle, then
// mirrored): what the dense methods' sources build before they factorise. One untimed call
// first, so that F's memory is faulted in (0.6 s of fresh pages at p = 4803 on this machine,
// more than the product).
void BM_FisherFromJacobian(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), false);
  Matrix f;
  fs::scaled_jtj(pr.data.J, 1.0, f);
  CallTimer timer;
  for (auto _ : state) {
    timer.time([&] { fs::scaled_jtj(pr.data.J, 1.0 / static_cast<double>(pr.data.rows()), f); });
    benchmark::DoNotOptimize(f.data());
  }
  const auto m = static_cast<double>(pr.data.rows()), p = static_cast<double>(pr.data.cols());
  state.counters["p"] = p;
  state.counters["m"] = m;
  rate_counters(state, pr.data.cols(), p * p * m, timer);
}

// y = F x with the explicit symmetric F, four ways: Eigen's full GEMV (reads all p² entries),
// Eigen's selfadjointView<Lower>() product, BLAS dsymv and fisherkit's symmetric_product_lower
// (the last three read one triangle). The Krylov methods on an explicit matrix (fisher_solve's
// MatrixSystem) use the last, which is the fastest of them here.
void BM_DenseSymmetricProduct(benchmark::State& state) {
  const Problem& pr = problem(state.range(0), true);
  const Vector x = pr.data.g;
  Vector y(x.size());
  const int kind = static_cast<int>(state.range(1));
  for (auto _ : state) {
    switch (kind) {
      case 0: y.noalias() = pr.fisher * x; break;
      case 1: y.noalias() = pr.fisher.selfadjointView<Eigen::Lower>() * x; break;
      case 2: fs::blas::symv_lower(1.0, pr.fisher, x, 0.0, y); break;
      default: fs::symmetric_product_lower(pr.fisher, x, y); break;
    }
    benchmark::DoNotOptimize(y.data());
  }
  static const std::string ours = "fisherkit (" + std::string(fs::symmetric_product_kernel()) + ")";
  state.SetLabel(kind == 0   ? "eigen_full_gemv"
                 : kind == 1 ? "eigen_selfadjoint"
                 : kind == 2 ? "blas_dsymv"
                             : ours);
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

BENCHMARK(BM_Dgemm)->ArgName("p")->Arg(450)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_Dgemm)->ArgName("p")->Arg(4803)->Unit(benchmark::kMillisecond)->Iterations(3);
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
// The explicit inverses: a few hundred milliseconds at p = 450, seconds at p = 4803 (one call).
void InverseSizes(benchmark::internal::Benchmark* b, bool large) {
  b->ArgNames({"p", "neglog10_d"})->Unit(benchmark::kMillisecond);
  if (large) {
    b->Args({4803, 2})->Iterations(1);
  } else {
    b->Args({450, 4})->Args({450, 2})->Args({450, 0})->MinTime(0.5);
  }
}
BENCHMARK(BM_GaussJordan)->Apply([](auto* b) { InverseSizes(b, false); });
BENCHMARK(BM_GaussJordan)->Apply([](auto* b) { InverseSizes(b, true); });
BENCHMARK(BM_LapackInverse)->Apply([](auto* b) { InverseSizes(b, false); });
BENCHMARK(BM_LapackInverse)->Apply([](auto* b) { InverseSizes(b, true); });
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
BENCHMARK(BM_FisherFromJacobian)
    ->ArgName("p")
    ->Arg(450)
    ->Arg(4803)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.3);
BENCHMARK(BM_DenseSymmetricProduct)
    ->ArgNames({"p", "kind"})
    ->ArgsProduct({{450, 4803}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.3);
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
