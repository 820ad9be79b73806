// A spec expanded into runs: the stable folder names, the order, each run's configuration as the
// agent resolves it, the ngdqn arguments, values refused by the agent, and the shipped specs.
#include "fisherkit/sweep/plan.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

namespace fsw = fisherkit::sweep;
namespace agent = fisherkit::agent;
using nlohmann::json;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

namespace {

fsw::Plan plan_of(const json& j) {
  return fsw::make_plan(fsw::parse_spec(j, "test"));
}

std::vector<std::string> names(const fsw::Plan& p) {
  std::vector<std::string> out;
  for (const auto& r : p.runs) out.push_back(r.name);
  return out;
}

std::string refusal(const json& j) {
  try {
    plan_of(j);
  } catch (const fsw::SpecError& e) {
    return e.what();
  }
  return "accepted";
}

fsw::Plan shipped(const std::string& file) {
  return fsw::make_plan(fsw::read_spec(std::string(FISHERKIT_SOURCE_DIR) + "/sweeps/" + file));
}

}  // namespace

TEST(SweepPlan, NamesFoldersFromTheParametersInAStableOrder) {
  const json j = {{"envs", {"CartPole-v0"}},
                  {"presets", {"ngdqn-cg", "dqn"}},
                  {"seeds", {2, 10}},
                  {"grid", {{"learning_rate", {0.1, 1e-8}}}},
                  {"set", {{"hidden_layers", {64, 64}}, {"adapt_damping", true}}}};
  const auto p = plan_of(j);
  const std::string common = "__adapt_damping=true__hidden_layers=64x64__learning_rate=";
  EXPECT_THAT(names(p), ElementsAre("CartPole-v0__ngdqn-cg" + common + "0.1__seed-2",
                                    "CartPole-v0__ngdqn-cg" + common + "0.1__seed-10",
                                    "CartPole-v0__ngdqn-cg" + common + "1e-08__seed-2",
                                    "CartPole-v0__ngdqn-cg" + common + "1e-08__seed-10",
                                    "CartPole-v0__dqn" + common + "0.1__seed-2",
                                    "CartPole-v0__dqn" + common + "0.1__seed-10",
                                    "CartPole-v0__dqn" + common + "1e-08__seed-2",
                                    "CartPole-v0__dqn" + common + "1e-08__seed-10"));
  // The same spec written with its keys in another order plans the same folders.
  const json reordered = json::parse(
      R"({"set": {"adapt_damping": true, "hidden_layers": [64, 64]}, "grid": {"learning_rate": [0.1, 1e-8]},
          "seeds": [2, 10], "presets": ["ngdqn-cg", "dqn"], "envs": ["CartPole-v0"]})");
  EXPECT_EQ(names(plan_of(reordered)), names(p));
}

TEST(SweepPlan, WritesValuesAsNgdqnReadsThemBack) {
  EXPECT_EQ(fsw::override_text(json(0.1)), "0.1");
  EXPECT_EQ(fsw::override_text(json(1e-8)), "1e-08");
  EXPECT_EQ(fsw::override_text(json(1.0)), "1");
  EXPECT_EQ(fsw::override_text(json(50000)), "50000");
  EXPECT_EQ(fsw::override_text(json(true)), "true");
  EXPECT_EQ(fsw::override_text(json("relu")), "relu");
  EXPECT_EQ(fsw::override_text(json({256, 128})), "256,128");
  for (double v : {0.1, 1e-8, 5e-06, 0.0005, 1.0 / 3.0, 7e-5}) {
    agent::Config c;
    agent::apply_override(c, "learning_rate=" + fsw::override_text(json(v)));
    EXPECT_EQ(c.learning_rate, v);
  }
}

TEST(SweepPlan, ResolvesEachRunAsNgdqnTrainDoes) {
  const json j = {{"envs", {"Acrobot-v1", "CartPole-v0"}},
                  {"presets", {"dqn-target"}},
                  {"seeds", {3}},
                  {"episodes", {{"CartPole-v0", 7}}},
                  {"set", {{"batch_size", 16}}},
                  {"checkpoint_every", 4}};
  const auto p = plan_of(j);
  ASSERT_EQ(p.runs.size(), 2u);
  const auto& acrobot = p.runs[0];
  agent::Config expected = agent::make_preset("dqn-target", "Acrobot-v1");
  expected.seed = 3;
  expected.batch_size = 16;
  EXPECT_EQ(acrobot.config_json, agent::to_json(expected));
  EXPECT_EQ(acrobot.episodes, 10000);  // the preset's
  EXPECT_EQ(p.runs[1].episodes, 7);
  const auto args = fsw::fresh_arguments(p, p.runs[1], "/x/runs/r");
  EXPECT_EQ(args, (std::vector<std::string>{
                      "train", "--preset", "dqn-target", "--env", "CartPole-v0", "--episodes", "7",
                      "--seed", "3", "--set", "batch_size=16", "--checkpoint-every", "4",
                      "--progress", "plain", "--force", "--out", "/x/runs/r"}));
  EXPECT_THAT(
      fsw::resume_arguments(p.runs[1], "/x/runs/r"),
      ElementsAre("train", "--resume", "/x/runs/r", "--progress", "plain", "--time-budget", "0"));
}

// A run with a time budget gets it on every start, and on every resume the spec's value wins over
// the one its folder recorded: raising it in the spec extends the run.
TEST(SweepPlan, PassesTheTimeBudgetOnStartAndResume) {
  const json j = {{"envs", {"CartPole-v0", "LunarLander-v2"}},
                  {"presets", {"ngdqn-cg"}},
                  {"seeds", {1}},
                  {"time_budget", {{"LunarLander-v2", 21600}}}};
  const auto p = plan_of(j);
  ASSERT_EQ(p.runs.size(), 2u);
  EXPECT_EQ(p.runs[0].time_budget_seconds, 0);
  EXPECT_EQ(p.runs[1].time_budget_seconds, 21600);
  const auto cartpole = fsw::fresh_arguments(p, p.runs[0], "/r");
  EXPECT_EQ(std::count(cartpole.begin(), cartpole.end(), "--time-budget"), 0);
  const auto lunar = fsw::fresh_arguments(p, p.runs[1], "/r");
  const auto at = std::find(lunar.begin(), lunar.end(), "--time-budget");
  ASSERT_NE(at, lunar.end());
  EXPECT_EQ(*(at + 1), "21600");
  EXPECT_THAT(
      fsw::resume_arguments(p.runs[1], "/r"),
      ElementsAre("train", "--resume", "/r", "--progress", "plain", "--time-budget", "21600"));
  // The folder name does not carry the budget: a rerun with another budget finds the same run.
  EXPECT_EQ(p.runs[1].name, "LunarLander-v2__ngdqn-cg__seed-1");
}

TEST(SweepPlan, LogsFisherSnapshotsOfNaturalGradientRunsOnly) {
  const json j = {{"envs", {"CartPole-v0"}},
                  {"presets", {"ngdqn-minresqlp", "dqn"}},
                  {"seeds", {1}},
                  {"log_fisher", true},
                  {"log_every", 10},
                  {"log_episodes", 3}};
  const auto p = plan_of(j);
  const auto ng = fsw::fresh_arguments(p, p.runs[0], "/r");
  EXPECT_THAT(
      std::vector<std::string>(ng.begin() + 11, ng.begin() + 17),
      ElementsAre("--log-fisher", "/r/fisher.h5", "--log-every", "10", "--log-episodes", "3"));
  const auto dqn = fsw::fresh_arguments(p, p.runs[1], "/r");
  EXPECT_EQ(std::count(dqn.begin(), dqn.end(), "--log-fisher"), 0);
}

TEST(SweepPlan, RefusesValuesTheAgentRefusesNamingKeyValueAndRuns) {
  const json base = {
      {"envs", {"CartPole-v0", "Acrobot-v1"}}, {"presets", {"ngdqn-cg"}}, {"seeds", {1, 2}}};
  json j = base;
  j["grid"] = {{"learning_rate", {0.1, 0}}};
  EXPECT_THAT(refusal(j), AllOf(HasSubstr("grid.learning_rate = 0: "),
                                HasSubstr("learning_rate must be finite and > 0"),
                                HasSubstr("(4 runs, e.g. CartPole-v0__ngdqn-cg__learning_rate=0__"
                                          "seed-1)")));
  j = base;
  j["set"] = {{"batch_size", 1.5}};
  EXPECT_THAT(refusal(j), HasSubstr("set.batch_size = 1.5: expected an integer"));
  j["set"] = {{"adapt_damping", 1}};
  EXPECT_THAT(refusal(j), HasSubstr("set.adapt_damping = 1: expected true or false"));
  j["set"] = {{"activation", "sigmoid"}};
  EXPECT_THAT(refusal(j), HasSubstr("activation must be tanh or relu"));
  j["set"] = {{"memory_size", 64}};
  EXPECT_THAT(refusal(j), HasSubstr("memory_size must be >= batch_size"));
}

TEST(SweepPlan, RefusesTwoRunsInOneFolder) {
  json j = {{"envs", {"CartPole-v0"}}, {"presets", {"dqn"}}, {"seeds", {1}}};
  j["parts"] = json::array({json::object({{"seeds", {1, 2}}}), json::object({{"seeds", {2}}})});
  EXPECT_THAT(refusal(j), HasSubstr("two runs would share the folder CartPole-v0__dqn__seed-2 "
                                    "(parts 0 and 1 overlap)"));
}

TEST(SweepPlan, ShortensLongNamesWithAHashOfTheFullName) {
  std::vector<fsw::Override> many;
  for (int i = 0; i < 12; ++i) many.push_back({"field_number_" + std::to_string(i), "123456"});
  const auto a = fsw::run_name("CartPole-v0", "dqn", many, 4);
  EXPECT_LE(a.size(), 220u);
  EXPECT_THAT(a, AllOf(HasSubstr("CartPole-v0__dqn__field_number_0=123456"), HasSubstr("__h")));
  EXPECT_EQ(a.substr(a.size() - 8), "__seed-4");
  EXPECT_EQ(fsw::run_name("CartPole-v0", "dqn", many, 4), a);
  many.back().value = "123457";
  EXPECT_NE(fsw::run_name("CartPole-v0", "dqn", many, 4), a);
  EXPECT_EQ(fsw::run_name("Acrobot-v1", "dqn", {{"activation", "a b/c"}}, 0),
            "Acrobot-v1__dqn__activation=a_b_c__seed-0");
}

TEST(SweepPlan, TheShippedSpecsPlanThePapersRuns) {
  const auto fig2 = shipped("paper-figure2.json");
  EXPECT_EQ(fig2.runs.size(), 4u * 4u * 10u);
  std::map<std::string, std::set<int>> episodes;
  for (const auto& r : fig2.runs) {
    episodes[r.env].insert(r.episodes);
    EXPECT_TRUE(r.overrides.empty());
    EXPECT_EQ(r.config_json, [&] {
      auto c = agent::make_preset(r.preset, r.env);
      c.seed = r.seed;
      return agent::to_json(c);
    }());
  }
  EXPECT_EQ(episodes["CartPole-v0"], std::set<int>{2000});
  EXPECT_EQ(episodes["CartPole-v1"], std::set<int>{2000});
  EXPECT_EQ(episodes["Acrobot-v1"], std::set<int>{10000});
  EXPECT_EQ(episodes["LunarLander-v2"], std::set<int>{10000});
  EXPECT_EQ(fig2.runs.front().name, "CartPole-v0__ngdqn-minresqlp__seed-1");

  // The 6-hour LunarLander runs are paper-figure2.json's runs of the same name, with a budget.
  const auto lunar = shipped("figure2-lunarlander-6h.json");
  ASSERT_EQ(lunar.runs.size(), 2u);
  for (const auto& r : lunar.runs) {
    EXPECT_EQ(r.time_budget_seconds, 6 * 3600);
    const auto* same = fig2.find(r.name);
    ASSERT_NE(same, nullptr) << r.name;
    EXPECT_EQ(same->config_json, r.config_json);
  }

  // Table 3: MinresQLP 3 x 2 x 2 x 2 x 2, LinCG 2 x 2 x 2 (footnote 6), per environment.
  EXPECT_EQ(shipped("paper-grid-ngdqn.json").runs.size(), 4u * (48u + 8u));
  // Table 4: no target network 10 lr x 3 x 2 x 3 memories x 2; with them 6 lr x ... x 3 TNUF.
  const auto dqn = shipped("paper-grid-dqn.json");
  EXPECT_EQ(dqn.runs.size(), 4u * (360u + 648u));
  std::size_t longest = 0;
  for (const auto& r : dqn.runs) longest = std::max(longest, r.name.size());
  EXPECT_LT(longest, 220u) << "readable names, no hash";
}
