#pragma once
// The inversion study of the paper (§6.2) at one update: the same (F + d I) x = g solved by every
// method, each step compared with an exact reference step, and λmax of the undamped F estimated
// by three methods against its exact value.
//
// The reference step (reference_step.hpp) is x* = (F + d I)⁻¹ g from the eigendecomposition of the
// m × m Gram matrix J Jᵀ through the Woodbury identity, and λmax = s μmax from the same
// decomposition: exact up to rounding at every network size the paper trained (p = 450 to 35,716),
// and independent of every method it judges (none of them uses an eigendecomposition). Where p is
// small enough (ReferenceOptions::cross_check_max_params) the p × p symmetric eigendecomposition of
// the explicit F is computed too, and every step's angle to it and its λmax are reported beside.
//
// Methods that work from a p × p matrix run under a budget (method_plan.hpp): at every compared
// update, on every K-th, or not at all, each decision with its reason.
//
// Timing (MethodMetrics::seconds) starts from (net, θ, S, g, d) and ends with x, so it includes
// what each method builds: the forward pass behind the matrix-free operator (MINRES-QLP, CG), the
// explicit Jacobian J and F = (β²/n) JᵀJ (Gauss-Jordan, Cholesky — the paper's "true inverse" was
// also computed from an explicitly built FIM), J copied into CHOLMOD's sparse form and its numeric
// factorisation (CHOLMOD; the symbolic analysis is done once, on the first update, whose time
// includes it), the layer-wise Gram J Jᵀ (Woodbury). The reference, the residuals and the
// eigenvalue estimates are computed outside the timed region.
//
// Settings as axes: the study compares every combination (a *setting*) of lists of Krylov
// tolerances, iteration caps and dampings on the same (F, g). A Krylov method runs once per
// setting; an exact method or K-FAC depends on the damping alone and runs once per damping, under
// the first setting of that damping. The reference step depends on d and is computed once per
// damping; λmax of the undamped F does not, and is estimated once per update.
//
// λmax estimators, all on the undamped F: power iteration and Lanczos on the matrix-free Fisher
// operator; the paper's Appendix C ascent, which needs thousands of products, on F in its
// eigenbasis diag(λ) — orthogonally similar to F, so the same estimate and the same count of
// operator applications, at O(p) per product.

#include "fisherkit/bench/fisher_system.hpp"
#include "fisherkit/bench/method.hpp"
#include "fisherkit/bench/method_plan.hpp"
#include "fisherkit/bench/reference_step.hpp"
#include "fisherkit/bench/update_report.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fisherkit::bench {

/// The lists whose Cartesian product the study compares. The first of each is the agent's, so
/// that setting 0's step of the stepping method is the step the agent took.
struct SettingAxes {
  std::vector<double> rtol = {solvers::KrylovSettings{}.rtol};
  std::vector<int> maxit = {solvers::KrylovSettings{}.maxit};
  /// Empty: each system's own d (a replay of a log without its run.json).
  std::vector<double> damping;
};

/// One combination: setting k is labelled "s<k>" in per_update.csv. Settings are numbered with
/// the damping outermost, then the tolerance, then the cap, so setting 0 holds the first of each
/// list and the settings of one damping are consecutive.
struct StudySetting {
  int index = 0;
  solvers::KrylovSettings krylov;
  double damping = 0;  ///< NaN: the system's own d
  int damping_index = 0;
  /// The first setting of its damping: the one under which the methods that do not read rtol
  /// and maxit (exact, K-FAC) run.
  bool first_of_damping = true;
};

/// The settings in their order (see StudySetting).
std::vector<StudySetting> study_settings(const SettingAxes& axes);

/// "s0", "s1", …
std::string setting_label(int index);

/// Throws std::invalid_argument naming the first bad list: empty (rtol, maxit), an element out of
/// its range, or an element given twice.
void validate(const SettingAxes& axes);

struct StudyOptions {
  /// The compared settings.
  SettingAxes axes;
  /// Power iteration stops when the eigen-residual ‖F v − θ v‖ ≤ power_tolerance · θ (the
  /// Rayleigh quotient θ is then far more accurate, ~ ‖r‖² / gap), or after power_maxit products.
  double power_tolerance = 1e-4;
  int power_maxit = 1000;
  /// Lanczos (full reorthogonalisation) stops when the residual bounds of its extreme Ritz
  /// values are below lanczos_tolerance · λmax, or at a Krylov dimension of lanczos_maxit.
  double lanczos_tolerance = 1e-10;
  int lanczos_maxit = 300;
  /// The paper's Appendix C: step 0.0005, at most 10,000 steps, stop when ‖Δv‖² < 0.001 (the
  /// paper prints ">", which would stop on the first large step; see rayleigh_ascent.hpp).
  double paper_learning_rate = 5e-4;
  int paper_max_steps = 10000;
  double paper_stop = 1e-3;
  /// Start vectors of the three estimators are drawn from std::mt19937_64 seeded with
  /// (seed, update), so a replay of the run's log reproduces every estimate.
  std::uint64_t seed = 0;
  /// The methods compared, in the order of per_update.csv.
  std::vector<Method> methods = study_methods();
  /// The reference step: its refinement and the size up to which the p × p cross-check runs
  /// (which the memory budget may lower, see plan_cross_check).
  ReferenceOptions reference;
  /// The budget of the methods that work from a p × p matrix.
  DenseBudget dense;
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const StudyOptions& options);

/// What the study runs for a network of p parameters and a Jacobian of m = n·k rows.
struct StudyPlan {
  std::vector<MethodPlan> methods;  ///< one per StudyOptions::methods, in their order
  Schedule cross_check;
};
StudyPlan plan_study(const StudyOptions& options, Eigen::Index p, Eigen::Index m);

class InversionStudy {
 public:
  explicit InversionStudy(StudyOptions options = {});
  ~InversionStudy();
  InversionStudy(InversionStudy&&) noexcept;
  InversionStudy& operator=(InversionStudy&&) noexcept;

  /// Solves the system with every method its plan runs at this comparison, under every setting
  /// that affects the method (see StudySetting), and measures it. A
  /// method that fails numerically keeps its row (NaN step metrics), as does every method when
  /// the reference fails; misuse (shapes, d ≤ 0, a network or batch size other than the first
  /// comparison's) throws std::invalid_argument.
  UpdateReport compare(const FisherSystem& system);

  const StudyOptions& options() const { return options_; }
  const std::vector<StudySetting>& settings() const { return settings_; }
  /// The plan for the first comparison's p and m (plan_study; empty before it).
  const StudyPlan& plan() const;
  /// Comparisons made so far.
  std::int64_t comparisons() const;

 private:
  struct State;  // per-run state reused across updates (CHOLMOD's symbolic analysis)
  StudyOptions options_;
  std::vector<StudySetting> settings_;
  std::unique_ptr<State> state_;
};

}  // namespace fisherkit::bench
