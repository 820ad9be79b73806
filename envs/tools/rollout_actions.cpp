#include "rollout_actions.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace fisherkit::envs::tools {
namespace {

std::string quoted(std::string_view s) {
  return "'" + std::string(s) + "'";
}

}  // namespace

std::vector<std::string_view> split_list(std::string_view text) {
  std::vector<std::string_view> pieces;
  std::size_t start = 0;
  auto is_sep = [](char c) { return c == ',' || c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || is_sep(text[i])) {
      if (i > start) pieces.push_back(text.substr(start, i - start));
      start = i + 1;
    }
  }
  return pieces;
}

double parse_double(std::string_view text, std::string_view what) {
  // strtod (not CLI11's strtold-then-cast) so a %.17g value reads back as exactly that double.
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
    throw std::invalid_argument(std::string(what) + ": " + quoted(text) +
                                " is not a finite number");
  }
  return v;
}

std::int64_t parse_int(std::string_view text, std::string_view what) {
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) {
    throw std::invalid_argument(std::string(what) + ": " + quoted(text) + " is not an integer");
  }
  return v;
}

std::uint64_t parse_uint64(std::string_view text, std::string_view what) {
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) {
    throw std::invalid_argument(std::string(what) + ": " + quoted(text) +
                                " is not an integer in [0, 2^64)");
  }
  return v;
}

std::vector<Action> parse_actions(std::string_view text, const Env& env) {
  std::vector<Action> actions;
  const auto bounds = env.action_bounds();
  for (std::string_view token : split_list(text)) {
    const std::string what = "action " + std::to_string(actions.size() + 1);
    Action a;
    if (env.num_actions() > 0) {
      const std::int64_t v = parse_int(token, what);
      if (v < 0 || v >= env.num_actions()) {
        throw std::invalid_argument(what + ": " + quoted(token) + " is out of range for " +
                                    env.id() + " (valid actions are 0.." +
                                    std::to_string(env.num_actions() - 1) + ")");
      }
      a.discrete = static_cast<int>(v);
    } else {
      std::size_t start = 0;
      for (std::size_t i = 0; i <= token.size(); ++i) {
        if (i == token.size() || token[i] == ':') {
          a.continuous.push_back(parse_double(token.substr(start, i - start), what));
          start = i + 1;
        }
      }
      const std::size_t dim = bounds ? bounds->low.size() : 0;
      if (a.continuous.size() != dim) {
        throw std::invalid_argument(
            what + ": " + quoted(token) + " has " + std::to_string(a.continuous.size()) +
            " components, " + env.id() + " takes " + std::to_string(dim) + " (separated by ':')");
      }
    }
    actions.push_back(std::move(a));
  }
  return actions;
}

StepResult apply(Env& env, const Action& action) {
  return action.continuous.empty() ? env.step(action.discrete) : env.step(action.continuous);
}

std::string format_action(const Action& action) {
  if (action.continuous.empty()) return std::to_string(action.discrete);
  std::string out;
  char buf[32];
  for (std::size_t i = 0; i < action.continuous.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", action.continuous[i]);
    if (i > 0) out += ':';
    out += buf;
  }
  return out;
}

}  // namespace fisherkit::envs::tools
