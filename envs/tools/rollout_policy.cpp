#include "rollout_policy.hpp"

#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>

#include "fisherkit/envs/lunar_lander_heuristic.hpp"
#include "fisherkit/random/portable.hpp"

namespace fisherkit::envs::tools {
namespace {

/// A heuristic controller: the action for an observation.
using Heuristic = Action (*)(const std::vector<float>& obs);

struct HeuristicEntry {
  std::string_view env_id;
  Heuristic controller;
};

Action lunar_lander_discrete(const std::vector<float>& obs) {
  Action a;
  a.discrete = lunar_heuristic_discrete(obs);
  return a;
}

Action lunar_lander_continuous(const std::vector<float>& obs) {
  Action a;
  a.continuous = lunar_heuristic_continuous(obs);
  return a;
}

// The environments that have a heuristic controller (none of the classic-control ones);
// adding one is one {"<gym id>", &controller} line in this table.
const std::vector<HeuristicEntry>& heuristics() {
  static const std::vector<HeuristicEntry> table = {
      {"LunarLander-v2", &lunar_lander_discrete},
      {"LunarLanderContinuous-v2", &lunar_lander_continuous},
  };
  return table;
}

Heuristic find_heuristic(std::string_view env_id) {
  for (const HeuristicEntry& e : heuristics()) {
    if (e.env_id == env_id) return e.controller;
  }
  return nullptr;
}

/// Wraps a per-observation chooser into a policy that stops after `steps` actions.
template <class Choose>
Policy limited(int steps, Choose choose) {
  auto taken = std::make_shared<int>(0);
  return [=](const std::vector<float>& obs) mutable -> std::optional<Action> {
    if (*taken >= steps) return std::nullopt;
    ++*taken;
    return choose(obs);
  };
}

}  // namespace

Policy list_policy(std::vector<Action> actions) {
  auto next = std::make_shared<std::size_t>(0);
  auto list = std::make_shared<const std::vector<Action>>(std::move(actions));
  return [next, list](const std::vector<float>&) -> std::optional<Action> {
    if (*next >= list->size()) return std::nullopt;
    return (*list)[(*next)++];
  };
}

Policy random_policy(const Env& env, std::uint64_t seed, int steps) {
  // Through a seed_seq, so that with the same number as the env's reset seed (which seeds the
  // env's engine directly) the action draws are not the env's reset draws.
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)};
  auto engine = std::make_shared<std::mt19937_64>(seq);
  if (env.num_actions() > 0) {
    const int n = env.num_actions();
    return limited(steps, [engine, n](const std::vector<float>&) {
      Action a;
      a.discrete = static_cast<int>(random::integer(*engine, 0, n));
      return a;
    });
  }
  const auto bounds = env.action_bounds();
  if (!bounds) throw std::invalid_argument(env.id() + ": no discrete actions and no action bounds");
  return limited(steps, [engine, b = *bounds](const std::vector<float>&) {
    Action a;
    for (std::size_t i = 0; i < b.low.size(); ++i) {
      a.continuous.push_back(random::uniform(*engine, b.low[i], b.high[i]));
    }
    return a;
  });
}

Policy heuristic_policy(const Env& env, int steps) {
  const Heuristic controller = find_heuristic(env.id());
  if (controller == nullptr) throw std::invalid_argument("no heuristic policy for " + env.id());
  return limited(steps, controller);
}

}  // namespace fisherkit::envs::tools
