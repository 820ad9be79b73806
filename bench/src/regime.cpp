#include "fisherkit/bench/regime.hpp"

#include <stdexcept>

namespace fisherkit::bench {
namespace {

// The paper's stopping rule is not reported; after about 4 iterations in the spectrum N(0, 1)
// weights give, CG and MINRES-QLP land at the paper's 0.04–0.075 rad with their curves
// overlapping. One iteration cap for both keeps the two methods on the same footing (a residual
// tolerance would have to differ per method: CG's ||r|| <= rtol ||b|| and MINRES-QLP's relres
// reach that angle at different rtol), and it is one of the study's existing settings.
constexpr int kPaperMaxit = 4;

const Regime kRegimes[] = {
    {.name = "default",
     .doc = "the preset's study: Glorot-uniform weights, Krylov rtol 1e-4 and maxit 50",
     .init = fisher::Init::glorot,
     .maxit = std::nullopt},
    {.name = "paper",
     .doc = "the paper's Figure 3 regime (ngdqn.md §9): N(0, 1) weights and zero biases (init "
            "normal), CG and MINRES-QLP stopped after 4 iterations (maxit 4), live and compared",
     .init = fisher::Init::normal,
     .maxit = kPaperMaxit},
};

}  // namespace

const Regime& find_regime(std::string_view name) {
  for (const Regime& r : kRegimes)
    if (r.name == name) return r;
  throw std::invalid_argument("unknown regime '" + std::string(name) +
                              "' (known: " + regime_names() + ")");
}

std::string regime_names() {
  std::string names;
  for (const Regime& r : kRegimes) names += (names.empty() ? "" : ", ") + std::string(r.name);
  return names;
}

std::string describe_regimes() {
  std::string text;
  for (const Regime& r : kRegimes)
    text += (text.empty() ? "" : "; ") + std::string(r.name) + ": " + std::string(r.doc);
  return text;
}

}  // namespace fisherkit::bench
