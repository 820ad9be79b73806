#pragma once
// Which methods the study runs, and at which updates, for a network of p parameters and a batch
// whose Jacobian has m = n·k rows.
//
// A method that works from products (CG, MINRES-QLP) or from J through its Gram matrix (Woodbury)
// needs O(m·p) memory at most and runs at every compared update. A method that works from a p × p
// matrix — the registry says so: the input it works from on a Fisher system (the first of
// MethodInfo::inputs, since a Fisher source provides every input) is the explicit matrix or the
// factor J, whose CHOLMOD factorisation of s JᵀJ + d I is p × p — needs O(p²) memory, and if it is
// exact (MethodInfo::exact), a factorisation or inverse of O(p³) time. Those are budgeted:
//   1. skipped when their matrices would not fit in the memory budget (estimated from the input:
//      explicit matrix — F held by the source, the damped working copy and its factor or inverse,
//      3 p²; factor — the p × p factor plus J and its sparse copy);
//   2. exact ones skipped above max_params, where one O(p³) solve takes longer than a study
//      (LunarLander's p = 35,716: a Cholesky is 1.5e13 flops, a Gauss-Jordan inverse 9e13);
//   3. exact ones above every_update_max_params run on every every-th compared update only;
//   4. otherwise they run at every compared update.
// The reference's p × p cross-check (reference_step.hpp) is p × p work of the same kind: it runs
// up to its own size limit and within the memory budget, and above every_update_max_params on the
// same every-th compared updates as the exact p × p methods, so those updates have the full view.
// The plan depends on p, m and the budget alone, so a replay of a run's log makes the same plan.
// Every method that is skipped or thinned carries its reason, which run.json and the summary show.

#include "fisherkit/bench/method.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace fisherkit::bench {

struct DenseBudget {
  /// Bytes the p × p matrices of one method (or of the reference's cross-check) may take; 0: half
  /// of this machine's physical memory (the rule of MatrixMarketLimits).
  double memory_bytes = 0;
  /// Exact p × p methods run at every compared update up to this many parameters (CartPole's
  /// 450; at Acrobot's 4,803 a Gauss-Jordan inverse alone takes a minute on a loaded core)...
  Eigen::Index every_update_max_params = 2000;
  /// ...on every `every`-th compared update above it...
  int every = 10;
  /// ...and not at all above this many.
  Eigen::Index max_params = 20000;
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const DenseBudget& budget);

/// This machine's physical memory in bytes (sysconf), or 4 GiB when it cannot be read.
double physical_memory_bytes();

/// budget.memory_bytes, or half of the physical memory when it is 0.
double memory_budget_bytes(const DenseBudget& budget);

/// The bytes of the p × p (and m × p) matrices a method builds on a Fisher system; 0 for the
/// methods that need none.
double dense_bytes(const solvers::MethodInfo& method, Eigen::Index p, Eigen::Index m);

/// True when the method works from a p × p matrix (see above).
bool needs_dense_matrix(const solvers::MethodInfo& method);

/// How often a piece of the comparison runs.
struct Schedule {
  /// Runs on compared updates 0, every, 2·every, … (counted from the study's first comparison);
  /// 0: skipped.
  int every = 1;
  std::string reason;  ///< why it does not run at every compared update; "" when it does
  bool skipped() const { return every == 0; }
  bool runs_at(std::int64_t comparison) const { return every > 0 && comparison % every == 0; }
  /// "every compared update", "every 10th compared update" or "skipped".
  std::string schedule() const;
};

struct MethodPlan : Schedule {
  Method method = nullptr;
  double bytes = 0;  ///< dense_bytes of the method
};

/// One plan per method, in the order given.
std::vector<MethodPlan> plan_methods(const std::vector<Method>& methods, Eigen::Index p,
                                     Eigen::Index m, const DenseBudget& budget);

/// When the reference's p × p cross-check runs: never above max_params or when its three p × p
/// matrices (F, the eigenvectors, the solver's workspace) do not fit in the memory budget, and
/// above budget.every_update_max_params on the exact p × p methods' every-th compared updates.
Schedule plan_cross_check(Eigen::Index p, Eigen::Index max_params, const DenseBudget& budget);

/// "35,716" — integers with thousands separators, for reasons.
std::string with_commas(std::int64_t value);

}  // namespace fisherkit::bench
