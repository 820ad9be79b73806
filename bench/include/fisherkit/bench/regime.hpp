#pragma once
// The inversion study's regimes: named bundles of settings (`bench_inversion --regime NAME`),
// recorded in run.json as `regime`. "default" is the study as the presets define it; "paper" is
// what puts CartPole-v0's study in the paper's Figure 3 regime (ngdqn.md §9): N(0, 1) weights and
// both Krylov methods stopped after 4 iterations. A regime sets what it names; explicit options
// override it, and everything it does not name stays the environment's default study.

#include <fisherkit/fisher/mlp.hpp>

#include <optional>
#include <string>
#include <string_view>

namespace fisherkit::bench {

struct Regime {
  std::string_view name;
  std::string_view doc;
  fisher::Init init = fisher::Init::glorot;  ///< the agent's initialisation
  std::optional<int> maxit;                  ///< the Krylov iteration cap (unset: the preset's)
};

/// The regime called `name`; std::invalid_argument naming the known regimes otherwise.
const Regime& find_regime(std::string_view name);

/// "default, paper": the names, in order, for help texts and messages.
std::string regime_names();

/// Every regime as "name: doc", separated by "; ", for --help.
std::string describe_regimes();

}  // namespace fisherkit::bench
