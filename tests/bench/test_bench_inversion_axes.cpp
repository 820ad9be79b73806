// bench_inversion with lists (--solver-rtol, --maxit, --damping): every combination compared on
// the same systems, live and in a replay, the tables per setting, the accuracy-cost and damping
// figures, and bad lists refused before anything is written.
#include <fisherkit/bench/method.hpp>
#include <fisherkit/fisher/fisher_log.hpp>
#include <fisherkit/test_support/run_tool.hpp>
#include <fisherkit/test_support/shared_runs.hpp>
#include <fisherkit/test_support/study_outputs.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string kTool = std::string(FISHERKIT_BIN_DIR) + "/bench_inversion";
const fs::path kRoot = fisherkit::test_support::shared_runs_root("bench_inversion_axes", kTool);

using fisherkit::test_support::Csv;
using fisherkit::test_support::read_csv;
using fisherkit::test_support::read_json;
using fisherkit::test_support::read_text;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::ToolRun;
using fisherkit::test_support::write_file;

// Two tolerances, two caps, two dampings: eight settings, the first (1e-4, 50, 6) the agent's.
const std::string kLists = "--solver-rtol 1e-4,1e-1 --maxit 50,2 --damping 6,60";
constexpr std::size_t kSettings = 8;

ToolRun run(const std::string& args) {
  return fisherkit::test_support::run_tool("bench_inversion", fisherkit::test_support::words(args));
}

bool iterative(const std::string& method) {
  return fisherkit::bench::find(method)->iterative();
}

class BenchInversionAxes : public ::testing::Test {
 protected:
  // One short live run with lists and two replays of its log serve every test (see
  // test_bench_inversion.cpp for the lock and the stamp).
  static void SetUpTestSuite() {
    const std::string log = (live() / "fisher.h5").string();
    const auto status = fisherkit::test_support::run_once_per_build(
        kRoot, kTool,
        {{"live",
          [] {
            return run("--episodes 10 --every 5 --seed 5 " + kLists + " --out " + live().string())
                .exit_code;
          }},
         {"replay",
          [&] {
            return run("--replay " + log + " --no-figures --out " + (kRoot / "replay").string())
                .exit_code;
          }},
         {"relisted", [&] {
            return run("--replay " + log + " --damping 0.6 --solver-rtol 1e-6,1e-2 " +
                       "--no-figures --out " + (kRoot / "relisted").string())
                .exit_code;
          }}});
    live_status = status[0];
    replay_status = status[1];
    relisted_status = status[2];
  }
  static inline int live_status = -1;
  static inline int replay_status = -1;
  static inline int relisted_status = -1;
  static fs::path live() { return kRoot / "live"; }
};

TEST_F(BenchInversionAxes, OneRowPerUpdateMethodAndSettingWithItsColumns) {
  ASSERT_EQ(live_status, 0);
  const Csv pu = read_csv(live() / "per_update.csv");
  const Csv eig = read_csv(live() / "eigen.csv");
  const nlohmann::json run = read_json(live() / "run.json");
  EXPECT_EQ(run["solver_rtol"], nlohmann::json::parse("[1e-4, 0.1]"));
  EXPECT_EQ(run["maxit"], nlohmann::json::parse("[50, 2]"));
  EXPECT_EQ(run["damping"], nlohmann::json::parse("[6.0, 60.0]"));
  const auto& table = run["settings"];
  ASSERT_EQ(table.size(), kSettings);
  EXPECT_EQ(table[0], nlohmann::json::parse(
                          R"({"setting": "s0", "rtol": 1e-4, "maxit": 50, "damping": 6.0})"));
  EXPECT_EQ(table[3]["rtol"], 0.1);
  EXPECT_EQ(table[3]["maxit"], 2);
  EXPECT_EQ(table[4]["damping"], 60.0);

  std::size_t krylov = 0, other = 0;
  for (fisherkit::bench::Method m : fisherkit::bench::study_methods())
    (m->iterative() ? krylov : other) += 1;
  ASSERT_EQ(eig.rows.size() % 2, 0u);
  const std::size_t updates = eig.rows.size() / 2;  // one eigen.csv row per damping
  ASSERT_GE(updates, 2u);
  ASSERT_EQ(pu.rows.size(), updates * (krylov * kSettings + other * 2));
  std::map<std::pair<std::string, std::string>, std::set<std::string>> seen;  // (update, method)
  for (std::size_t i = 0; i < pu.rows.size(); ++i) {
    const std::string method = pu.text(i, "method");
    const std::string setting = pu.text(i, "setting");
    ASSERT_EQ(setting[0], 's');
    const auto& entry = table.at(std::stoul(setting.substr(1)));
    SCOPED_TRACE(method + " " + setting);
    const bool fresh = seen[{pu.text(i, "update"), method}].insert(setting).second;
    EXPECT_TRUE(fresh) << "repeated";
    EXPECT_EQ(pu.number(i, "damping"), entry["damping"].get<double>());
    if (iterative(method)) {
      EXPECT_EQ(pu.number(i, "rtol"), entry["rtol"].get<double>());
      EXPECT_EQ(pu.number(i, "maxit"), entry["maxit"].get<double>());
      EXPECT_LE(pu.number(i, "iterations"), entry["maxit"].get<double>());
    } else {
      // Not repeated across rtol and maxit: once per damping, under its first setting, nan.
      EXPECT_TRUE(setting == "s0" || setting == "s4");
      EXPECT_EQ(pu.text(i, "rtol"), "nan");
      EXPECT_EQ(pu.text(i, "maxit"), "nan");
    }
  }
  for (const auto& [key, settings] : seen)
    EXPECT_EQ(settings.size(), iterative(key.second) ? kSettings : 2u) << key.second;
}

// Every setting of an update is solved on the same (F, g): one λmax, one exact step per damping,
// which the exact methods meet at both dampings; and setting s0 is the agent's own step.
TEST_F(BenchInversionAxes, EverySettingSolvesTheSameOperator) {
  ASSERT_EQ(live_status, 0);
  const Csv pu = read_csv(live() / "per_update.csv");
  const Csv eig = read_csv(live() / "eigen.csv");
  std::map<std::pair<std::string, double>, double> exact_norm;
  for (std::size_t i = 0; i < eig.rows.size(); i += 2) {
    EXPECT_EQ(eig.text(i, "update"), eig.text(i + 1, "update"));
    EXPECT_EQ(eig.number(i, "damping"), 6);
    EXPECT_EQ(eig.number(i + 1, "damping"), 60);
    for (const char* c :
         {"lambda_max_exact", "lambda_max_lanczos", "lambda_max_power", "lambda_max_cross_check"})
      EXPECT_EQ(eig.text(i, c), eig.text(i + 1, c)) << c;
    EXPECT_GT(eig.number(i, "exact_step_norm"), eig.number(i + 1, "exact_step_norm"));
    for (std::size_t r : {i, i + 1})
      exact_norm[{eig.text(r, "update"), eig.number(r, "damping")}] =
          eig.number(r, "exact_step_norm");
  }
  const fisherkit::fisher::FisherLogReader log((live() / "fisher.h5").string());
  std::map<std::string, double> live_step;
  for (std::int64_t i = 0; i < log.count(); ++i) {
    const auto snap = log.read(i);
    EXPECT_EQ(snap.damping, 6);  // the agent steps with the first of each list
    live_step[std::to_string(snap.update)] = snap.solve->x.norm();
  }
  std::size_t cg_s0 = 0;
  for (std::size_t i = 0; i < pu.rows.size(); ++i) {
    const std::string method = pu.text(i, "method");
    const double exact = exact_norm.at({pu.text(i, "update"), pu.number(i, "damping")});
    if (method == "gauss-jordan" || method == "cholesky" || method == "woodbury") {
      EXPECT_NEAR(pu.number(i, "step_norm"), exact, 1e-9 * exact) << method;
      EXPECT_LT(pu.number(i, "angle_to_exact"), 1e-8) << method;
    }
    if (method == "cg" && pu.text(i, "setting") == "s0") {
      ++cg_s0;
      const double x = live_step.at(pu.text(i, "update"));
      EXPECT_NEAR(pu.number(i, "step_norm"), x, 1e-12 * x);
    }
  }
  EXPECT_EQ(cg_s0, live_step.size());
}

TEST_F(BenchInversionAxes, ALooserSettingCostsLessAndIsLessAccurate) {
  ASSERT_EQ(live_status, 0);
  const nlohmann::json summary = read_json(live() / "summary.json");
  const auto& cg = summary["by_setting"];
  // s0: rtol 1e-4, maxit 50; s3: rtol 1e-1, maxit 2 (both at d = 6).
  const auto median = [&](const char* s, const char* m) {
    return cg[s]["cg"][m]["median"].get<double>();
  };
  EXPECT_LE(median("s3", "operator_applications"), 2);
  EXPECT_LT(median("s3", "operator_applications"), median("s0", "operator_applications"));
  EXPECT_GT(median("s3", "angle_to_exact"), median("s0", "angle_to_exact"));
  ASSERT_EQ(summary["settings"].size(), kSettings);
  ASSERT_EQ(summary["by_damping"].size(), 2u);
  EXPECT_EQ(summary["methods"]["cg"], cg["s0"]["cg"]);
  EXPECT_TRUE(cg["s4"].contains("gauss-jordan"));
  EXPECT_FALSE(cg["s5"].contains("gauss-jordan"));
}

TEST_F(BenchInversionAxes, DrawsTheAccuracyCostAndDampingFigures) {
  ASSERT_EQ(live_status, 0);
  for (const char* f :
       {"inversion.png", "accuracy_cost.png", "accuracy_cost.svg", "damping.png", "damping.svg"}) {
    EXPECT_TRUE(fs::exists(live() / f)) << f;
  }
}

TEST_F(BenchInversionAxes, APlainReplayComparesTheRecordedSettings) {
  ASSERT_EQ(live_status, 0);
  ASSERT_EQ(replay_status, 0);
  for (const char* file : {"per_update.csv", "eigen.csv"}) {
    const Csv a = read_csv(live() / file);
    const Csv b = read_csv(kRoot / "replay" / file);
    ASSERT_EQ(a.header, b.header);
    ASSERT_EQ(a.rows.size(), b.rows.size()) << file;
    for (std::size_t i = 0; i < a.rows.size(); ++i)
      for (std::size_t c = 0; c < a.header.size(); ++c) {
        if (a.header[c] != "seconds") {
          EXPECT_EQ(a.rows[i][c], b.rows[i][c]) << file << " row " << i << " " << a.header[c];
        }
      }
  }
  EXPECT_EQ(read_json(kRoot / "replay" / "run.json")["settings"],
            read_json(live() / "run.json")["settings"]);
}

TEST_F(BenchInversionAxes, AReplayTakesListsOfItsOwn) {
  ASSERT_EQ(relisted_status, 0);
  const Csv pu = read_csv(kRoot / "relisted" / "per_update.csv");
  const Csv eig = read_csv(kRoot / "relisted" / "eigen.csv");
  for (std::size_t i = 0; i < eig.rows.size(); ++i) EXPECT_EQ(eig.number(i, "damping"), 0.6);
  std::set<std::string> settings;
  for (std::size_t i = 0; i < pu.rows.size(); ++i) {
    settings.insert(pu.text(i, "setting"));
    EXPECT_EQ(pu.number(i, "damping"), 0.6);
    // --maxit was not given: the recorded list (50, 2).
    if (iterative(pu.text(i, "method"))) {
      EXPECT_TRUE(pu.text(i, "maxit") == "50" || pu.text(i, "maxit") == "2");
    }
  }
  EXPECT_EQ(settings, (std::set<std::string>{"s0", "s1", "s2", "s3"}));
  const nlohmann::json run = read_json(kRoot / "relisted" / "run.json");
  EXPECT_EQ(run["solver_rtol"], nlohmann::json::parse("[1e-6, 1e-2]"));
  EXPECT_EQ(run["damping"], nlohmann::json::parse("[0.6]"));
}

// A run.json from before the lists (a number for each) still reads, as one-element lists.
TEST_F(BenchInversionAxes, AReplayReadsARunJsonWithScalarSettings) {
  ASSERT_EQ(live_status, 0);
  nlohmann::json old = read_json(live() / "run.json");
  old.erase("settings");
  old["damping"] = 60;
  old["solver_rtol"] = 1e-2;
  old["maxit"] = 7;
  const ScratchFolder dir("bench");
  fs::copy_file(live() / "fisher.h5", dir / "fisher.h5");
  write_file(dir / "run.json", old.dump(2));
  const fs::path out = dir / "out";
  const ToolRun r =
      run("--replay " + (dir / "fisher.h5").string() + " --no-figures --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json run = read_json(out / "run.json");
  EXPECT_EQ(run["damping"], nlohmann::json::parse("[60.0]"));
  EXPECT_EQ(run["maxit"], nlohmann::json::parse("[7]"));
  ASSERT_EQ(run["settings"].size(), 1u);
  const Csv pu = read_csv(out / "per_update.csv");
  for (std::size_t i = 0; i < pu.rows.size(); ++i) {
    EXPECT_EQ(pu.text(i, "setting"), "s0");
    EXPECT_EQ(pu.number(i, "damping"), 60);
  }
}

struct BadList {
  std::string args;
  std::string message;  ///< names the option and the element
};

class BadLists : public ::testing::TestWithParam<BadList> {};

TEST_P(BadLists, ExitWithStatusTwoNamingTheOptionAndElementAndWriteNothing) {
  const ScratchFolder dir("bench");
  const fs::path out = dir / "out";
  const ToolRun r = run(GetParam().args + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << GetParam().args << "\n" << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(r.err.find(GetParam().message), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(GetParam().args.substr(0, GetParam().args.find(' '))), std::string::npos)
      << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Cli, BadLists,
    ::testing::Values(BadList{"--solver-rtol 1e-2,x", "element 'x' of '1e-2,x' is not a number"},
                      BadList{"--solver-rtol ,", "empty element in ','"},
                      BadList{"--solver-rtol 1e-2,,1e-4", "empty element in '1e-2,,1e-4'"},
                      BadList{"--solver-rtol 1e-2,1", "element '1' of '1e-2,1' must be in (0, 1)"},
                      BadList{"--damping 6,-1", "element '-1' of '6,-1' must be > 0"},
                      BadList{"--damping 6,0.6,6", "element '6' of '6,0.6,6' is given twice"},
                      BadList{"--damping 6,nan", "element 'nan' of '6,nan'"},
                      BadList{"--maxit 5,2.5", "element '2.5' of '5,2.5' is not an integer"},
                      BadList{"--maxit 5,0", "element '0' of '5,0' must be >= 1"},
                      BadList{"--maxit 50,50", "is given twice"}));

}  // namespace
