#include "fisherkit/agent/config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fisherkit::agent {
namespace {

using nlohmann::json;

template <class E>
struct EnumNames;
template <>
struct EnumNames<Algorithm> {
  static constexpr std::pair<Algorithm, std::string_view> values[] = {{Algorithm::ngdqn, "ngdqn"},
                                                                      {Algorithm::dqn, "dqn"}};
};
template <>
struct EnumNames<ExplorationKind> {
  static constexpr std::pair<ExplorationKind, std::string_view> values[] = {
      {ExplorationKind::multiplicative, "multiplicative"}, {ExplorationKind::linear, "linear"}};
};
template <>
struct EnumNames<DecayEvery> {
  static constexpr std::pair<DecayEvery, std::string_view> values[] = {
      {DecayEvery::step, "step"}, {DecayEvery::episode, "episode"}};
};
template <>
struct EnumNames<LossKind> {
  static constexpr std::pair<LossKind, std::string_view> values[] = {{LossKind::squared, "squared"},
                                                                     {LossKind::huber, "huber"}};
};
template <>
struct EnumNames<ClipKind> {
  static constexpr std::pair<ClipKind, std::string_view> values[] = {
      {ClipKind::none, "none"}, {ClipKind::per_tensor, "per-tensor"}, {ClipKind::global, "global"}};
};

template <class E>
std::string_view enum_name(E e) {
  for (const auto& [v, name] : EnumNames<E>::values)
    if (v == e) return name;
  return "unknown";
}

template <class E>
E enum_from(const std::string& key, const std::string& s) {
  std::string known;
  for (const auto& [v, name] : EnumNames<E>::values) {
    if (name == s) return v;
    known += (known.empty() ? "" : ", ") + std::string(name);
  }
  throw std::invalid_argument("field '" + key + "': unknown value '" + s + "' (known: " + known +
                              ")");
}

const std::vector<std::string> kPresets{"ngdqn-minresqlp", "ngdqn-cg", "dqn", "dqn-target"};
const std::vector<std::string> kEnvs{"CartPole-v0", "CartPole-v1", "Acrobot-v1", "LunarLander-v2"};
const std::vector<std::string> kSolvers{"minres-qlp",   "cg",      "cholesky",
                                        "gauss-jordan", "cholmod", "woodbury"};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

int env_index(std::string_view env) {
  for (std::size_t i = 0; i < kEnvs.size(); ++i)
    if (kEnvs[i] == env) return static_cast<int>(i);
  throw std::invalid_argument("unknown environment '" + std::string(env) +
                              "' for a preset (known: " + join(kEnvs) + ")");
}

// Per environment, in the order of kEnvs.
struct EnvDefaults {
  std::vector<int> hidden;
  int episodes;
};
const EnvDefaults kEnvDefaults[] = {
    {{64}, 2000}, {{64}, 2000}, {{64, 64}, 10000}, {{256, 128}, 10000}};

// Table rows of ngdqn.md §5 (NGDQN) and §7 (DQN).
struct NgRow {
  double lr;
  bool adapt;
  const char* activation;
};
const NgRow kMinresQlp[] = {
    {0.01, false, "tanh"}, {0.01, true, "tanh"}, {1.0, false, "tanh"}, {0.01, false, "relu"}};
const NgRow kLinCg[] = {
    {0.01, false, "tanh"}, {0.01, false, "tanh"}, {0.1, false, "tanh"}, {0.01, false, "tanh"}};

struct DqnRow {
  double lr;
  double exploration_fraction;
  int batch;
  int memory;
  int target_update_every;
  const char* activation;
};
const DqnRow kDqnNoTarget[] = {{1e-7, 0.01, 128, 2500, 1, "tanh"},
                               {1e-8, 0.1, 32, 50000, 1, "tanh"},
                               {1e-5, 0.01, 128, 50000, 1, "relu"},
                               {1e-5, 0.01, 128, 2500, 1, "tanh"}};
const DqnRow kDqnTarget[] = {{1e-3, 0.01, 128, 50000, 500, "tanh"},
                             {1e-3, 0.01, 32, 50000, 500, "tanh"},
                             {1e-3, 0.01, 32, 50000, 500, "tanh"},
                             {1e-4, 0.1, 128, 50000, 10000, "relu"}};

template <class T>
T get(const json& j, const char* key) {
  if (!j.contains(key)) throw std::invalid_argument(std::string("missing field '") + key + "'");
  try {
    return j.at(key).get<T>();
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("field '") + key + "': wrong type (" +
                                j.at(key).dump() + ")");
  }
}

template <class E>
E get_enum(const json& j, const char* key) {
  return enum_from<E>(key, get<std::string>(j, key));
}

json parse_value(const std::string& key, const json& current, const std::string& text) {
  auto fail = [&](const std::string& why) {
    return std::invalid_argument("override '" + key + "=" + text + "': " + why);
  };
  if (current.is_string()) return text;
  if (current.is_boolean()) {
    if (text == "true" || text == "1" || text == "yes") return true;
    if (text == "false" || text == "0" || text == "no") return false;
    throw fail("expected true or false");
  }
  if (current.is_array()) {
    std::string body = text;
    if (!body.empty() && body.front() == '[' && body.back() == ']')
      body = body.substr(1, body.size() - 2);
    json arr = json::array();
    std::stringstream ss(body);
    std::string item;
    while (std::getline(ss, item, ',')) {
      std::size_t used = 0;
      long v = 0;
      try {
        v = std::stol(item, &used);
      } catch (const std::exception&) {
        throw fail("expected a list of integers like 64,64");
      }
      if (used != item.size()) throw fail("expected a list of integers like 64,64");
      arr.push_back(v);
    }
    return arr;
  }
  if (current.is_number_integer() || current.is_number_unsigned()) {
    std::size_t used = 0;
    long long v = 0;
    try {
      v = std::stoll(text, &used);
    } catch (const std::exception&) {
      throw fail("expected an integer");
    }
    if (used != text.size()) throw fail("expected an integer");
    if (current.is_number_unsigned() && v < 0) throw fail("expected a non-negative integer");
    if (current.is_number_unsigned()) return static_cast<std::uint64_t>(v);
    return v;
  }
  if (current.is_number_float()) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(text, &used);
    } catch (const std::exception&) {
      throw fail("expected a number");
    }
    if (used != text.size()) throw fail("expected a number");
    return v;
  }
  throw fail("field cannot be overridden");
}

}  // namespace

std::string_view to_string(Algorithm a) {
  return enum_name(a);
}
std::string_view to_string(ExplorationKind e) {
  return enum_name(e);
}
std::string_view to_string(DecayEvery d) {
  return enum_name(d);
}
std::string_view to_string(LossKind l) {
  return enum_name(l);
}
std::string_view to_string(ClipKind c) {
  return enum_name(c);
}

std::vector<std::string> preset_names() {
  return kPresets;
}
std::vector<std::string> preset_envs() {
  return kEnvs;
}
std::vector<std::string> solver_names() {
  return kSolvers;
}

Config make_preset(std::string_view preset, std::string_view env) {
  int known = -1;
  for (std::size_t i = 0; i < kPresets.size(); ++i)
    if (kPresets[i] == preset) known = static_cast<int>(i);
  if (known < 0)
    throw std::invalid_argument("unknown preset '" + std::string(preset) +
                                "' (known: " + join(kPresets) + ")");
  const int e = env_index(env);

  Config c;
  c.preset = preset;
  c.env = env;
  c.hidden_layers = kEnvDefaults[e].hidden;
  c.episodes = kEnvDefaults[e].episodes;

  if (preset == "ngdqn-minresqlp" || preset == "ngdqn-cg") {
    const bool qlp = preset == "ngdqn-minresqlp";
    const NgRow& row = qlp ? kMinresQlp[e] : kLinCg[e];
    c.algorithm = Algorithm::ngdqn;
    c.solver = qlp ? "minres-qlp" : "cg";
    c.solver_maxit = qlp ? 30 : 50;
    c.learning_rate = row.lr;
    c.adapt_damping = row.adapt;
    c.activation = row.activation;
    c.batch_size = 128;
    c.memory_size = 50000;
    return c;
  }
  const DqnRow& row = preset == "dqn" ? kDqnNoTarget[e] : kDqnTarget[e];
  c.algorithm = Algorithm::dqn;
  c.loss = LossKind::huber;
  c.grad_clip = ClipKind::per_tensor;
  c.grad_clip_norm = 10.0;
  c.exploration = ExplorationKind::linear;
  c.epsilon_final = 0.02;
  c.learning_starts = 1000;
  c.learning_rate = row.lr;
  c.learning_rate_decay = 0.0;
  c.exploration_fraction = row.exploration_fraction;
  c.batch_size = row.batch;
  c.memory_size = row.memory;
  c.target_update_every = row.target_update_every;
  c.activation = row.activation;
  return c;
}

nlohmann::json to_json(const Config& c) {
  json j;
  j["preset"] = c.preset;
  j["env"] = c.env;
  j["seed"] = c.seed;
  j["episodes"] = c.episodes;
  j["algorithm"] = to_string(c.algorithm);
  j["hidden_layers"] = c.hidden_layers;
  j["activation"] = c.activation;
  j["gamma"] = c.gamma;
  j["bootstrap_on_truncated"] = c.bootstrap_on_truncated;
  j["loss"] = to_string(c.loss);
  j["huber_delta"] = c.huber_delta;
  j["memory_size"] = c.memory_size;
  j["batch_size"] = c.batch_size;
  j["sample_with_replacement"] = c.sample_with_replacement;
  j["learning_starts"] = c.learning_starts;
  j["exploration"] = to_string(c.exploration);
  j["epsilon_start"] = c.epsilon_start;
  j["epsilon_decay"] = c.epsilon_decay;
  j["epsilon_final"] = c.epsilon_final;
  j["epsilon_decay_every"] = to_string(c.epsilon_decay_every);
  j["exploration_fraction"] = c.exploration_fraction;
  j["learning_rate"] = c.learning_rate;
  j["learning_rate_decay"] = c.learning_rate_decay;
  j["solver"] = c.solver;
  j["solver_rtol"] = c.solver_rtol;
  j["solver_maxit"] = c.solver_maxit;
  j["damping"] = c.damping;
  j["adapt_damping"] = c.adapt_damping;
  j["fisher_beta"] = c.fisher_beta;
  j["adam_beta1"] = c.adam_beta1;
  j["adam_beta2"] = c.adam_beta2;
  j["adam_epsilon"] = c.adam_epsilon;
  j["grad_clip"] = to_string(c.grad_clip);
  j["grad_clip_norm"] = c.grad_clip_norm;
  j["target_update_every"] = c.target_update_every;
  return j;
}

Config config_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("configuration must be a JSON object");
  const json reference = to_json(Config{});
  for (const auto& [key, value] : j.items())
    if (!reference.contains(key)) throw std::invalid_argument("unknown field '" + key + "'");
  Config c;
  c.preset = get<std::string>(j, "preset");
  c.env = get<std::string>(j, "env");
  c.seed = get<std::uint64_t>(j, "seed");
  c.episodes = get<int>(j, "episodes");
  c.algorithm = get_enum<Algorithm>(j, "algorithm");
  c.hidden_layers = get<std::vector<int>>(j, "hidden_layers");
  c.activation = get<std::string>(j, "activation");
  c.gamma = get<double>(j, "gamma");
  c.bootstrap_on_truncated = get<bool>(j, "bootstrap_on_truncated");
  c.loss = get_enum<LossKind>(j, "loss");
  c.huber_delta = get<double>(j, "huber_delta");
  c.memory_size = get<int>(j, "memory_size");
  c.batch_size = get<int>(j, "batch_size");
  c.sample_with_replacement = get<bool>(j, "sample_with_replacement");
  c.learning_starts = get<int>(j, "learning_starts");
  c.exploration = get_enum<ExplorationKind>(j, "exploration");
  c.epsilon_start = get<double>(j, "epsilon_start");
  c.epsilon_decay = get<double>(j, "epsilon_decay");
  c.epsilon_final = get<double>(j, "epsilon_final");
  c.epsilon_decay_every = get_enum<DecayEvery>(j, "epsilon_decay_every");
  c.exploration_fraction = get<double>(j, "exploration_fraction");
  c.learning_rate = get<double>(j, "learning_rate");
  c.learning_rate_decay = get<double>(j, "learning_rate_decay");
  c.solver = get<std::string>(j, "solver");
  c.solver_rtol = get<double>(j, "solver_rtol");
  c.solver_maxit = get<int>(j, "solver_maxit");
  c.damping = get<double>(j, "damping");
  c.adapt_damping = get<bool>(j, "adapt_damping");
  c.fisher_beta = get<double>(j, "fisher_beta");
  c.adam_beta1 = get<double>(j, "adam_beta1");
  c.adam_beta2 = get<double>(j, "adam_beta2");
  c.adam_epsilon = get<double>(j, "adam_epsilon");
  c.grad_clip = get_enum<ClipKind>(j, "grad_clip");
  c.grad_clip_norm = get<double>(j, "grad_clip_norm");
  c.target_update_every = get<int>(j, "target_update_every");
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
  json j = to_json(c);
  if (!j.contains(key)) {
    std::string known;
    for (const auto& [k, v] : j.items()) known += (known.empty() ? "" : ", ") + k;
    throw std::invalid_argument("unknown field '" + key + "' (known: " + known + ")");
  }
  j[key] = parse_value(key, j[key], value);
  c = config_from_json(j);
}

void validate(const Config& c) {
  std::vector<std::string> errors;
  auto check = [&](bool ok, const std::string& what) {
    if (!ok) errors.push_back(what);
  };
  auto finite = [](double x) { return std::isfinite(x); };
  check(!c.env.empty(), "env must not be empty");
  check(c.episodes >= 1, "episodes must be >= 1");
  check(!c.hidden_layers.empty(), "hidden_layers must list at least one layer");
  for (int h : c.hidden_layers) check(h >= 1, "hidden_layers entries must be >= 1");
  check(c.activation == "tanh" || c.activation == "relu", "activation must be tanh or relu");
  check(finite(c.gamma) && c.gamma >= 0 && c.gamma <= 1, "gamma must be in [0, 1]");
  check(finite(c.huber_delta) && c.huber_delta > 0, "huber_delta must be > 0");
  check(c.batch_size >= 1, "batch_size must be >= 1");
  check(c.memory_size >= c.batch_size, "memory_size must be >= batch_size");
  check(c.sample_with_replacement || c.memory_size >= c.batch_size,
        "sampling without replacement needs memory_size >= batch_size");
  check(c.learning_starts >= 0, "learning_starts must be >= 0");
  check(c.learning_starts <= c.memory_size, "learning_starts must be <= memory_size");
  check(finite(c.epsilon_start) && c.epsilon_start >= 0 && c.epsilon_start <= 1,
        "epsilon_start must be in [0, 1]");
  check(finite(c.epsilon_final) && c.epsilon_final >= 0 && c.epsilon_final <= 1,
        "epsilon_final must be in [0, 1]");
  check(finite(c.epsilon_decay) && c.epsilon_decay > 0 && c.epsilon_decay <= 1,
        "epsilon_decay must be in (0, 1]");
  check(finite(c.exploration_fraction) && c.exploration_fraction > 0 && c.exploration_fraction <= 1,
        "exploration_fraction must be in (0, 1]");
  check(finite(c.learning_rate) && c.learning_rate > 0, "learning_rate must be finite and > 0");
  check(finite(c.learning_rate_decay) && c.learning_rate_decay >= 0 && c.learning_rate_decay < 1,
        "learning_rate_decay must be in [0, 1)");
  bool solver_known = false;
  for (const auto& s : kSolvers) solver_known = solver_known || s == c.solver;
  check(solver_known, "unknown solver '" + c.solver + "' (known: " + join(kSolvers) + ")");
  check(finite(c.solver_rtol) && c.solver_rtol > 0 && c.solver_rtol < 1,
        "solver_rtol must be in (0, 1)");
  check(c.solver_maxit >= 1, "solver_maxit must be >= 1");
  check(finite(c.damping) && c.damping >= 0, "damping must be finite and >= 0");
  check(!(c.solver == "woodbury" && c.algorithm == Algorithm::ngdqn) || c.damping > 0,
        "the woodbury solver needs damping > 0");
  check(!(c.solver == "cg" && c.algorithm == Algorithm::ngdqn) || c.damping > 0,
        "the cg solver needs damping > 0 (F alone may be singular)");
  check(finite(c.fisher_beta) && c.fisher_beta > 0, "fisher_beta must be > 0");
  check(finite(c.adam_beta1) && c.adam_beta1 >= 0 && c.adam_beta1 < 1,
        "adam_beta1 must be in [0, 1)");
  check(finite(c.adam_beta2) && c.adam_beta2 >= 0 && c.adam_beta2 < 1,
        "adam_beta2 must be in [0, 1)");
  check(finite(c.adam_epsilon) && c.adam_epsilon > 0, "adam_epsilon must be > 0");
  check(finite(c.grad_clip_norm) && c.grad_clip_norm > 0, "grad_clip_norm must be > 0");
  check(c.target_update_every >= 1, "target_update_every must be >= 1 (1: no target network)");
  check(c.algorithm == Algorithm::dqn || c.target_update_every == 1,
        "NGDQN runs without a target network: target_update_every must be 1");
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
