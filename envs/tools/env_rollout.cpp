// env_rollout: runs one episode of a registered environment and writes it to stdout as CSV in
// the golden trajectory format (see rollout_csv.hpp).
//
//   env_rollout --env ID (--state v1,v2,... | --seed S)
//               (--actions a1,a2,... | --actions-file F | --policy random|heuristic --steps N)
//
// Row 0 is the initial state (action -1, reward 0). The rollout stops at termination, at the
// time limit (truncated = 1 on that row: the episode is over) or when the actions run out.
// --policy random draws from its own std::mt19937_64, seeded with --policy-seed if given, else
// with --seed, else 0. Bad arguments: a message on stderr and exit status 2, before any output.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fisherkit/envs/env.hpp"
#include "rollout_actions.hpp"
#include "rollout_csv.hpp"
#include "rollout_policy.hpp"

namespace {

using namespace fisherkit::envs;
using namespace fisherkit::envs::tools;

constexpr int kBadArguments = 2;

struct Arguments {
  std::string env_id;
  std::optional<std::string> state, seed, actions, actions_file, policy, steps, policy_seed;
};

/// Thrown for anything wrong on the command line; main() prints it and exits with 2.
struct BadArguments : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadArguments("--actions-file: cannot read '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Starts the episode as the arguments say and returns its first observation.
std::vector<float> start_episode(Env& env, const Arguments& args) {
  if (args.state.has_value() == args.seed.has_value()) {
    throw BadArguments("give exactly one of --state and --seed");
  }
  if (args.seed) return env.reset(parse_uint64(*args.seed, "--seed"));
  std::vector<double> state;
  for (std::string_view v : split_list(*args.state)) state.push_back(parse_double(v, "--state"));
  try {
    env.set_state(state);
  } catch (const std::logic_error& e) {  // wrong length, or an env without settable state
    throw BadArguments(std::string("--state: ") + e.what());
  }
  std::vector<float> obs;
  for (double v : env.observation64()) obs.push_back(static_cast<float>(v));
  return obs;
}

Policy choose_policy(const Env& env, const Arguments& args) {
  const int sources =
      args.actions.has_value() + args.actions_file.has_value() + args.policy.has_value();
  if (sources != 1) {
    throw BadArguments("give exactly one of --actions, --actions-file and --policy");
  }
  if (args.steps.has_value() != args.policy.has_value()) {
    throw BadArguments("--steps goes with --policy (and --policy needs --steps)");
  }
  if (args.policy_seed && args.policy != "random") {
    throw BadArguments("--policy-seed goes with --policy random");
  }
  if (args.actions) return list_policy(parse_actions(*args.actions, env));
  if (args.actions_file) return list_policy(parse_actions(read_text_file(*args.actions_file), env));

  const std::int64_t steps = parse_int(*args.steps, "--steps");
  if (steps < 0 || steps > 100'000'000) throw BadArguments("--steps must be in [0, 1e8]");
  if (*args.policy == "random") {
    std::uint64_t seed = 0;
    if (args.policy_seed) {
      seed = parse_uint64(*args.policy_seed, "--policy-seed");
    } else if (args.seed) {
      seed = parse_uint64(*args.seed, "--seed");
    }
    return random_policy(env, seed, static_cast<int>(steps));
  }
  if (*args.policy == "heuristic") return heuristic_policy(env, static_cast<int>(steps));
  throw BadArguments("--policy must be random or heuristic, not '" + *args.policy + "'");
}

/// Runs the episode, writing each row as soon as it exists.
void roll_out(Env& env, std::vector<float> obs, Policy& policy) {
  const std::vector<double> state0 = env.state();
  std::fputs(csv_header(env.observation_size(), static_cast<int>(state0.size())).c_str(), stdout);
  std::fputs(csv_row(0, "-1", env.observation64(), 0.0, false, false, state0, obs).c_str(), stdout);
  for (int step = 1;; ++step) {
    const std::optional<Action> action = policy(obs);
    if (!action) break;
    const StepResult r = apply(env, *action);
    obs = r.obs;
    std::fputs(csv_row(step, format_action(*action), env.observation64(), r.reward, r.terminated,
                       r.truncated, env.state(), obs)
                   .c_str(),
               stdout);
    if (r.terminated || r.truncated) break;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Runs one episode of a Gym environment and writes it as CSV to stdout."};
  Arguments args;
  app.add_option(
         "--env", args.env_id,
         "Gym id (" +
             [] {
               std::string ids;
               for (const auto& id : registered_ids()) ids += (ids.empty() ? "" : ", ") + id;
               return ids;
             }() +
             ")")
      ->required();
  app.add_option("--state", args.state,
                 "initial internal state, comma-separated (classic control)");
  app.add_option("--seed", args.seed, "reset(seed) instead of --state");
  app.add_option("--actions", args.actions, "actions, comma-separated");
  app.add_option("--actions-file", args.actions_file, "file of actions (commas or white space)");
  app.add_option("--policy", args.policy, "random or heuristic (with --steps)");
  app.add_option("--steps", args.steps, "number of policy steps");
  app.add_option("--policy-seed", args.policy_seed,
                 "seed of the random policy's engine (default: --seed, else 0)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "env_rollout: " << e.what() << "\n";
    return kBadArguments;
  }

  std::unique_ptr<Env> env;
  Policy policy;
  std::vector<float> obs;
  try {
    env = make(args.env_id);
    obs = start_episode(*env, args);
    policy = choose_policy(*env, args);
  } catch (const std::invalid_argument& e) {  // includes BadArguments
    std::cerr << "env_rollout: " << e.what() << "\n";
    return kBadArguments;
  }

  try {
    roll_out(*env, std::move(obs), policy);
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::cerr << "env_rollout: " << e.what() << "\n";
    return 1;
  }
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::cerr << "env_rollout: writing to stdout failed\n";
    return 1;
  }
  return 0;
}
