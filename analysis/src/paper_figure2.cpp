#include "fisherkit/analysis/paper_figure2.hpp"

#include <array>

#include "fisherkit/analysis/output.hpp"

namespace fisherkit::analysis {

namespace {

struct Entry {
  std::string_view env;
  std::string_view preset;
  PaperScore score;
};

// ngdqn.md §7. The notebook's NGDQN column is MINRES-QLP (it predates the CG and target-network
// runs); the DQN-without-target figures are recomputed from the authors' logs and match it.
constexpr std::string_view kNotebook = "min … max of 10 runs (the authors' notebook)";
constexpr std::string_view kReadOff = "read off the published box plot";
constexpr std::array<Entry, 16> kScores{{
    {"CartPole-v0",
     "ngdqn-minresqlp",
     {200, 200, 200, "all 10 runs (the authors' notebook)", false}},
    {"CartPole-v0", "ngdqn-cg", {200, 200, 200, kReadOff, true}},
    {"CartPole-v0", "dqn", {18.56, 15.75, 140.44, kNotebook, false}},
    {"CartPole-v0", "dqn-target", {200, 200, 200, kReadOff, true}},
    {"CartPole-v1", "ngdqn-minresqlp", {500, 496.3, 500, kNotebook, false}},
    {"CartPole-v1", "ngdqn-cg", {500, 500, 500, kReadOff, true}},
    {"CartPole-v1", "dqn", {25.98, 21.08, 80.06, kNotebook, false}},
    {"CartPole-v1",
     "dqn-target",
     {498, 410, 500, "read off the published box plot (one run ≈ 410)", true}},
    {"Acrobot-v1", "ngdqn-minresqlp", {-63.19, -63.56, -62.84, kNotebook, false}},
    {"Acrobot-v1", "ngdqn-cg", {-63.5, -63.5, -63.5, kReadOff, true}},
    {"Acrobot-v1", "dqn", {-87.24, -110.59, -80.39, kNotebook, false}},
    {"Acrobot-v1", "dqn-target", {-66, -68, -65, "the box read off the published plot", true}},
    {"LunarLander-v2",
     "ngdqn-minresqlp",
     {135.5, 16.65, 166.67, "min … max of 10 runs cut at 48 h (the authors' notebook)", false}},
    {"LunarLander-v2", "ngdqn-cg", {130, 103, 175, kReadOff, true}},
    {"LunarLander-v2", "dqn", {-34.0, -92.4, 137.7, kNotebook, false}},
    {"LunarLander-v2", "dqn-target", {233, 220, 240, kReadOff, true}},
}};

}  // namespace

std::optional<PaperScore> paper_figure2_score(std::string_view env, std::string_view preset) {
  for (const auto& e : kScores)
    if (e.env == env && e.preset == preset) return e.score;
  return std::nullopt;
}

std::string paper_score_text(const PaperScore& s) {
  const std::string about = s.approximate ? "≈ " : "";
  std::string text = about + format_short(s.median);
  if (s.low != s.high)
    text += " (" + about + format_short(s.low) + " … " + format_short(s.high) + ")";
  return text;
}

}  // namespace fisherkit::analysis
