// The shape of a sweep spec: keys, types, per-environment episodes, parts, and every problem
// reported at once, each naming its key and value.
#include "fisherkit/sweep/spec.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fsw = fisherkit::sweep;
using nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;

namespace {

json minimal() {
  return {{"envs", {"CartPole-v0"}}, {"presets", {"ngdqn-cg"}}, {"seeds", {1, 2}}};
}

// The problems of a spec that must be refused, joined.
std::string problems(const json& j) {
  try {
    fsw::parse_spec(j);
  } catch (const fsw::SpecError& e) {
    std::string all;
    for (const auto& p : e.problems()) all += p + "\n";
    return all;
  }
  return "accepted";
}

}  // namespace

TEST(SweepSpec, AMinimalSpecTakesTheDefaults) {
  const auto spec = fsw::parse_spec(minimal(), "tiny");
  EXPECT_EQ(spec.name, "tiny");
  EXPECT_EQ(spec.checkpoint_every, 50);
  EXPECT_FALSE(spec.log_fisher);
  EXPECT_FALSE(spec.paper_reference);
  ASSERT_EQ(spec.parts.size(), 1u);
  EXPECT_EQ(spec.parts[0].envs, std::vector<std::string>{"CartPole-v0"});
  EXPECT_EQ(spec.parts[0].seeds, (std::vector<std::uint64_t>{1, 2}));
  EXPECT_FALSE(spec.parts[0].episodes);  // the preset's
  EXPECT_TRUE(spec.parts[0].grid.empty());
  EXPECT_EQ(spec.source, minimal());
}

TEST(SweepSpec, ReadsEveryKey) {
  json j = minimal();
  j["name"] = "full";
  j["description"] = "all keys";
  j["episodes"] = 20;
  j["grid"] = {{"learning_rate", {0.01, 0.1}},
               {"hidden_layers", json::array({json::array({64}), json::array({64, 64})})}};
  j["set"] = {{"batch_size", 32}, {"adapt_damping", true}, {"activation", "relu"}};
  j["checkpoint_every"] = 0;
  j["log_fisher"] = true;
  j["log_every"] = 5;
  j["log_episodes"] = 2;
  j["paper_reference"] = true;
  const auto spec = fsw::parse_spec(j);
  EXPECT_EQ(spec.name, "full");
  EXPECT_EQ(spec.checkpoint_every, 0);
  EXPECT_TRUE(spec.log_fisher);
  EXPECT_EQ(spec.log_every, 5);
  EXPECT_EQ(spec.log_episodes, 2);
  EXPECT_TRUE(spec.paper_reference);
  const auto& p = spec.parts.at(0);
  EXPECT_EQ(p.episodes, 20);
  EXPECT_EQ(p.grid.at("learning_rate").size(), 2u);
  EXPECT_EQ(p.grid.at("hidden_layers").at(1), json({64, 64}));
  EXPECT_EQ(p.set.at("activation"), "relu");
}

TEST(SweepSpec, EpisodesPerEnvironment) {
  json j = minimal();
  j["envs"] = {"CartPole-v0", "Acrobot-v1"};
  j["episodes"] = {{"CartPole-v0", 300}};
  const auto spec = fsw::parse_spec(j);
  EXPECT_FALSE(spec.parts[0].episodes);
  EXPECT_EQ(spec.parts[0].episodes_by_env, (std::map<std::string, int>{{"CartPole-v0", 300}}));

  j["episodes"] = {{"LunarLander-v2", 5}};
  EXPECT_THAT(problems(j), HasSubstr("episodes.LunarLander-v2: 'LunarLander-v2' is not one of the "
                                     "spec's envs"));
  j["episodes"] = {{"Pong-v0", 5}};
  EXPECT_THAT(problems(j), HasSubstr("episodes: unknown environment 'Pong-v0'"));
  j["episodes"] = {{"CartPole-v0", 0}};
  EXPECT_THAT(problems(j), HasSubstr("episodes.CartPole-v0: 0 is out of range"));
  j["episodes"] = 2.5;
  EXPECT_THAT(problems(j), HasSubstr("episodes: expected an integer, got 2.5"));
}

TEST(SweepSpec, TimeBudgetForEveryRunOrPerEnvironment) {
  json j = minimal();
  j["time_budget"] = 3600;
  EXPECT_EQ(fsw::parse_spec(j).parts[0].time_budget, 3600);
  j["envs"] = {"CartPole-v0", "LunarLander-v2"};
  j["time_budget"] = {{"LunarLander-v2", 21600}};
  const auto spec = fsw::parse_spec(j);
  EXPECT_FALSE(spec.parts[0].time_budget);
  EXPECT_EQ(spec.parts[0].time_budget_by_env,
            (std::map<std::string, int>{{"LunarLander-v2", 21600}}));

  j["time_budget"] = {{"Acrobot-v1", 60}};
  EXPECT_THAT(problems(j),
              HasSubstr("time_budget.Acrobot-v1: 'Acrobot-v1' is not one of the spec's envs"));
  j["time_budget"] = 0;
  EXPECT_THAT(problems(j), HasSubstr("time_budget: 0 is out of range"));
  j["time_budget"] = "6h";
  EXPECT_THAT(problems(j), HasSubstr("time_budget: expected an integer, got \"6h\""));
  j["time_budget"] = 60;
  j["parts"] = {{{"envs", {"LunarLander-v2"}}, {"time_budget", {{"LunarLander-v2", -1}}}}};
  EXPECT_THAT(problems(j), HasSubstr("parts[0].time_budget.LunarLander-v2: -1 is out of range"));
}

TEST(SweepSpec, RefusesUnknownKeysAndBadValuesNamingEachAtOnce) {
  json j = minimal();
  j["grdi"] = json::object();
  j["presets"] = {"ngdqn-cg", "ngdqn-lbfgs"};
  j["seeds"] = {1, -3, 1};
  j["grid"] = {{"lerning_rate", {0.1}}, {"batch_size", json::array()}, {"damping", {1, 1}}};
  j["set"] = {{"gamma", json::object({{"a", 1}})}, {"seed", 4}};
  j["checkpoint_every"] = -1;
  j["log_every"] = 3;
  j["paper_reference"] = "yes";
  const std::string all = problems(j);
  EXPECT_THAT(all, AllOf(HasSubstr("unknown key 'grdi' (known: name, description, envs"),
                         HasSubstr("presets[1]: unknown preset 'ngdqn-lbfgs' (known: "
                                   "ngdqn-minresqlp, ngdqn-cg, dqn, dqn-target)"),
                         HasSubstr("seeds[1]: expected a non-negative integer, got -3"),
                         HasSubstr("seeds[2]: seed 1 is listed twice"),
                         HasSubstr("grid.lerning_rate: unknown ngdqn config field 'lerning_rate'"),
                         HasSubstr("grid.batch_size: expected a non-empty list of values"),
                         HasSubstr("grid.damping[1]: 1 is listed twice"),
                         HasSubstr("set.gamma: expected a number, true/false, a string or a list "
                                   "of integers, got {\"a\":1}"),
                         HasSubstr("set.seed: 'seed' is not an override here (use \"seeds\")"),
                         HasSubstr("checkpoint_every: -1 is out of range"),
                         HasSubstr("log_every: needs \"log_fisher\": true"),
                         HasSubstr("paper_reference: expected true or false, got \"yes\"")));
}

TEST(SweepSpec, RefusesAMissingAxisAndAKeyInBothGridAndSet) {
  EXPECT_THAT(problems({{"envs", {"CartPole-v0"}}, {"presets", {"dqn"}}}),
              HasSubstr("the spec: no \"seeds\""));
  json j = minimal();
  j["grid"] = {{"batch_size", {32, 128}}};
  j["set"] = {{"batch_size", 64}};
  EXPECT_THAT(problems(j), HasSubstr("set.batch_size: also in grid"));
  EXPECT_THAT(problems(json::array()), HasSubstr("a spec must be a JSON object"));
  EXPECT_THAT(problems({{"envs", "CartPole-v0"}, {"presets", {"dqn"}}, {"seeds", {1}}}),
              HasSubstr("envs: expected a non-empty list of environment names"));
}

TEST(SweepSpec, PartsInheritTheTopLevelAndReplaceWhatTheyName) {
  json j = minimal();
  j["episodes"] = 10;
  j["grid"] = {{"learning_rate", {0.01, 0.1}}, {"activation", {"tanh", "relu"}}};
  j["set"] = {{"batch_size", 32}};
  j["parts"] = json::array(
      {json::object({{"presets", {"dqn"}}, {"grid", {{"learning_rate", {1e-5}}}}}),
       json::object({{"seeds", {7}}, {"set", {{"activation", "relu"}}}, {"episodes", 5}})});
  const auto spec = fsw::parse_spec(j);
  ASSERT_EQ(spec.parts.size(), 2u);
  const auto& a = spec.parts[0];
  EXPECT_EQ(a.presets, std::vector<std::string>{"dqn"});
  EXPECT_EQ(a.seeds, (std::vector<std::uint64_t>{1, 2}));
  EXPECT_EQ(a.episodes, 10);
  EXPECT_EQ(a.grid.at("learning_rate"), std::vector<json>{1e-5});
  EXPECT_EQ(a.grid.at("activation").size(), 2u);
  EXPECT_EQ(a.set.at("batch_size"), 32);
  const auto& b = spec.parts[1];
  EXPECT_EQ(b.presets, std::vector<std::string>{"ngdqn-cg"});
  EXPECT_EQ(b.seeds, std::vector<std::uint64_t>{7});
  EXPECT_EQ(b.episodes, 5);
  EXPECT_EQ(b.grid.count("activation"), 0u);  // replaced by the part's set
  EXPECT_EQ(b.set.at("activation"), "relu");

  j["parts"] = json::array({json::object({{"checkpoint_every", 5}})});
  EXPECT_THAT(problems(j), HasSubstr("parts[0].unknown key 'checkpoint_every'"));
  j["parts"] = json::array();
  EXPECT_THAT(problems(j), HasSubstr("parts: expected a non-empty list of objects"));
}

TEST(SweepSpec, ReadSpecNamesTheFile) {
  try {
    fsw::read_spec("/nonexistent/spec.json");
    FAIL() << "no SpecError";
  } catch (const fsw::SpecError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/spec.json: cannot be read"));
  }
}
