#include "fisherkit/agent/config.hpp"

#include "fisherkit/envs/env.hpp"
#include "fisherkit/solvers/field_table_json.hpp"
#include "fisherkit/solvers/method_registry.hpp"

#include <cstdio>
#include <memory>
#include <stdexcept>

namespace fisherkit::agent {
namespace {

using nlohmann::json;

const std::vector<std::string> kPresets{"ngdqn-minresqlp", "ngdqn-cg", "dqn", "dqn-target"};
const std::vector<std::string> kEnvs{"CartPole-v0", "CartPole-v1", "Acrobot-v1", "LunarLander-v2"};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The paper's selected configurations (ngdqn.md §5 for NGDQN, §7 for DQN), one record per
// (preset, environment). Fields not named keep the algorithm's base (ngdqn_base, dqn_base).
struct PresetRecord {
  std::string_view preset, env;
  std::vector<int> hidden_layers;
  int episodes;
  double learning_rate;
  std::string_view activation;
  bool adapt_damping = false;          // NGDQN
  double exploration_fraction = 0.01;  // DQN
  int batch_size = 128;
  int memory_size = 50000;
  int target_update_every = 1;  // DQN with a target network
};

const PresetRecord kPresetRecords[] = {
    // NGDQN with MINRES-QLP (Pascanu's solver): Table 3 selections.
    {.preset = "ngdqn-minresqlp",
     .env = "CartPole-v0",
     .hidden_layers = {64},
     .episodes = 2000,
     .learning_rate = 0.01,
     .activation = "tanh"},
    {.preset = "ngdqn-minresqlp",
     .env = "CartPole-v1",
     .hidden_layers = {64},
     .episodes = 2000,
     .learning_rate = 0.01,
     .activation = "tanh",
     .adapt_damping = true},
    {.preset = "ngdqn-minresqlp",
     .env = "Acrobot-v1",
     .hidden_layers = {64, 64},
     .episodes = 10000,
     .learning_rate = 1.0,
     .activation = "tanh"},
    {.preset = "ngdqn-minresqlp",
     .env = "LunarLander-v2",
     .hidden_layers = {256, 128},
     .episodes = 10000,
     .learning_rate = 0.01,
     .activation = "relu"},
    // NGDQN with linear CG (Desjardins' LinCG).
    {.preset = "ngdqn-cg",
     .env = "CartPole-v0",
     .hidden_layers = {64},
     .episodes = 2000,
     .learning_rate = 0.01,
     .activation = "tanh"},
    {.preset = "ngdqn-cg",
     .env = "CartPole-v1",
     .hidden_layers = {64},
     .episodes = 2000,
     .learning_rate = 0.01,
     .activation = "tanh"},
    {.preset = "ngdqn-cg",
     .env = "Acrobot-v1",
     .hidden_layers = {64, 64},
     .episodes = 10000,
     .learning_rate = 0.1,
     .activation = "tanh"},
    {.preset = "ngdqn-cg",
     .env = "LunarLander-v2",
     .hidden_layers = {256, 128},
     .episodes = 10000,
     .learning_rate = 0.01,
     .activation = "tanh"},
    // DQN without a target network (target_update_every = 1): Table 4 selections.
    {.preset = "dqn",
     .env = "CartPole-v0",
     .hidden_layers = {64},
     .episodes = 2000,
     .learning_rate = 1e-7,
     .activation = "tanh",
     .memory_size = 2500},
    {.preset = "dqn",
     .env = "CartPole-v1",
     .hidden_layers = {64},
     .episodes = 2000,
     .learning_rate = 1e-8,
     .activation = "tanh",
     .exploration_fraction = 0.1,
     .batch_size = 32},
    {.preset = "dqn",
     .env = "Acrobot-v1",
     .hidden_layers = {64, 64},
     .episodes = 10000,
     .learning_rate = 1e-5,
     .activation = "relu"},
    {.preset = "dqn",
     .env = "LunarLander-v2",
     .hidden_layers = {256, 128},
     .episodes = 10000,
     .learning_rate = 1e-5,
     .activation = "tanh",
     .memory_size = 2500},
    // DQN with a target network.
    {.preset = "dqn-target",
     .env = "CartPole-v0",
     .hidden_layers = {64},
     .episodes = 2000,
     .learning_rate = 1e-3,
     .activation = "tanh",
     .target_update_every = 500},
    {.preset = "dqn-target",
     .env = "CartPole-v1",
     .hidden_layers = {64},
     .episodes = 2000,
     .learning_rate = 1e-3,
     .activation = "tanh",
     .batch_size = 32,
     .target_update_every = 500},
    {.preset = "dqn-target",
     .env = "Acrobot-v1",
     .hidden_layers = {64, 64},
     .episodes = 10000,
     .learning_rate = 1e-3,
     .activation = "tanh",
     .batch_size = 32,
     .target_update_every = 500},
    {.preset = "dqn-target",
     .env = "LunarLander-v2",
     .hidden_layers = {256, 128},
     .episodes = 10000,
     .learning_rate = 1e-4,
     .activation = "relu",
     .exploration_fraction = 0.1,
     .target_update_every = 10000},
};

// What every NGDQN preset shares: the paper's squared TD loss, multiplicative exploration, no
// target network; MINRES-QLP capped at Pascanu's 30 iterations, CG at LinCG's 50.
void ngdqn_base(Config& c) {
  c.algorithm = Algorithm::ngdqn;
  c.solver = c.preset == "ngdqn-minresqlp" ? "minres-qlp" : "cg";
  c.solver_maxit = c.preset == "ngdqn-minresqlp" ? 30 : 50;
}

// What every DQN preset shares: Baselines' Huber loss, per-variable clipping at 10, a linear
// exploration ramp to 0.02, learning from 1,000 transitions on, no learning-rate decay.
void dqn_base(Config& c) {
  c.algorithm = Algorithm::dqn;
  c.loss = LossKind::huber;
  c.grad_clip = ClipKind::per_tensor;
  c.grad_clip_norm = 10.0;
  c.exploration = ExplorationKind::linear;
  c.epsilon_final = 0.02;
  c.learning_starts = 1000;
  c.learning_rate_decay = 0.0;
}

// What the run would keep, in values, of each store its configuration sizes, against
// kMaxStoreValues; one message per store over it, naming the field that sizes it. Sizes are
// doubles: every product below 2^53 is exact and rounding is monotonic, so the comparisons with
// 2^31 are exact, and no product can overflow.
void check_store_sizes(const Config& c, const envs::Env& env, const solvers::MethodInfo* method,
                       std::vector<std::string>& errors) {
  const double cap = static_cast<double>(kMaxStoreValues);
  const auto over = [&](const std::string& field, double values, const std::string& what) {
    if (values <= cap) return;
    char n[32];
    std::snprintf(n, sizeof n, "%.4g", values);
    errors.push_back(field + ": " + what + " would hold " + n + " values, more than 2^31");
  };
  const double obs = env.observation_size(), actions = env.num_actions();
  over("memory_size", c.memory_size * (2 * obs + 3),
       "the replay memory (memory_size x (2 x " + std::to_string(env.observation_size()) +
           " observations + 3))");
  double params = 0, units = obs + actions, fan_in = obs, kronecker = 0;
  for (const int width : c.hidden_layers) {
    params += (fan_in + 1) * width;
    kronecker += (fan_in + 1) * (fan_in + 1) + double(width) * width;
    units += width;
    fan_in = width;
  }
  params += (fan_in + 1) * actions;
  kronecker += (fan_in + 1) * (fan_in + 1) + actions * actions;
  over("hidden_layers", 4 * params,
       "the parameter vectors (theta, the target network's, Adam's two moments: 4 x " +
           std::to_string(static_cast<long long>(params)) + " parameters)");
  over("batch_size", c.batch_size * units,
       "a minibatch's activations (batch_size x the " +
           std::to_string(static_cast<long long>(units)) + " units of the layers)");
  if (c.algorithm != Algorithm::ngdqn || method == nullptr) return;
  // The Fisher operator gives every input, so the method works from the first it lists.
  const double rows = c.batch_size * actions;  // J's rows: one per sample and action
  const std::string by = "the " + c.solver + " solver's ";
  switch (method->inputs.front()) {
    case solvers::Input::products: break;
    case solvers::Input::matrix:
      over("solver", params * params + rows * params,
           by + "explicit F and the J it is formed from (a matrix-free solver needs neither)");
      break;
    case solvers::Input::factor: over("solver", rows * params, by + "J"); break;
    case solvers::Input::gram: over("solver", rows * rows, by + "Gram J J^T"); break;
    case solvers::Input::diagonal: break;  // one more parameter vector
    case solvers::Input::kronecker:
      over("solver", kronecker, by + "Kronecker factors (per layer (fan_in + 1)^2 + fan_out^2)");
      break;
  }
}

void check_known(const std::vector<std::string>& known, std::string_view name, const char* what) {
  for (const auto& k : known)
    if (k == name) return;
  throw std::invalid_argument("unknown " + std::string(what) + " '" + std::string(name) +
                              "' (known: " + join(known) + ")");
}

}  // namespace

std::string_view to_string(Algorithm a) {
  return solvers::enum_name(a);
}
std::string_view to_string(ExplorationKind e) {
  return solvers::enum_name(e);
}
std::string_view to_string(DecayEvery d) {
  return solvers::enum_name(d);
}
std::string_view to_string(LossKind l) {
  return solvers::enum_name(l);
}
std::string_view to_string(ClipKind c) {
  return solvers::enum_name(c);
}

std::vector<std::string> preset_names() {
  return kPresets;
}
std::vector<std::string> preset_envs() {
  return kEnvs;
}
std::vector<std::string> solver_names() {
  return solvers::method_names();
}

Config make_preset(std::string_view preset, std::string_view env) {
  check_known(kPresets, preset, "preset");
  for (const PresetRecord& r : kPresetRecords) {
    if (r.preset != preset || r.env != env) continue;
    Config c;
    c.preset = preset;
    c.env = env;
    c.hidden_layers = r.hidden_layers;
    c.episodes = r.episodes;
    c.learning_rate = r.learning_rate;
    c.activation = r.activation;
    c.batch_size = r.batch_size;
    c.memory_size = r.memory_size;
    if (preset.starts_with("ngdqn")) {
      ngdqn_base(c);
      c.adapt_damping = r.adapt_damping;
    } else {
      dqn_base(c);
      c.exploration_fraction = r.exploration_fraction;
      c.target_update_every = r.target_update_every;
    }
    return c;
  }
  throw std::invalid_argument("unknown environment '" + std::string(env) +
                              "' for a preset (known: " + join(kEnvs) + ")");
}

nlohmann::json to_json(const Config& c) {
  json j = json::object();
  solvers::fields_to_json(c, j);
  return j;
}

Config config_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("configuration must be a JSON object");
  for (const auto& [key, value] : j.items())
    if (!solvers::has_field<Config>(key))
      throw std::invalid_argument("unknown field '" + key + "'");
  // init and damping_max came after the first configurations were written: those were all
  // Glorot runs, and take the ceiling a new run has.
  json with_later = j;
  if (!with_later.contains("init"))
    with_later["init"] = std::string(fisher::to_string(fisher::Init::glorot));
  if (!with_later.contains("damping_max")) with_later["damping_max"] = Config{}.damping_max;
  Config c;
  solvers::fields_from_json(with_later, c);
  validate(c);
  return c;
}

void apply_override(Config& c, std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw std::invalid_argument("override '" + std::string(assignment) +
                                "' is not of the form key=value");
  const std::string key(assignment.substr(0, eq));
  const std::string value(assignment.substr(eq + 1));
  Config changed = c;
  if (!solvers::assign_field(changed, key, value))
    throw std::invalid_argument("unknown field '" + key +
                                "' (known: " + join(solvers::field_names<Config>()) + ")");
  validate(changed);
  c = std::move(changed);
}

std::string describe_config_fields() {
  return solvers::describe_fields<Config>();
}

void validate(const Config& c) {
  // Each field against its own range (the table in Config::fields()), then what ties fields
  // together or names things other tables know (environments, solve methods).
  std::vector<std::string> errors = solvers::range_errors(c);
  auto check = [&](bool ok, const std::string& what) {
    if (!ok) errors.push_back(what);
  };
  check(!c.env.empty(), "env must not be empty");
  check(!c.hidden_layers.empty(), "hidden_layers must list at least one layer");
  check(c.activation == "tanh" || c.activation == "relu", "activation must be tanh or relu");
  check(c.memory_size >= c.batch_size, "memory_size must be >= batch_size");
  check(c.learning_starts <= c.memory_size, "learning_starts must be <= memory_size");
  const solvers::MethodInfo* method = solvers::find_method(c.solver);
  check(method != nullptr,
        "unknown solver '" + c.solver + "' (known: " + solvers::method_list() + ")");
  if (method && c.algorithm == Algorithm::ngdqn) {
    check(!method->needs_positive_damping || c.damping > 0,
          "the " + c.solver + " solver needs damping > 0");
    check(method->singular_ok || method->needs_positive_damping || c.damping > 0,
          "the " + c.solver + " solver needs damping > 0 (F alone may be singular)");
  }
  check(c.damping <= c.damping_max, "damping must be <= damping_max");
  check(c.algorithm == Algorithm::dqn || c.target_update_every == 1,
        "NGDQN runs without a target network: target_update_every must be 1");
  // The stores' sizes follow from the environment's observations and actions; an unknown or
  // continuous environment is the Trainer's to refuse.
  std::unique_ptr<envs::Env> env;
  try {
    env = envs::make(c.env);
  } catch (const std::invalid_argument&) {
  }
  if (env && env->num_actions() > 0) check_store_sizes(c, *env, method, errors);
  if (!errors.empty()) {
    std::string msg = "invalid configuration:";
    for (const auto& e : errors) msg += "\n  " + e;
    throw std::invalid_argument(msg);
  }
}

namespace {
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
}  // namespace

std::uint64_t episode_seed(std::uint64_t run_seed, std::int64_t episode) {
  return splitmix64(splitmix64(run_seed) ^
                    splitmix64(0x45504953ULL + static_cast<std::uint64_t>(episode)));
}

std::uint64_t stream_seed(std::uint64_t run_seed, std::uint64_t stream) {
  return splitmix64(splitmix64(run_seed + 0x5354524dULL) ^ (stream * 0xd1b54a32d192ed03ULL));
}

}  // namespace fisherkit::agent
