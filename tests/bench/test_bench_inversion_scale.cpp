// bench_inversion beyond CartPole: a short LunarLander-v2 run (p = 35,716, m = 512) with exact
// angles from the Gram reference for every method that runs and the p x p methods skipped with
// their reasons; the budget's skip and every-K-th decisions on the CartPole net, written into
// summary.md and summary.json and reproduced by a replay; the new options' bad values.
#include <fisherkit/bench/method.hpp>
#include <fisherkit/test_support/run_tool.hpp>
#include <fisherkit/test_support/study_outputs.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fisherkit::test_support::Csv;
using fisherkit::test_support::read_csv;
using fisherkit::test_support::read_json;
using fisherkit::test_support::read_text;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::ToolRun;
using fisherkit::test_support::write_file;

ToolRun run(const std::string& args) {
  return fisherkit::test_support::run_tool("bench_inversion", fisherkit::test_support::words(args));
}

// Two episodes, compared at updates 0 and 100, CG capped at 10 iterations to keep the training
// short: the test is about the comparison at p = 35,716, not the agent.
TEST(BenchInversionScale, LunarLanderGetsExactAnglesAndSkipsThePxPMethods) {
  const ScratchFolder dir("bench");
  const fs::path out = dir / "lunar";
  const ToolRun r =
      run("--env LunarLander-v2 --episodes 2 --every 100 --maxit 10 --seed 1 "
          "--no-figures --out " +
          out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("gauss-jordan: skipped"), std::string::npos) << r.err;

  const Csv pu = read_csv(out / "per_update.csv");
  const Csv eig = read_csv(out / "eigen.csv");
  ASSERT_GE(eig.rows.size(), 1u);
  // Every method that works without a p x p matrix, in registry order.
  const std::vector<std::string> methods{"minres-qlp", "cg",   "minres-qlp-jacobi",
                                         "cg-jacobi",  "kfac", "woodbury"};
  ASSERT_EQ(pu.rows.size(), methods.size() * eig.rows.size());
  for (std::size_t i = 0; i < pu.rows.size(); ++i) {
    const std::string& method = pu.text(i, "method");
    SCOPED_TRACE(method + " row " + std::to_string(i));
    EXPECT_EQ(method, methods[i % methods.size()]);
    const double angle = pu.number(i, "angle_to_exact");
    ASSERT_TRUE(std::isfinite(angle));
    EXPECT_TRUE(std::isnan(pu.number(i, "angle_to_cross_check")));
    if (method == "woodbury") {
      EXPECT_LT(angle, 1e-8);
      EXPECT_LT(pu.number(i, "relative_residual"), 1e-10);
    } else if (method == "kfac") {
      EXPECT_LT(angle, 1.5);  // a model of F: its own angle, not a tolerance's
      EXPECT_EQ(pu.number(i, "iterations"), 0);
    } else {
      EXPECT_LT(angle, 0.5);
      EXPECT_LE(pu.number(i, "iterations"), 10);
    }
  }
  for (std::size_t i = 0; i < eig.rows.size(); ++i) {
    SCOPED_TRACE("eigen row " + std::to_string(i));
    const double exact = eig.number(i, "lambda_max_exact");
    ASSERT_GT(exact, 0);
    EXPECT_NEAR(eig.number(i, "lambda_max_lanczos"), exact, 1e-6 * exact);
    EXPECT_NEAR(eig.number(i, "lambda_max_power"), exact, 1e-2 * exact);
    EXPECT_LE(eig.number(i, "lambda_max_paper"), exact * (1 + 1e-12));
    EXPECT_TRUE(std::isnan(eig.number(i, "lambda_max_cross_check")));
    EXPECT_GT(eig.number(i, "exact_step_norm"), 0);
  }

  const nlohmann::json run_json = read_json(out / "run.json");
  EXPECT_EQ(run_json["layers"], nlohmann::json::parse("[8, 256, 128, 4]"));
  EXPECT_EQ(run_json["cross_check"]["enabled"], false);
  for (const char* skipped : {"gauss-jordan", "lapack-inverse", "cholesky", "cholmod"}) {
    EXPECT_EQ(run_json["method_schedule"][skipped]["schedule"], "skipped") << skipped;
    EXPECT_NE(run_json["method_schedule"][skipped]["reason"], "") << skipped;
  }
  for (const std::string& runs : methods) EXPECT_EQ(run_json["method_schedule"][runs]["every"], 1);

  const std::string md = read_text(out / "summary.md");
  EXPECT_NE(md.find("Not run at every compared update"), std::string::npos) << md;
  EXPECT_NE(md.find("- `gauss-jordan`: skipped — "), std::string::npos) << md;
  EXPECT_NE(md.find("- `cholmod`: skipped — "), std::string::npos) << md;
  EXPECT_NE(md.find("35,716"), std::string::npos) << md;
  EXPECT_NE(md.find("No p × p cross-check of the exact step: p = 35,716 is over the cross-check "
                    "limit of 2,000 parameters"),
            std::string::npos)
      << md;
  const nlohmann::json summary = read_json(out / "summary.json");
  EXPECT_EQ(summary["method_schedule"]["cholesky"]["schedule"], "skipped");
  EXPECT_EQ(summary["reference_cross_check"]["updates_checked"], 0);
}

// The CartPole net under a budget that skips the methods on the explicit F (three 450 x 450
// matrices, 4.9 MB, over 0.004 GiB = 4.3 MB) and the cross-check, and runs CHOLMOD (3.9 MB) on
// every 2nd compared update: the reasons reach summary.md and summary.json, the rows follow the
// plan, and a replay of the log makes the same plan from run.json.
TEST(BenchInversionScale, TheBudgetsDecisionsAndReasonsReachTheSummary) {
  const ScratchFolder dir("bench");
  const fs::path out = dir / "budget";
  const ToolRun r =
      run("--episodes 10 --every 5 --seed 3 --dense-every-above 100 --dense-every 2 "
          "--memory-budget-gib 0.004 --no-figures --out " +
          out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const std::string md = read_text(out / "summary.md");
  EXPECT_NE(md.find("- `gauss-jordan`: skipped — its 450 x 450 matrices need about 0.00453 GiB, "
                    "over the memory budget of 0.004 GiB"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- `cholesky`: skipped — "), std::string::npos) << md;
  EXPECT_NE(md.find("- `cholmod`: every 2nd compared update — p = 450 is over 100 parameters"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("No p × p cross-check of the exact step: its 450 x 450 matrices need about"),
            std::string::npos)
      << md;
  const nlohmann::json summary = read_json(out / "summary.json");
  EXPECT_EQ(summary["method_schedule"]["gauss-jordan"]["schedule"], "skipped");
  EXPECT_EQ(summary["method_schedule"]["cholmod"]["every"], 2);
  EXPECT_EQ(summary["methods"].count("gauss-jordan"), 0u);
  EXPECT_FALSE(summary["cross_check"]["enabled"].get<bool>());

  const Csv pu = read_csv(out / "per_update.csv");
  const Csv eig = read_csv(out / "eigen.csv");
  ASSERT_GE(eig.rows.size(), 3u);
  std::size_t row = 0;
  for (std::size_t u = 0; u < eig.rows.size(); ++u) {
    std::vector<std::string> expected{"minres-qlp", "cg",   "minres-qlp-jacobi",
                                      "cg-jacobi",  "kfac", "woodbury"};
    if (u % 2 == 0) expected.insert(expected.end() - 1, "cholmod");
    for (const std::string& method : expected) {
      ASSERT_LT(row, pu.rows.size());
      EXPECT_EQ(pu.text(row, "update"), eig.text(u, "update"));
      EXPECT_EQ(pu.text(row, "method"), method) << "compared update " << u;
      if (method == "cholmod" || method == "woodbury") {
        EXPECT_LT(pu.number(row, "angle_to_exact"), 1e-8);
      }
      ++row;
    }
  }
  EXPECT_EQ(row, pu.rows.size());

  // The replay reads the budget from run.json: the same rows, times apart.
  const fs::path replayed = dir / "replay";
  const ToolRun rr =
      run("--replay " + (out / "fisher.h5").string() + " --no-figures --out " + replayed.string());
  ASSERT_EQ(rr.exit_code, 0) << rr.err;
  const Csv again = read_csv(replayed / "per_update.csv");
  ASSERT_EQ(again.rows.size(), pu.rows.size());
  for (std::size_t i = 0; i < pu.rows.size(); ++i) {
    for (const char* c : {"update", "method", "step_norm", "angle_to_exact", "relative_residual"})
      EXPECT_EQ(again.text(i, c), pu.text(i, c)) << "row " << i << " " << c;
  }

  // A run.json from before the budget settings reads them as their defaults: every method at
  // every compared update of the CartPole net.
  nlohmann::json old = read_json(out / "run.json");
  for (const char* key :
       {"cross_check_max_params", "dense_every_update_max_params", "dense_every",
        "dense_max_params", "memory_budget_gib", "method_schedule", "cross_check"})
    old.erase(key);
  const fs::path legacy = dir / "legacy";
  fs::create_directories(legacy);
  fs::copy_file(out / "fisher.h5", legacy / "fisher.h5");
  write_file(legacy / "run.json", old.dump(2));
  const ToolRun lr = run("--replay " + (legacy / "fisher.h5").string() + " --no-figures --out " +
                         (legacy / "out").string());
  ASSERT_EQ(lr.exit_code, 0) << lr.err;
  const Csv all = read_csv(legacy / "out" / "per_update.csv");
  EXPECT_EQ(all.rows.size(), fisherkit::bench::study_methods().size() * eig.rows.size());
}

class BadScaleOptions : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

TEST_P(BadScaleOptions, ExitWithStatusTwoAndWriteNothing) {
  const auto& [args, message] = GetParam();
  const ScratchFolder dir("bench");
  const fs::path out = dir / "out";
  const ToolRun r = run(args + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_FALSE(fs::exists(out)) << args;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Cli, BadScaleOptions,
    ::testing::Values(
        std::pair<std::string, std::string>{
            "--env Pong-v0",
            "unknown environment 'Pong-v0' for a preset (known: CartPole-v0, "
            "CartPole-v1, Acrobot-v1, LunarLander-v2)"},
        std::pair<std::string, std::string>{"--env lunarlander-v2", "unknown environment"},
        std::pair<std::string, std::string>{"--dense-every 0", "--dense-every"},
        std::pair<std::string, std::string>{"--dense-max-params -5", "--dense-max-params"},
        std::pair<std::string, std::string>{"--dense-every-above x", "--dense-every-above"},
        std::pair<std::string, std::string>{"--cross-check-max-params -1",
                                            "--cross-check-max-params"},
        std::pair<std::string, std::string>{"--memory-budget-gib -1", "--memory-budget-gib"},
        std::pair<std::string, std::string>{"--env Acrobot-v1 --every 0", "--every"}));

}  // namespace
