#pragma once
// The Levenberg-Marquardt damping rule NGDQN used (Pascanu & Bengio's natSGD, adapt == 1;
// ngdqn.md §4): a first-order predicted change −α g·x, ρ measured on the same minibatch, the
// step applied whatever ρ is, the new d used by the next solve.
//
// natSGD has no ceiling. Once a step is too small to change the loss in double precision, ρ is 0
// on every update and d grows by 3/2 each time until it overflows (natSGD's float32 d at 3.4e38,
// a double at 1.8e308), and the next solve refuses it. `max` stops the growth where the step
// α x ≈ α g / d has long stopped moving the parameters, so the ceiling changes no step that did.

namespace fisherkit::agent {

struct LmDampingOptions {
  double lower = 0.25;             ///< ρ below this: more damping
  double upper = 0.75;             ///< ρ above this: less damping
  double increase = 1.5;           ///< d ← d·3/2
  double decrease = 2.0 / 3.0;     ///< d ← d·2/3
  double reset = 1e-5;             ///< d ≤ 0 with ρ < lower: d ← 1e-5
  double min_for_decrease = 1e-4;  ///< d is only decreased while above this
  double max = 1e30;               ///< d is never increased above this (Config::damping_max)
};

/// ρ = (L_new − L_old) / (−α g·x). NaN when the predicted change is zero or not finite (then
/// the rule below leaves d unchanged, as natSGD's comparisons with NaN do).
double lm_rho(double loss_old, double loss_new, double learning_rate, double g_dot_x);

/// The new damping from the current one and ρ.
double lm_update_damping(double damping, double rho, const LmDampingOptions& o = {});

}  // namespace fisherkit::agent
