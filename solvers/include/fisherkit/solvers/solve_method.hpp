#pragma once
// A solve method as every layer sees it: a named, registered way to solve (A + d I) x = b from a
// SystemSource, built once from its settings and reused across solves (workspaces, CHOLMOD's
// symbolic analysis). The registry (method_registry.hpp) lists them; the agent's stepper,
// bench_inversion, bench_solvers, fisher_solve and analyze all read it.

#include "fisherkit/solvers/field_table.hpp"
#include "fisherkit/solvers/solve_result.hpp"
#include "fisherkit/solvers/system_source.hpp"

#include <array>
#include <cstddef>
#include <initializer_list>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace fisherkit::solvers {

/// The tolerance and iteration cap of the Krylov methods, as a training run or a study sets them.
struct KrylovSettings {
  static constexpr Interval rtol_range = open(0, 1);
  static constexpr std::string_view rtol_doc =
      "relative tolerance of the Krylov methods (CG: ||r|| <= rtol ||b||; MINRES-QLP: its relres "
      "test ||r|| <= rtol (||A|| ||x|| + ||b||))";
  static constexpr Interval maxit_range = at_least(1);
  static constexpr std::string_view maxit_doc = "iteration cap of the Krylov methods";

  double rtol = 1e-4;  ///< ngdqn.md §8 (Pascanu's mrtol)
  int maxit = 50;      ///< the LinCG presets' cap (MINRES-QLP presets use 30)

  static constexpr auto fields() {
    return std::tuple{field("rtol", &KrylovSettings::rtol, rtol_range, rtol_doc),
                      field("maxit", &KrylovSettings::maxit, maxit_range, maxit_doc)};
  }
};

/// Throws std::invalid_argument naming every field of k out of its range.
void validate(const KrylovSettings& k);

/// What a method's factory reads. Iterative settings are ignored by the exact and approximate
/// methods and the other way round.
struct MethodSettings {
  double rtol = 1e-4;          ///< Krylov: relative tolerance (> 0)
  std::optional<int> maxit;    ///< Krylov: iteration cap (default 4n MINRES-QLP, 2n CG)
  bool verify_at_exit = true;  ///< Krylov, K-FAC: recompute ‖b − (A + dI) x‖ at exit (products)
  int refinement_steps = 0;    ///< woodbury: steps of iterative refinement
  Vector x0;                   ///< Krylov: warm start (empty: x0 = 0)
  /// MINRES-QLP's limits (MinresQlpOptions): unset keeps the solver's defaults.
  std::optional<double> maxxnorm, acondlim, trancond;

  /// From a training run's or a study's Krylov settings; the step is used whatever the final
  /// status, so the exit check (two extra products) is off.
  static MethodSettings from(const KrylovSettings& k) {
    MethodSettings s;
    s.rtol = k.rtol;
    s.maxit = k.maxit;
    s.verify_at_exit = false;
    return s;
  }
};

struct MethodInfo;

/// A method built from its settings. solve() reuses what the object keeps; results are the
/// same whether or not the object is reused.
class SolveMethod {
 public:
  explicit SolveMethod(const MethodInfo& info) : info_(&info) {}
  virtual ~SolveMethod() = default;
  SolveMethod(const SolveMethod&) = delete;
  SolveMethod& operator=(const SolveMethod&) = delete;

  const MethodInfo& info() const { return *info_; }

  /// Solves (A + d I) x = b into result (its storage reused). std::invalid_argument when the
  /// system provides none of the inputs the method accepts, or on misuse (sizes, d < 0).
  /// result.stats.seconds covers the whole call, including what the method asks the source to
  /// build (the explicit matrix, J, the Gram, the diagonal, the Kronecker factors).
  virtual void solve(SystemSource& system, ConstVectorRef b, double damping,
                     SolveResult& result) = 0;

 protected:
  /// The first of the method's inputs that the system provides (std::invalid_argument if none).
  Input choose_input(const SystemSource& system) const;

 private:
  const MethodInfo* info_;
};

/// What a method can work from, in order of preference: a fixed-capacity list, so that a
/// MethodInfo is a literal type and every registry entry is constant-initialised (constinit).
/// A registry read from another translation unit's static initialiser then never sees an entry
/// before it is constructed.
class InputList {
 public:
  constexpr InputList(std::initializer_list<Input> inputs) {
    if (inputs.size() > all_inputs.size())
      throw std::invalid_argument("InputList: too many inputs");
    for (Input i : inputs) items_[size_++] = i;
  }
  constexpr const Input* begin() const { return items_.data(); }
  constexpr const Input* end() const { return items_.data() + size_; }
  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr Input front() const { return items_[0]; }

 private:
  std::array<Input, all_inputs.size()> items_{};
  std::size_t size_ = 0;
};

/// A registered method: its name (as in per_update.csv and every CLI), what it needs, and the
/// factory. One file per method defines its MethodInfo; method_registry.cpp lists them.
struct MethodInfo {
  std::string_view name;
  std::string_view summary;             ///< one line for --help and the README
  InputList inputs;                     ///< what it can work from, in order of preference
  bool exact = true;                    ///< false: iterative, stops at a tolerance
  bool singular_ok = false;             ///< solves singular A + d I (minimum-length solution)
  bool needs_positive_damping = false;  ///< refuses d = 0 whatever A
  std::unique_ptr<SolveMethod> (*make)(const MethodSettings& settings) = nullptr;
  /// Solves a model of A (K-FAC's Kronecker factors) exactly rather than A itself: neither exact
  /// nor converging to a tolerance (exact is false, rtol and maxit are ignored).
  bool approximate = false;

  bool accepts(Input i) const {
    for (Input x : inputs)
      if (x == i) return true;
    return false;
  }
  /// True when the system provides one of the method's inputs (solve() would not refuse it).
  bool runs_on(const SystemSource& system) const {
    for (Input x : inputs)
      if (system.provides(x)) return true;
    return false;
  }
  /// True when the method runs on products alone.
  bool matrix_free() const { return inputs.size() == 1 && inputs.front() == Input::products; }
  /// True for the Krylov methods: they stop at rtol or maxit and take a warm start.
  bool iterative() const { return !exact && !approximate; }
};

}  // namespace fisherkit::solvers
