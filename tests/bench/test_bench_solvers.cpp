// bench_solvers on operators logged from training (`--fisher-log`): every solver reported on each
// chosen snapshot with the counters the study reads, the library versions in the JSON context, JSON
// that Google Benchmark's compare.py reads, and bad options refused with a message.
#include <fisherkit/bench/method.hpp>
#include <fisherkit/test_support/run_tool.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fisherkit::test_support::run_program;
using fisherkit::test_support::run_tool;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::ToolRun;

// Debian's libbenchmark-tools.
const std::string kComparePy = "/usr/share/benchmark/compare.py";

// The study's methods: every registered method but the reference, as bench_solvers registers them.
// Read on first use: the registry's entries are globals of other translation units, so a global
// initialised from them here could read them before they are constructed.
const std::vector<std::string>& study_method_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (fisherkit::bench::Method m : fisherkit::bench::study_methods()) v.emplace_back(m->name);
    return v;
  }();
  return names;
}

class BenchSolvers : public ::testing::Test {
 protected:
  // A short NGDQN run (batch 32) with a Fisher log of every 5th update.
  void SetUp() override {
    const ToolRun train = run_tool("ngdqn", {"train",
                                             "--preset",
                                             "ngdqn-cg",
                                             "--env",
                                             "CartPole-v0",
                                             "--episodes",
                                             "6",
                                             "--seed",
                                             "2",
                                             "--set",
                                             "learning_starts=64",
                                             "--set",
                                             "batch_size=32",
                                             "--progress",
                                             "none",
                                             "--log-fisher",
                                             log_.string(),
                                             "--log-every",
                                             "5",
                                             "--out",
                                             (dir_ / "run").string()});
    ASSERT_EQ(train.exit_code, 0) << train.err;
    ASSERT_TRUE(fs::exists(log_));
  }

  // bench_solvers on snapshots 0 and 1 of the log, JSON to `json`.
  ToolRun bench(const fs::path& json) const {
    return run_tool("bench_solvers",
                    {"--fisher-log", log_.string(), "--snapshots", "0,1",
                     "--benchmark_filter=fisher_log", "--benchmark_min_time=0.01",
                     "--benchmark_out=" + json.string(), "--benchmark_out_format=json"});
  }

  static nlohmann::json read_json(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
  }

  ScratchFolder dir_{"bench"};
  fs::path log_ = dir_ / "fisher.h5";
};

TEST_F(BenchSolvers, ReportsEverySolverOnEachLoggedSnapshotWithCountersAndVersions) {
  const ToolRun r = bench(dir_ / "report.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json report = read_json(dir_ / "report.json");
  for (const char* key :
       {"eigen_version", "cholmod_version", "suitesparse_version", "hdf5_version", "git_revision",
        "fisherkit_build", "fisherkit_isa", "fisherkit_isa_features"}) {
    ASSERT_TRUE(report["context"].contains(key)) << key;
    EXPECT_FALSE(report["context"][key].get<std::string>().empty()) << key;
  }
  std::set<std::string> names;
  for (const auto& b : report["benchmarks"]) {
    const std::string name = b["name"];
    names.insert(name);
    SCOPED_TRACE(name);
    for (const char* counter : {"iterations", "operator_applications", "relative_residual",
                                "step_norm", "exact_step_norm", "angle_to_exact", "lambda_max"})
      ASSERT_TRUE(b.contains(counter)) << counter;
    EXPECT_EQ(b["p"].get<double>(), 450.0);  // CartPole's 4-64-2 network
    EXPECT_EQ(b["n"].get<double>(), 32.0);
    // Exact methods reach the exact step to rounding, iterative ones to their rtol; K-FAC's step
    // solves its model, so it is only held to pointing the same way.
    const std::string method =
        name.substr(name.find('/') + 1, name.rfind('/') - name.find('/') - 1);
    const fisherkit::solvers::MethodInfo* info = fisherkit::solvers::find_method(method);
    ASSERT_NE(info, nullptr) << method;
    if (info->approximate) {
      EXPECT_LT(b["angle_to_exact"].get<double>(), 1.0);
      EXPECT_GT(b["step_norm"].get<double>(), 0.0);
      continue;
    }
    const bool krylov = !info->exact;
    EXPECT_LT(b["angle_to_exact"].get<double>(), krylov ? 1e-2 : 1e-6);
    EXPECT_LT(b["relative_residual"].get<double>(), krylov ? 1e-3 : 1e-10);
    EXPECT_NEAR(b["step_norm"].get<double>(), b["exact_step_norm"].get<double>(),
                (krylov ? 1e-2 : 1e-9) * b["exact_step_norm"].get<double>());
  }
  for (const std::string& m : study_method_names())
    for (const char* snapshot : {"0", "1"})
      EXPECT_EQ(names.count("fisher_log/" + m + "/snapshot:" + snapshot), 1u) << m << snapshot;
  EXPECT_EQ(names.size(), 2 * study_method_names().size());
}

TEST_F(BenchSolvers, ItsJsonIsReadByGoogleBenchmarksComparePy) {
  ASSERT_TRUE(fs::exists(kComparePy)) << "install libbenchmark-tools (scripts/install-deps.sh)";
  ASSERT_EQ(bench(dir_ / "a.json").exit_code, 0);
  ASSERT_EQ(bench(dir_ / "b.json").exit_code, 0);
  const ToolRun cmp = run_program(
      "/usr/bin/python3",
      {kComparePy, "benchmarks", (dir_ / "a.json").string(), (dir_ / "b.json").string()});
  ASSERT_EQ(cmp.exit_code, 0) << cmp.err;
  for (const std::string& m : study_method_names())
    EXPECT_NE(cmp.out.find("fisher_log/" + m + "/snapshot:1"), std::string::npos) << m;
  EXPECT_NE(cmp.out.find("OVERALL_GEOMEAN"), std::string::npos) << cmp.out;
}

TEST_F(BenchSolvers, BadLogOptionsAreRefusedWithAMessage) {
  const fs::path junk = dir_ / "junk.h5";
  fisherkit::test_support::write_file(junk, "not an HDF5 file\n");
  const std::map<std::vector<std::string>, std::string> cases = {
      {{"--fisher-log", (dir_ / "missing.h5").string()}, "missing.h5"},
      {{"--fisher-log", junk.string()}, "junk.h5"},
      {{"--snapshots", "0"}, "--snapshots needs --fisher-log"},
      {{"--fisher-log", log_.string(), "--snapshots", "0,x"}, "non-negative integers"},
      {{"--fisher-log", log_.string(), "--snapshots", "999"}, "no index 999"},
      {{"--fisher-log"}, "--fisher-log needs a value"},
  };
  for (const auto& [args, message] : cases) {
    const ToolRun r = run_tool("bench_solvers", args);
    EXPECT_EQ(r.exit_code, 2) << args.front() << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
  const ToolRun unknown = run_tool("bench_solvers", {"--frobnicate"});
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_NE(unknown.err.find("frobnicate"), std::string::npos) << unknown.err;
}

}  // namespace
