#include "fisherkit/agent/config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

using namespace fisherkit::agent;
using ::testing::HasSubstr;

// The paper's selected configurations (ngdqn.md §5 and §7), one row per preset × environment.
struct PresetRow {
  const char* preset;
  const char* env;
  double lr;
  int batch;
  int memory;
  const char* activation;
  std::vector<int> hidden;
  int episodes;
  bool adapt;
  double exploration_fraction;  // DQN only
  int target_update_every;
};

class PresetTable : public ::testing::TestWithParam<PresetRow> {};

TEST_P(PresetTable, ResolvesToThePapersSelectedConfiguration) {
  const PresetRow& r = GetParam();
  const Config c = make_preset(r.preset, r.env);
  EXPECT_EQ(c.preset, r.preset);
  EXPECT_EQ(c.env, r.env);
  EXPECT_DOUBLE_EQ(c.learning_rate, r.lr);
  EXPECT_EQ(c.batch_size, r.batch);
  EXPECT_EQ(c.memory_size, r.memory);
  EXPECT_EQ(c.activation, r.activation);
  EXPECT_EQ(c.hidden_layers, r.hidden);
  EXPECT_EQ(c.episodes, r.episodes);
  EXPECT_EQ(c.gamma, 1.0);
  EXPECT_EQ(c.target_update_every, r.target_update_every);
  const bool ng = std::string(r.preset).starts_with("ngdqn");
  if (ng) {
    EXPECT_EQ(c.algorithm, Algorithm::ngdqn);
    EXPECT_EQ(c.adapt_damping, r.adapt);
    EXPECT_EQ(c.solver, std::string(r.preset) == "ngdqn-cg" ? "cg" : "minres-qlp");
    EXPECT_DOUBLE_EQ(c.damping, 6.0);
    EXPECT_DOUBLE_EQ(c.learning_rate_decay, 7e-5);
    EXPECT_EQ(c.exploration, ExplorationKind::multiplicative);
    EXPECT_DOUBLE_EQ(c.epsilon_decay, 0.995);
    EXPECT_DOUBLE_EQ(c.epsilon_final, 0.02);
    EXPECT_EQ(c.epsilon_decay_every, DecayEvery::step);
    EXPECT_EQ(c.loss, LossKind::squared);
    EXPECT_EQ(c.learning_starts, 0);
  } else {
    EXPECT_EQ(c.algorithm, Algorithm::dqn);
    EXPECT_EQ(c.loss, LossKind::huber);
    EXPECT_EQ(c.grad_clip, ClipKind::per_tensor);
    EXPECT_DOUBLE_EQ(c.grad_clip_norm, 10.0);
    EXPECT_EQ(c.exploration, ExplorationKind::linear);
    EXPECT_DOUBLE_EQ(c.exploration_fraction, r.exploration_fraction);
    EXPECT_EQ(c.learning_starts, 1000);
    EXPECT_DOUBLE_EQ(c.learning_rate_decay, 0.0);
  }
  EXPECT_NO_THROW(validate(c));
}

INSTANTIATE_TEST_SUITE_P(
    Paper, PresetTable,
    ::testing::Values(
        PresetRow{
            "ngdqn-minresqlp", "CartPole-v0", 0.01, 128, 50000, "tanh", {64}, 2000, false, 0, 1},
        PresetRow{
            "ngdqn-minresqlp", "CartPole-v1", 0.01, 128, 50000, "tanh", {64}, 2000, true, 0, 1},
        PresetRow{
            "ngdqn-minresqlp", "Acrobot-v1", 1.0, 128, 50000, "tanh", {64, 64}, 10000, false, 0, 1},
        PresetRow{"ngdqn-minresqlp",
                  "LunarLander-v2",
                  0.01,
                  128,
                  50000,
                  "relu",
                  {256, 128},
                  10000,
                  false,
                  0,
                  1},
        PresetRow{"ngdqn-cg", "CartPole-v0", 0.01, 128, 50000, "tanh", {64}, 2000, false, 0, 1},
        PresetRow{"ngdqn-cg", "CartPole-v1", 0.01, 128, 50000, "tanh", {64}, 2000, false, 0, 1},
        PresetRow{"ngdqn-cg", "Acrobot-v1", 0.1, 128, 50000, "tanh", {64, 64}, 10000, false, 0, 1},
        PresetRow{
            "ngdqn-cg", "LunarLander-v2", 0.01, 128, 50000, "tanh", {256, 128}, 10000, false, 0, 1},
        PresetRow{"dqn", "CartPole-v0", 1e-7, 128, 2500, "tanh", {64}, 2000, false, 0.01, 1},
        PresetRow{"dqn", "CartPole-v1", 1e-8, 32, 50000, "tanh", {64}, 2000, false, 0.1, 1},
        PresetRow{"dqn", "Acrobot-v1", 1e-5, 128, 50000, "relu", {64, 64}, 10000, false, 0.01, 1},
        PresetRow{
            "dqn", "LunarLander-v2", 1e-5, 128, 2500, "tanh", {256, 128}, 10000, false, 0.01, 1},
        PresetRow{
            "dqn-target", "CartPole-v0", 1e-3, 128, 50000, "tanh", {64}, 2000, false, 0.01, 500},
        PresetRow{
            "dqn-target", "CartPole-v1", 1e-3, 32, 50000, "tanh", {64}, 2000, false, 0.01, 500},
        PresetRow{
            "dqn-target", "Acrobot-v1", 1e-3, 32, 50000, "tanh", {64, 64}, 10000, false, 0.01, 500},
        PresetRow{"dqn-target",
                  "LunarLander-v2",
                  1e-4,
                  128,
                  50000,
                  "relu",
                  {256, 128},
                  10000,
                  false,
                  0.1,
                  10000}));

TEST(Presets, UnknownNamesAreRejectedNamingTheKnownOnes) {
  try {
    make_preset("ngdqn-lbfgs", "CartPole-v0");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("ngdqn-lbfgs"));
    EXPECT_THAT(e.what(), HasSubstr("ngdqn-minresqlp"));
  }
  EXPECT_THROW(make_preset("dqn", "Pong-v0"), std::invalid_argument);
}

TEST(Overrides, ParseEachFieldTypeAndKeepTheRest) {
  Config c = make_preset("ngdqn-minresqlp", "CartPole-v0");
  apply_override(c, "learning_rate=0.5");
  apply_override(c, "batch_size=32");
  apply_override(c, "adapt_damping=true");
  apply_override(c, "hidden_layers=32,16");
  apply_override(c, "solver=cg");
  apply_override(c, "epsilon_decay_every=episode");
  apply_override(c, "seed=12345678901");
  EXPECT_DOUBLE_EQ(c.learning_rate, 0.5);
  EXPECT_EQ(c.batch_size, 32);
  EXPECT_TRUE(c.adapt_damping);
  EXPECT_EQ(c.hidden_layers, (std::vector<int>{32, 16}));
  EXPECT_EQ(c.solver, "cg");
  EXPECT_EQ(c.epsilon_decay_every, DecayEvery::episode);
  EXPECT_EQ(c.seed, 12345678901ULL);
  EXPECT_EQ(c.memory_size, 50000);
  apply_override(c, "hidden_layers=[8]");
  EXPECT_EQ(c.hidden_layers, (std::vector<int>{8}));
}

TEST(Overrides, UnknownKeysMalformedValuesAndOutOfRangeAreRejected) {
  Config c = make_preset("dqn", "CartPole-v0");
  EXPECT_THROW(apply_override(c, "learning_rat=0.1"), std::invalid_argument);
  EXPECT_THROW(apply_override(c, "learning_rate"), std::invalid_argument);
  EXPECT_THROW(apply_override(c, "learning_rate=fast"), std::invalid_argument);
  EXPECT_THROW(apply_override(c, "batch_size=1.5"), std::invalid_argument);
  EXPECT_THROW(apply_override(c, "batch_size=0"), std::invalid_argument);
  EXPECT_THROW(apply_override(c, "gamma=1.5"), std::invalid_argument);
  EXPECT_THROW(apply_override(c, "solver=qr"), std::invalid_argument);
  EXPECT_THROW(apply_override(c, "loss=l1"), std::invalid_argument);
  EXPECT_THROW(apply_override(c, "adapt_damping=maybe"), std::invalid_argument);
  EXPECT_THROW(apply_override(c, "hidden_layers=64,x"), std::invalid_argument);
  EXPECT_THROW(apply_override(c, "learning_rate=nan"), std::invalid_argument);
  EXPECT_THROW(apply_override(c, "seed=-1"), std::invalid_argument);
  // A rejected override leaves the configuration as it was.
  EXPECT_EQ(c.batch_size, 128);
  EXPECT_DOUBLE_EQ(c.gamma, 1.0);
}

TEST(Validation, ListsEveryProblem) {
  Config c;
  c.batch_size = 0;
  c.learning_rate = -1;
  c.activation = "sigmoid";
  try {
    validate(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("batch_size"));
    EXPECT_THAT(e.what(), HasSubstr("learning_rate"));
    EXPECT_THAT(e.what(), HasSubstr("activation"));
  }
}

namespace {

// The message of validate(c), or "" when it accepts c.
std::string refusal(const Config& c) {
  try {
    validate(c);
    return "";
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
}

}  // namespace

// Every store a run sizes from its configuration holds at most kMaxStoreValues (2^31) values; the
// refusal names the field that sizes it. CartPole: 4 observations, 2 actions.
TEST(Validation, TheReplayMemoryIsBoundedAt2To31Values) {
  Config c = make_preset("ngdqn-cg", "CartPole-v0");
  c.memory_size = 2147483648 / 11;  // 11 values a transition: 2 × 4 observations + 3
  EXPECT_EQ(refusal(c), "");
  c.memory_size += 1;
  EXPECT_THAT(refusal(c), HasSubstr("memory_size: the replay memory"));
  EXPECT_THAT(refusal(c), HasSubstr("more than 2^31"));
  c.memory_size = 2000000000;  // the fuzzers' G: 64 GB
  EXPECT_THAT(refusal(c), HasSubstr("memory_size"));
}

TEST(Validation, TheParameterVectorsAreBoundedAt2To31Values) {
  Config c = make_preset("dqn-target", "CartPole-v0");
  c.hidden_layers = {2000000000};  // the fuzzers' G: 112 GB
  EXPECT_THAT(refusal(c), HasSubstr("hidden_layers: the parameter vectors"));
  // θ, the target's θ and Adam's moments: 4 vectors of P = 5 w + (w + 1) 2 = 7 w + 2. (A small
  // minibatch keeps its activations, 16 × (w + 6) values, within their own bound.)
  c.batch_size = 16;
  c.hidden_layers = {(536870912 - 2) / 7};
  EXPECT_EQ(refusal(c), "");
  c.hidden_layers = {(536870912 - 2) / 7 + 1};
  EXPECT_THAT(refusal(c), HasSubstr("hidden_layers"));
  c.hidden_layers = {40000, 40000};  // no width too wide, their product is
  EXPECT_THAT(refusal(c), HasSubstr("hidden_layers"));
}

TEST(Validation, AMinibatchsActivationsAreBoundedAt2To31Values) {
  Config c = make_preset("ngdqn-cg", "CartPole-v0");
  c.memory_size = 100000000;
  c.batch_size = 100000000;  // × (4 + 64 + 2) units
  EXPECT_THAT(refusal(c), HasSubstr("batch_size: a minibatch's activations"));
  c.batch_size = 2147483648 / 70;
  EXPECT_EQ(refusal(c), "");
}

TEST(Validation, WhatTheNaturalGradientSolverFormsIsBoundedAt2To31Values) {
  Config c = make_preset("ngdqn-cg", "CartPole-v0");
  c.hidden_layers = {20000};  // P = 140,002: matrix-free CG needs no P × P matrix
  EXPECT_EQ(refusal(c), "");
  c.solver = "cholesky";  // the explicit F: P² = 2·10¹⁰ values
  EXPECT_THAT(refusal(c), HasSubstr("solver: the cholesky solver's explicit F"));
  c = make_preset("ngdqn-cg", "CartPole-v0");
  c.solver = "woodbury";  // the Gram J Jᵀ of (2 n)² values
  c.memory_size = c.batch_size = 25000;
  EXPECT_THAT(refusal(c), HasSubstr("solver: the woodbury solver's Gram"));
  c.memory_size = c.batch_size = 23000;
  EXPECT_EQ(refusal(c), "");
  // The paper's largest network, LunarLander's [256, 128], with an exact solver: 1.3·10⁹ values.
  c = make_preset("ngdqn-cg", "LunarLander-v2");
  c.solver = "cholesky";
  EXPECT_EQ(refusal(c), "");
}

TEST(Validation, AConfigJsonBeyondTheBoundsIsRefusedNamingTheField) {
  auto j = to_json(make_preset("ngdqn-cg", "CartPole-v0"));
  j["memory_size"] = 2000000000;
  try {
    config_from_json(j);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("memory_size"));
  }
}

TEST(ConfigJson, RoundTripsEveryField) {
  Config c = make_preset("dqn-target", "Acrobot-v1");
  c.seed = 99;
  c.bootstrap_on_truncated = true;
  const Config back = config_from_json(to_json(c));
  EXPECT_EQ(to_json(back), to_json(c));
  for (const char* key : {"preset", "env", "seed", "episodes", "solver", "learning_rate"})
    EXPECT_TRUE(to_json(c).contains(key)) << key;
}

TEST(ConfigJson, RejectsUnknownAndMissingFields) {
  auto j = to_json(Config{});
  j["colour"] = "blue";
  EXPECT_THROW(config_from_json(j), std::invalid_argument);
  auto k = to_json(Config{});
  k.erase("gamma");
  EXPECT_THROW(config_from_json(k), std::invalid_argument);
  auto w = to_json(Config{});
  w["batch_size"] = "many";
  EXPECT_THROW(config_from_json(w), std::invalid_argument);
}

TEST(ConfigInit, IsGlorotByDefaultAndNormalByOverride) {
  Config c = make_preset("ngdqn-cg", "CartPole-v0");
  EXPECT_EQ(c.init, fisherkit::fisher::Init::glorot);
  EXPECT_EQ(to_json(c)["init"], "glorot");
  apply_override(c, "init=normal");
  EXPECT_EQ(c.init, fisherkit::fisher::Init::normal);
  EXPECT_EQ(config_from_json(to_json(c)).init, fisherkit::fisher::Init::normal);
  try {
    apply_override(c, "init=xavier");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("'xavier'"));
    EXPECT_THAT(e.what(), HasSubstr("glorot, normal"));
  }
  EXPECT_EQ(c.init, fisherkit::fisher::Init::normal);  // a refused override changes nothing
}

TEST(ConfigInit, AConfigurationWrittenBeforeTheSettingReadsAsGlorot) {
  Config c = make_preset("ngdqn-cg", "CartPole-v0");
  auto j = to_json(c);
  j.erase("init");
  EXPECT_EQ(config_from_json(j).init, fisherkit::fisher::Init::glorot);
  j["init"] = "uniform";
  EXPECT_THROW(config_from_json(j), std::invalid_argument);
}

TEST(ConfigDampingMax, BoundsTheInitialDampingAndReadsAsTheDefaultWhenAbsent) {
  Config c = make_preset("ngdqn-minresqlp", "CartPole-v1");
  EXPECT_TRUE(c.adapt_damping);
  EXPECT_DOUBLE_EQ(c.damping_max, 1e30);
  auto j = to_json(c);
  j.erase("damping_max");  // a configuration written before the setting
  EXPECT_DOUBLE_EQ(config_from_json(j).damping_max, 1e30);
  try {
    apply_override(c, "damping_max=1");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("damping must be <= damping_max"));
  }
  EXPECT_THROW(apply_override(c, "damping_max=0"), std::invalid_argument);
  apply_override(c, "damping_max=6");
  EXPECT_DOUBLE_EQ(c.damping_max, 6.0);
}

TEST(Seeds, EpisodeSeedsDifferAcrossEpisodesAndRunsAndRepeat) {
  EXPECT_EQ(episode_seed(1, 5), episode_seed(1, 5));
  EXPECT_NE(episode_seed(1, 5), episode_seed(1, 6));
  EXPECT_NE(episode_seed(1, 5), episode_seed(2, 5));
  EXPECT_NE(stream_seed(1, 1), stream_seed(1, 2));
}
