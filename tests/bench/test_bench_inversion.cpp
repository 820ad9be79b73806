// bench_inversion end to end on a short run (10 episodes, every 5th update, fixed seed): the files
// of the analysis contract, what the study must show, the replay of its own log, bad options.
#include <fisherkit/bench/method.hpp>
#include <fisherkit/fisher/fisher_log.hpp>
#include <fisherkit/test_support/readme.hpp>
#include <fisherkit/test_support/run_tool.hpp>
#include <fisherkit/test_support/shared_runs.hpp>
#include <fisherkit/test_support/study_outputs.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string kTool = std::string(FISHERKIT_BIN_DIR) + "/bench_inversion";
// One folder per build tree, so test runs of two builds (say, a sanitizer build) never meet.
const fs::path kRoot = fisherkit::test_support::shared_runs_root("bench_inversion", kTool);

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

class BenchInversion : public ::testing::Test {
 protected:
  // One short run and its replay serve every test (test_support/shared_runs.hpp).
  static void SetUpTestSuite() {
    const auto status = fisherkit::test_support::run_once_per_build(
        kRoot, kTool,
        {{"live",
          [] {
            return run("--episodes 10 --every 5 --seed 3 --out " + live().string()).exit_code;
          }},
         {"replay", [] {
            return run("--replay " + (live() / "fisher.h5").string() + " --no-figures --out " +
                       (kRoot / "replay").string())
                .exit_code;
          }}});
    live_status = status[0];
    replay_status = status[1];
  }
  static inline int live_status = -1;
  static inline int replay_status = -1;
  static fs::path live() { return kRoot / "live"; }
};

TEST_F(BenchInversion, RunsAndWritesTheContractFiles) {
  ASSERT_EQ(live_status, 0);
  for (const char* f : {"per_update.csv", "eigen.csv", "run.json", "summary.json", "summary.md",
                        "fisher.h5", "inversion.png", "inversion.svg"}) {
    EXPECT_TRUE(fs::exists(live() / f)) << f;
  }
  EXPECT_EQ(read_csv(live() / "per_update.csv").header,
            fisherkit::test_support::split_csv_line(
                "update,episode,method,step_norm,angle_to_exact,relative_residual,iterations,"
                "operator_applications,seconds,angle_to_cross_check,setting,rtol,maxit,damping"));
  EXPECT_EQ(read_csv(live() / "eigen.csv").header,
            fisherkit::test_support::split_csv_line(
                "update,damping,lambda_max_exact,lambda_max_power,lambda_max_lanczos,"
                "lambda_max_paper,power_operator_applications,lanczos_operator_applications,"
                "paper_operator_applications,exact_step_norm,lambda_max_cross_check,"
                "cross_check_step_difference"));
  std::ifstream in(live() / "run.json");
  const nlohmann::json run = nlohmann::json::parse(in);
  for (const char* key : {"env", "episodes", "stepper", "damping", "solver_rtol", "maxit", "seed",
                          "cpu_model", "wall_seconds", "git_revision", "library_versions"}) {
    EXPECT_TRUE(run.contains(key)) << key;
  }
  EXPECT_EQ(run["env"], "CartPole-v0");
  EXPECT_EQ(run["episodes"], 10);
  EXPECT_EQ(run["stepper"], "cg");
  EXPECT_EQ(run["seed"], 3);
  EXPECT_GT(run["wall_seconds"].get<double>(), 0);
  EXPECT_TRUE(run["library_versions"].contains("eigen"));
  ASSERT_TRUE(run.contains("build"));
  EXPECT_TRUE(run["build"]["native"].is_boolean());
  EXPECT_FALSE(run["build"]["isa"].get<std::string>().empty()) << run["build"];
  EXPECT_TRUE(run["build"]["features"].is_string());
  EXPECT_NE(run["build"]["tanh"].get<std::string>().find("Sleef_tanh"), std::string::npos);
  // What the timings ran on: one BLAS thread unless --threads (or OPENBLAS_NUM_THREADS) said so.
  EXPECT_NE(run["library_versions"]["blas"].get<std::string>().find("OpenBLAS"), std::string::npos);
  if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr) {
    EXPECT_EQ(run["blas_threads"], 1);
  }
}

TEST_F(BenchInversion, EveryComparedUpdateHasOneRowPerMethodInOrder) {
  ASSERT_EQ(live_status, 0);
  const Csv pu = read_csv(live() / "per_update.csv");
  const Csv eig = read_csv(live() / "eigen.csv");
  // Every registered method but the reference, in registry order.
  std::vector<std::string> methods;
  for (fisherkit::bench::Method m : fisherkit::bench::study_methods())
    methods.emplace_back(m->name);
  for (const char* m : {"minres-qlp", "cg", "minres-qlp-jacobi", "cg-jacobi", "kfac",
                        "gauss-jordan", "lapack-inverse", "cholesky", "cholmod", "woodbury"})
    EXPECT_NE(std::find(methods.begin(), methods.end(), m), methods.end()) << m;
  ASSERT_GE(eig.rows.size(), 5u);
  ASSERT_EQ(pu.rows.size(), methods.size() * eig.rows.size());
  for (std::size_t u = 0; u < eig.rows.size(); ++u) {
    const std::string update = eig.rows[u][0];
    EXPECT_EQ(std::stoll(update) % 5, 0);
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const auto& row = pu.rows[u * methods.size() + m];
      EXPECT_EQ(row[0], update);
      EXPECT_EQ(row[pu.column("method")], methods[m]);
      EXPECT_GT(std::stod(row[pu.column("seconds")]), 0);
    }
  }
}

TEST_F(BenchInversion, ExactMethodsAgreeWithTheReferenceStep) {
  ASSERT_EQ(live_status, 0);
  const Csv pu = read_csv(live() / "per_update.csv");
  const std::set<std::string> exact{"gauss-jordan", "lapack-inverse", "cholesky", "cholmod",
                                    "woodbury"};
  for (std::size_t i = 0; i < pu.rows.size(); ++i) {
    const std::string method = pu.rows[i][pu.column("method")];
    if (exact.count(method) == 0) continue;
    EXPECT_LT(pu.number(i, "angle_to_exact"), 1e-8) << method << " row " << i;
    EXPECT_LT(pu.number(i, "angle_to_cross_check"), 1e-8) << method << " row " << i;
    EXPECT_LT(pu.number(i, "relative_residual"), 1e-10) << method << " row " << i;
  }
}

// The Gram reference and the p x p eigendecomposition agree at every update of the CartPole net.
TEST_F(BenchInversion, BothExactReferencesAgree) {
  ASSERT_EQ(live_status, 0);
  const Csv eig = read_csv(live() / "eigen.csv");
  ASSERT_FALSE(eig.rows.empty());
  for (std::size_t i = 0; i < eig.rows.size(); ++i) {
    EXPECT_LT(eig.number(i, "cross_check_step_difference"), 1e-10) << "row " << i;
    const double exact = eig.number(i, "lambda_max_exact");
    EXPECT_NEAR(eig.number(i, "lambda_max_cross_check"), exact, 1e-10 * exact) << "row " << i;
  }
  std::ifstream in(live() / "run.json");
  const nlohmann::json run = nlohmann::json::parse(in);
  EXPECT_EQ(run["cross_check"]["enabled"], true);
  EXPECT_EQ(run["cross_check_max_params"], 2000);
  for (const auto& [method, plan] : run["method_schedule"].items()) {
    EXPECT_EQ(plan["every"], 1) << method;
    EXPECT_EQ(plan["reason"], "") << method;
  }
  std::ifstream md_in(live() / "summary.md");
  const std::string md((std::istreambuf_iterator<char>(md_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("Cross-check of the exact step"), std::string::npos) << md;
  EXPECT_EQ(md.find("Not run at every compared update"), std::string::npos) << md;
}

TEST_F(BenchInversion, KrylovStepsPointAlmostAlongTheExactStep) {
  ASSERT_EQ(live_status, 0);
  const Csv pu = read_csv(live() / "per_update.csv");
  for (std::size_t i = 0; i < pu.rows.size(); ++i) {
    const std::string method = pu.rows[i][pu.column("method")];
    if (method != "cg" && method != "minres-qlp" && method != "cg-jacobi" &&
        method != "minres-qlp-jacobi")
      continue;
    EXPECT_LT(pu.number(i, "angle_to_exact"), 0.1) << method << " row " << i;
    EXPECT_GT(pu.number(i, "iterations"), 0);
    EXPECT_LE(pu.number(i, "iterations"), 50);
  }
}

TEST_F(BenchInversion, PowerIterationAndLanczosEstimateLambdaMax) {
  ASSERT_EQ(live_status, 0);
  const Csv eig = read_csv(live() / "eigen.csv");
  std::size_t power_within = 0;
  for (std::size_t i = 0; i < eig.rows.size(); ++i) {
    const double exact = eig.number(i, "lambda_max_exact");
    ASSERT_GT(exact, 0);
    EXPECT_NEAR(eig.number(i, "lambda_max_lanczos"), exact, 1e-6 * exact) << "row " << i;
    if (std::abs(eig.number(i, "lambda_max_power") - exact) <= 1e-2 * exact) ++power_within;
    EXPECT_LE(eig.number(i, "lambda_max_paper"), exact * (1 + 1e-12));
    EXPECT_EQ(eig.number(i, "damping"), 6.0);
  }
  EXPECT_GE(static_cast<double>(power_within), 0.95 * static_cast<double>(eig.rows.size()));
}

// The CG of the comparison runs with the agent's settings: its step is the step the agent took.
TEST_F(BenchInversion, TheComparisonsCgStepIsTheLiveStep) {
  ASSERT_EQ(live_status, 0);
  const Csv pu = read_csv(live() / "per_update.csv");
  const fisherkit::fisher::FisherLogReader log((live() / "fisher.h5").string());
  std::map<long long, double> cg_norm;
  for (std::size_t i = 0; i < pu.rows.size(); ++i) {
    if (pu.rows[i][pu.column("method")] == "cg")
      cg_norm[std::stoll(pu.rows[i][0])] = pu.number(i, "step_norm");
  }
  ASSERT_EQ(static_cast<std::size_t>(log.count()), cg_norm.size());
  for (std::int64_t i = 0; i < log.count(); ++i) {
    const auto snap = log.read(i);
    ASSERT_TRUE(snap.solve.has_value());
    EXPECT_EQ(snap.solve->solver, "cg");
    EXPECT_NEAR(snap.solve->x.norm(), cg_norm.at(snap.update), 1e-12 * cg_norm.at(snap.update));
  }
}

TEST_F(BenchInversion, ReplayOfItsOwnLogReproducesEveryMetricButTime) {
  ASSERT_EQ(live_status, 0);
  ASSERT_EQ(replay_status, 0);
  for (const char* file : {"per_update.csv", "eigen.csv"}) {
    const Csv a = read_csv(live() / file);
    const Csv b = read_csv(kRoot / "replay" / file);
    ASSERT_EQ(a.header, b.header);
    ASSERT_EQ(a.rows.size(), b.rows.size()) << file;
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
      for (std::size_t c = 0; c < a.header.size(); ++c) {
        if (a.header[c] == "seconds") continue;
        EXPECT_EQ(a.rows[i][c], b.rows[i][c]) << file << " row " << i << " " << a.header[c];
      }
    }
  }
  std::ifstream in(kRoot / "replay" / "run.json");
  const nlohmann::json run = nlohmann::json::parse(in);
  EXPECT_EQ(run["mode"], "replay");
  EXPECT_EQ(run["seed"], 3);
  EXPECT_EQ(run["stepper"], "cg");
}

// The README's "Opening the outputs in Python" block, run verbatim with the system's python3
// (numpy, pandas, h5py) in a folder laid out as it assumes: results/inversion from this run, and
// runs/qlp-1 from a short `ngdqn train`.
TEST_F(BenchInversion, TheReadmePythonBlockOpensTheOutputs) {
  ASSERT_EQ(live_status, 0);
  const std::string code =
      fisherkit::test_support::readme_code_block("### Opening the outputs in Python", "python");
  ASSERT_FALSE(code.empty()) << "README.md has no python block under 'Opening the outputs'";
  const ScratchFolder dir("bench");
  write_file(dir / "open_outputs.py", code);
  fs::create_directories(dir / "results");
  fs::create_directory_symlink(live(), dir / "results" / "inversion");
  const ToolRun train = fisherkit::test_support::run_tool(
      "ngdqn", {"train", "--preset", "ngdqn-minresqlp", "--env", "CartPole-v0", "--episodes", "3",
                "--seed", "1", "--progress", "none", "--out", (dir / "runs" / "qlp-1").string()});
  ASSERT_EQ(train.exit_code, 0) << train.err;
  const ToolRun py = fisherkit::test_support::run_program("/usr/bin/python3", {"open_outputs.py"},
                                                          dir.path().string());
  ASSERT_EQ(py.exit_code, 0) << py.err;
  for (const char* method :
       {"cg", "minres-qlp", "gauss-jordan", "lapack-inverse", "cholesky", "cholmod", "woodbury"})
    EXPECT_NE(py.out.find(method), std::string::npos) << method << " missing from\n" << py.out;
  EXPECT_NE(py.out.find("CartPole-v0"), std::string::npos) << py.out;  // the log's attributes
}

TEST_F(BenchInversion, AReplayRefusesARunJsonWithAMissingOrUnknownSetting) {
  ASSERT_EQ(live_status, 0);
  std::ifstream in(live() / "run.json");
  const nlohmann::json recorded = nlohmann::json::parse(in);
  struct Case {
    const char* name;
    nlohmann::json run;
    const char* message;
  };
  nlohmann::json missing = recorded, unknown = recorded, mistyped = recorded;
  missing.erase("maxit");
  unknown["solver_tolerance"] = 1e-4;
  mistyped["seed"] = "three";
  for (const Case& c : {Case{"missing", missing, "missing field 'maxit'"},
                        Case{"unknown", unknown, "unknown key 'solver_tolerance'"},
                        Case{"mistyped", mistyped, "field 'seed': wrong type"}}) {
    SCOPED_TRACE(c.name);
    const ScratchFolder dir("bench");
    fs::copy_file(live() / "fisher.h5", dir / "fisher.h5");
    write_file(dir / "run.json", c.run.dump(2));
    const fs::path out = dir / "out";
    const ToolRun r = run("--replay " + (dir / "fisher.h5").string() + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

class BadOptions : public ::testing::TestWithParam<std::string> {};

TEST_P(BadOptions, ExitWithStatusTwoAndWriteNothing) {
  const ScratchFolder dir("bench");
  write_file(dir / "junk.h5", "not an HDF5 file\n");
  std::string args = GetParam();
  for (std::size_t at; (at = args.find("JUNK")) != std::string::npos;)
    args.replace(at, 4, (dir / "junk.h5").string());
  const fs::path out = dir / "out";
  const ToolRun r = run(args + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << args;
  EXPECT_FALSE(fs::exists(out)) << args;
  EXPECT_NE(r.err.find("bench_inversion"), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(Cli, BadOptions,
                         ::testing::Values("--episodes 0", "--episodes many", "--damping -1",
                                           "--damping 0", "--solver-rtol 2", "--solver-rtol 0",
                                           "--maxit 0", "--every 0", "--stepper newton",
                                           "--env Pong-v0", "--threads 0", "--threads x",
                                           "--replay /no/such/file.h5", "--replay JUNK",
                                           "--replay JUNK --episodes 3", "--frobnicate",
                                           "extra-argument"));

// A refused number names the option, the rule and the text given.
struct NumericOption {
  const char* args;
  const char* message;
};
class NumericOptions : public ::testing::TestWithParam<NumericOption> {};

TEST_P(NumericOptions, StateTheRuleAndTheTextGiven) {
  const ToolRun r = run(GetParam().args);
  EXPECT_EQ(r.exit_code, 2) << GetParam().args;
  EXPECT_NE(r.err.find(GetParam().message), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Cli, NumericOptions,
    ::testing::Values(
        NumericOption{"--episodes 0", "--episodes: must be an integer >= 1, not '0'"},
        NumericOption{"--every 1.5", "--every: must be an integer >= 1, not '1.5'"},
        NumericOption{"--dense-every-above -1",
                      "--dense-every-above: must be an integer >= 0, not '-1'"},
        NumericOption{"--memory-budget-gib lots",
                      "--memory-budget-gib: must be a finite number >= 0, not 'lots'"},
        NumericOption{"--threads 0", "--threads: must be a number"},
        NumericOption{"--seed -1", "--seed: must be an integer in [0, 2^64), not '-1'"}));

// One CartPole episode is far fewer steps than the 128 transitions of the first update's batch:
// the run ends with a message saying so (not a failed parse of an empty table), exit 1, and keeps
// what it wrote.
TEST(BenchInversionCli, ARunWithoutAnUpdateSaysWhyAndKeepsItsFiles) {
  const ScratchFolder dir("bench_inversion_no_update");
  const fs::path out = dir / "out";
  const ToolRun r = run("--episodes 1 --no-figures --out " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no update was compared"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 episode made"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("batch_size = 128"), std::string::npos) << r.err;
  EXPECT_EQ(read_json(out / "run.json").at("updates"), 0);
  EXPECT_TRUE(fs::exists(out / "per_update.csv"));
}

}  // namespace
