#include "fisherkit/bench/method_plan.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace fisherkit::bench {

namespace {

constexpr double kBytesPerDouble = 8;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("dense budget: " + what);
}

std::string gib(double bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return text;
}

std::string ordinal(int k) {
  const int tens = k % 100;
  const char* suffix = "th";
  if (tens < 11 || tens > 13) {
    if (k % 10 == 1) suffix = "st";
    if (k % 10 == 2) suffix = "nd";
    if (k % 10 == 3) suffix = "rd";
  }
  return std::to_string(k) + suffix;
}

}  // namespace

void validate(const DenseBudget& b) {
  require(std::isfinite(b.memory_bytes) && b.memory_bytes >= 0,
          "memory_bytes must be >= 0 (0: half of physical memory)");
  require(b.every_update_max_params >= 0, "every_update_max_params must be >= 0");
  require(b.every >= 1, "every must be >= 1");
  require(b.max_params >= 0, "max_params must be >= 0");
}

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page_size <= 0) return 4.0 * 1024 * 1024 * 1024;
  return static_cast<double>(pages) * static_cast<double>(page_size);
}

double memory_budget_bytes(const DenseBudget& b) {
  return b.memory_bytes > 0 ? b.memory_bytes : physical_memory_bytes() / 2;
}

bool needs_dense_matrix(const solvers::MethodInfo& method) {
  if (method.inputs.empty()) return false;
  const solvers::Input used = method.inputs.front();
  return used == solvers::Input::matrix || used == solvers::Input::factor;
}

double dense_bytes(const solvers::MethodInfo& method, Eigen::Index p, Eigen::Index m) {
  if (!needs_dense_matrix(method)) return 0;
  const double pp = static_cast<double>(p) * static_cast<double>(p);
  const double mp = static_cast<double>(m) * static_cast<double>(p);
  // The source's F, the method's damped copy and its factor or inverse; or, from J, the p × p
  // factor of s JᵀJ + d I, J itself and its sparse copy (values and row indices).
  if (method.inputs.front() == solvers::Input::matrix) return 3 * pp * kBytesPerDouble;
  return (pp + 2.5 * mp) * kBytesPerDouble;
}

std::string Schedule::schedule() const {
  if (skipped()) return "skipped";
  if (every == 1) return "every compared update";
  return "every " + ordinal(every) + " compared update";
}

std::vector<MethodPlan> plan_methods(const std::vector<Method>& methods, Eigen::Index p,
                                     Eigen::Index m, const DenseBudget& budget) {
  validate(budget);
  const double memory = memory_budget_bytes(budget);
  const std::string size = std::to_string(p) + " x " + std::to_string(p);
  std::vector<MethodPlan> plans;
  for (Method method : methods) {
    MethodPlan plan;
    plan.method = method;
    plan.bytes = dense_bytes(*method, p, m);
    if (plan.bytes > memory) {
      plan.every = 0;
      plan.reason = "its " + size + " matrices need about " + gib(plan.bytes) +
                    ", over the memory budget of " + gib(memory);
    } else if (needs_dense_matrix(*method) && method->exact && p > budget.max_params) {
      plan.every = 0;
      plan.reason = "p = " + with_commas(p) + " is over the limit of " +
                    with_commas(budget.max_params) +
                    " parameters for exact methods on a p x p matrix: one O(p^3) solve of the " +
                    size + " matrix would outlast the study";
    } else if (needs_dense_matrix(*method) && method->exact && p > budget.every_update_max_params &&
               budget.every > 1) {
      plan.every = budget.every;
      plan.reason = "p = " + with_commas(p) + " is over " +
                    with_commas(budget.every_update_max_params) +
                    " parameters: its O(p^3) solve of the " + size + " matrix runs on every " +
                    ordinal(budget.every) + " compared update only";
    }
    plans.push_back(std::move(plan));
  }
  return plans;
}

Schedule plan_cross_check(Eigen::Index p, Eigen::Index max_params, const DenseBudget& budget) {
  validate(budget);
  Schedule plan;
  const double bytes = 3 * static_cast<double>(p) * static_cast<double>(p) * kBytesPerDouble;
  const double memory = memory_budget_bytes(budget);
  const std::string size = std::to_string(p) + " x " + std::to_string(p);
  if (p > max_params) {
    plan.every = 0;
    plan.reason = "p = " + with_commas(p) + " is over the cross-check limit of " +
                  with_commas(max_params) + " parameters";
  } else if (bytes > memory) {
    plan.every = 0;
    plan.reason = "its " + size + " matrices need about " + gib(bytes) +
                  ", over the memory budget of " + gib(memory);
  } else if (p > budget.every_update_max_params && budget.every > 1) {
    plan.every = budget.every;
    plan.reason = "p = " + with_commas(p) + " is over " +
                  with_commas(budget.every_update_max_params) +
                  " parameters: its O(p^3) eigendecomposition of the " + size +
                  " F runs with the exact p x p methods, on every " + ordinal(budget.every) +
                  " compared update";
  }
  return plan;
}

std::string with_commas(std::int64_t value) {
  const std::uint64_t magnitude =
      value < 0 ? 0 - static_cast<std::uint64_t>(value) : static_cast<std::uint64_t>(value);
  const std::string digits = std::to_string(magnitude);
  std::string out = value < 0 ? "-" : "";
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

}  // namespace fisherkit::bench
