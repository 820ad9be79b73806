// bench_inversion --regime: a short paper-regime run (10 episodes, every 5th update, fixed seed)
// and its replay. What the regime sets (N(0, 1) weights, the Krylov methods capped at 4
// iterations), that run.json records it, that explicit options override it, that the summary
// carries the paper-vs-ours table, and that unknown regimes and inits are refused.
#include <fisherkit/agent/config.hpp>
#include <fisherkit/fisher/fisher_log.hpp>
#include <fisherkit/test_support/run_tool.hpp>
#include <fisherkit/test_support/scratch_folder.hpp>
#include <fisherkit/test_support/shared_runs.hpp>
#include <fisherkit/test_support/study_outputs.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fisherkit::test_support::read_json;
using fisherkit::test_support::read_text;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::ToolRun;
using ::testing::HasSubstr;

const std::string kTool = std::string(FISHERKIT_BIN_DIR) + "/bench_inversion";
const fs::path kRoot = fisherkit::test_support::shared_runs_root("bench_inversion_regime", kTool);

ToolRun run(const std::string& args) {
  return fisherkit::test_support::run_tool("bench_inversion", fisherkit::test_support::words(args));
}

class Regime : public ::testing::Test {
 protected:
  // The run and its replay are shared by the test processes CTest starts
  // (test_support/shared_runs.hpp).
  static void SetUpTestSuite() {
    const auto status = fisherkit::test_support::run_once_per_build(
        kRoot, kTool,
        {{"live",
          [] {
            return run("--regime paper --episodes 10 --every 5 --seed 3 --out " + live().string())
                .exit_code;
          }},
         {"replay", [] {
            return run("--replay " + (live() / "fisher.h5").string() + " --no-figures --out " +
                       replay().string())
                .exit_code;
          }}});
    live_status = status[0];
    replay_status = status[1];
  }
  static inline int live_status = -1;
  static inline int replay_status = -1;
  static fs::path live() { return kRoot / "live"; }
  static fs::path replay() { return kRoot / "replay"; }
};

TEST_F(Regime, RunJsonRecordsTheRegimeItsInitAndItsStoppingRule) {
  ASSERT_EQ(live_status, 0);
  const nlohmann::json r = read_json(live() / "run.json");
  EXPECT_EQ(r["regime"], "paper");
  EXPECT_EQ(r["init"], "normal");
  EXPECT_EQ(r["maxit"], nlohmann::json::array({4}));  // a one-element list (the settings axes)
  EXPECT_EQ(r["solver_rtol"],
            nlohmann::json::array({1e-4}));  // the cap stops the solves, not the tolerance
  EXPECT_EQ(r["env"], "CartPole-v0");
  EXPECT_EQ(r["episodes"], 10);
  EXPECT_EQ(r["damping"], nlohmann::json::array({6.0}));
  EXPECT_EQ(r["stepper"], "cg");
}

TEST_F(Regime, TheKrylovSolvesStopAtFourIterations) {
  ASSERT_EQ(live_status, 0);
  std::ifstream in(live() / "per_update.csv");
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line.rfind("update,episode,method,step_norm,angle_to_exact,relative_residual,"
                       "iterations,",
                       0),
            0u)
      << line;
  int krylov = 0, at_the_cap = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f[2] != "cg" && f[2] != "minres-qlp") continue;
    ++krylov;
    const double iterations = std::stod(f[6]);
    EXPECT_LE(iterations, 4.0) << line;
    at_the_cap += iterations == 4.0;
  }
  EXPECT_GT(krylov, 0);
  EXPECT_GT(at_the_cap, 0);  // rtol 1e-4 is out of reach in 4 iterations
}

// θ at the first compared update (update 0, before its step) is θ₀: N(0, 1) weights and zero
// biases, the network's init_params on the run's init stream.
TEST_F(Regime, TheLoggedThetaZeroIsTheNormalInitialisation) {
  ASSERT_EQ(live_status, 0);
  const fisherkit::fisher::FisherLogReader log((live() / "fisher.h5").string());
  ASSERT_GT(log.count(), 0);
  const fisherkit::fisher::Snapshot first = log.read(0);
  ASSERT_EQ(first.update, 0);
  std::mt19937_64 rng(fisherkit::agent::stream_seed(3, 1));
  const fisherkit::fisher::Mlp& net = log.network();
  EXPECT_EQ(first.theta, net.init_params(rng, fisherkit::fisher::Init::normal));
  for (int l = 0; l < net.num_layers(); ++l)
    EXPECT_TRUE(first.theta.segment(net.bias_offset(l), net.fan_out(l)).isZero(0.0));
}

TEST_F(Regime, TheSummaryCarriesThePaperTableAndItsChecks) {
  ASSERT_EQ(live_status, 0);
  const nlohmann::json s = read_json(live() / "summary.json");
  ASSERT_TRUE(s.contains("paper_figure3")) << s.dump();
  const auto& p = s["paper_figure3"];
  std::vector<std::string> quantities;
  for (const auto& r : p["rows"]) quantities.push_back(r["quantity"]);
  EXPECT_THAT(quantities,
              ::testing::IsSupersetOf({"lambda_max", "damping_over_lambda_max", "angle.cg",
                                       "angle.minres-qlp", "step_norm_ratio.cg",
                                       "step_norm_ratio.minres-qlp", "seconds.gauss-jordan"}));
  ASSERT_EQ(p["checks"].size(), 4u);
  for (const auto& c : p["checks"]) EXPECT_TRUE(c["value"].is_number()) << c.dump();
  // The check's value is the summary's own median.
  EXPECT_EQ(p["checks"][0]["value"], s["lambda_max_exact"]["median"]);
  const std::string md = read_text(live() / "summary.md");
  EXPECT_THAT(md, HasSubstr("### Against the paper's Figure 3"));
  EXPECT_THAT(md, HasSubstr("| median λmax |"));
  EXPECT_THAT(read_text(live() / "inversion.gp"), HasSubstr("filledcurves"));
}

TEST_F(Regime, AReplayKeepsTheRecordedRegime) {
  ASSERT_EQ(replay_status, 0);
  const nlohmann::json r = read_json(replay() / "run.json");
  EXPECT_EQ(r["mode"], "replay");
  EXPECT_EQ(r["regime"], "paper");
  EXPECT_EQ(r["init"], "normal");
  EXPECT_EQ(r["maxit"], nlohmann::json::array({4}));  // a one-element list (the settings axes)
  EXPECT_TRUE(read_json(replay() / "summary.json").contains("paper_figure3"));
}

TEST(RegimeOptions, ExplicitOptionsOverrideTheRegime) {
  const ScratchFolder dir("bench");
  const ToolRun r =
      run("--regime paper --init glorot --maxit 7 --episodes 10 --every 5 --seed 3 "
          "--no-figures --out " +
          (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = read_json(dir / "out" / "run.json");
  EXPECT_EQ(j["regime"], "paper");
  EXPECT_EQ(j["init"], "glorot");
  EXPECT_EQ(j["maxit"], nlohmann::json::array({7}));
}

TEST(RegimeOptions, TheDefaultRegimeIsTodaysStudy) {
  const ScratchFolder dir("bench");
  const ToolRun r =
      run("--episodes 10 --every 5 --seed 3 --no-figures --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = read_json(dir / "out" / "run.json");
  EXPECT_EQ(j["regime"], "default");
  EXPECT_EQ(j["init"], "glorot");
  EXPECT_EQ(j["maxit"], nlohmann::json::array({50}));
  EXPECT_FALSE(read_json(dir / "out" / "summary.json").contains("paper_figure3"));
}

struct Refused {
  const char* args;
  const char* message;
};

class RegimeRefused : public ::testing::TestWithParam<Refused> {};

TEST_P(RegimeRefused, ExitsTwoNamingTheAllowedValuesAndWritesNothing) {
  const ScratchFolder dir("bench");
  std::string args = GetParam().args;
  if (const auto at = args.find("FILE"); at != std::string::npos) args.replace(at, 4, kTool);
  const fs::path out = dir / "out";
  const ToolRun r = run(args + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(GetParam().message));
  EXPECT_FALSE(fs::exists(out));
}

INSTANTIATE_TEST_SUITE_P(Cli, RegimeRefused,
                         ::testing::Values(Refused{"--regime fast", "known: default, paper"},
                                           Refused{"--regime Paper", "unknown regime 'Paper'"},
                                           Refused{"--init xavier",
                                                   "expected \"glorot\" or \"normal\""},
                                           Refused{"--replay FILE --regime paper", "excludes"}));

}  // namespace
