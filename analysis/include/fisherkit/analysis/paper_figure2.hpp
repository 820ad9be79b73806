#pragma once
// The paper's Figure 2 (Knight & Lerner 2018): each method's best 100-episode average over 10
// trials per environment, as ../shared/reference/ngdqn.md §7 gives it — exact where the authors'
// notebook or logs have the numbers, read off the published box plots where they do not.
#include <optional>
#include <string>
#include <string_view>

namespace fisherkit::analysis {

struct PaperScore {
  double median = 0;
  double low = 0;   ///< the lower end of the spread given (the median when none is)
  double high = 0;  ///< the upper end
  /// What low … high is, and where the numbers come from, in a few words for a table.
  std::string_view spread;
  bool approximate = false;  ///< read off the figure rather than computed from the runs
};

/// The paper's score for a preset on an environment (presets as `ngdqn train --preset` names
/// them), or nothing where the paper has none.
std::optional<PaperScore> paper_figure2_score(std::string_view env, std::string_view preset);

/// "−63.19 (−63.56 … −62.84)", "≈ −63.5", "≈ 233 (≈ 220 … 240)": the score as a table cell.
std::string paper_score_text(const PaperScore& s);

}  // namespace fisherkit::analysis
