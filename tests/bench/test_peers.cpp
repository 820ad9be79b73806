// The peer comparison (bench/peers/): bench_solvers --system runs every explicit-matrix method on
// a golden system with the counters the table reads, refuses bad options, and compare.py runs
// fisherkit, PyTorch and SciPy side by side and tables every case with a positive ratio.
#include <fisherkit/solvers/method_registry.hpp>
#include <fisherkit/test_support/run_tool.hpp>
#include <fisherkit/test_support/scratch_folder.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fisherkit::test_support::read_file;
using fisherkit::test_support::run_program;
using fisherkit::test_support::run_tool;
using fisherkit::test_support::ScratchFolder;

const std::string kC02 = std::string(FISHERKIT_SHARED_DIR) + "/golden/solvers/c02_fisher_damped";

TEST(BenchSolversSystem, RunsEveryMethodThatTakesTheMatrixWithItsCounters) {
  const auto run = run_tool(
      "bench_solvers", {"--system", kC02, "--system-rtol", "1e-8", "--benchmark_filter=^system/",
                        "--benchmark_min_time=0.001", "--benchmark_format=json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::map<std::string, nlohmann::json> by_name;
  const nlohmann::json report = nlohmann::json::parse(run.out);
  for (const auto& b : report["benchmarks"]) by_name[b["name"].get<std::string>()] = b;
  // What a Matrix Market A gives (products, A, its diagonal), as bench_solvers --system reads it.
  const Eigen::MatrixXd any = Eigen::MatrixXd::Identity(2, 2);
  fisherkit::solvers::MatrixSystem system(any);
  for (const auto* m : fisherkit::solvers::methods()) {
    const bool applies = m->runs_on(system) && !m->needs_positive_damping;
    const std::string name = "system/c02_fisher_damped/" + std::string(m->name);
    ASSERT_EQ(by_name.count(name), applies ? 1u : 0u) << name;
    if (!applies) continue;
    const auto& b = by_name[name];
    EXPECT_FALSE(b.value("error_occurred", false)) << name << ": " << b.value("error_message", "");
    EXPECT_EQ(b["n"].get<double>(), 450);
    EXPECT_EQ(b["rtol"].get<double>(), 1e-8);
    const double residual = b["relative_residual"].get<double>();
    // ‖r‖ / ‖b‖: the exact methods to rounding on this κ ≈ 1.3e5 system, where ‖A‖ ‖x‖ ≈ 1.2e5 ‖b‖
    // (an explicit inverse's residual is ~1e-9 of ‖b‖); the Krylov methods to their own tests.
    EXPECT_LT(residual, m->exact ? 1e-8 : 1.0) << name;
    if (m->iterative()) {
      EXPECT_GT(b["operator_applications"].get<double>(), 0) << name;
    }
  }
}

TEST(BenchSolversSystem, BadOptionsAreRefusedWithAMessage) {
  ScratchFolder dir;
  const std::map<std::vector<std::string>, std::string> cases = {
      {{"--system", (dir.path() / "missing").string()}, "missing"},
      {{"--system", kC02, "--system-rtol", "2"}, "(0, 1)"},
      {{"--system", kC02, "--system-rtol", "1e-6x"}, "1e-6x"},
      {{"--system-rtol", "1e-6"}, "needs --system"},
      {{"--system"}, "needs a value"},
  };
  for (const auto& [args, expected] : cases) {
    const auto run = run_tool("bench_solvers", args);
    EXPECT_EQ(run.exit_code, 2) << args.back();
    EXPECT_NE(run.err.find(expected), std::string::npos) << run.err;
  }
}

TEST(Peers, CompareTablesEveryCaseWithAPositiveRatio) {
  const std::string build = fs::path(FISHERKIT_BIN_DIR).parent_path().string();
  const fs::path script = fs::path(FISHERKIT_SOURCE_DIR) / "bench" / "peers" / "compare.py";
  ScratchFolder dir;
  const fs::path out = dir.path() / "peers.md";
  const auto run =
      run_program("/usr/bin/python3",
                  {script.string(), "--build", build, "--shared", std::string(FISHERKIT_SHARED_DIR),
                   "--rounds", "1", "--min-time", "0.001", "--core", "0", "--out", out.string()});
  ASSERT_EQ(run.exit_code, 0) << run.err << "\n(PyTorch and SciPy: scripts/install-deps.sh)";
  const std::string table = read_file(out);
  const std::regex row(
      R"(\| ([^|]+) \| [0-9.]+ (µs|ms) \| [^|]+ [0-9.]+ (µs|ms) \| \*\*([0-9.]+)\*\* \|)");
  std::vector<std::string> cases;
  for (std::sregex_iterator it(table.begin(), table.end(), row), end; it != end; ++it) {
    cases.push_back((*it)[1]);
    EXPECT_GT(std::stod((*it)[4]), 0) << (*it)[0];
  }
  // 3 networks × 2 batches × 2 dtypes for F·v and for forward + backward, 2 exact steps, 2 solves.
  EXPECT_EQ(cases.size(), 12u + 12u + 2u + 2u) << table;
  for (const char* c : {"F·v, 8-256-128-4, n = 128, PyTorch float32",
                        "forward + backward, 4-64-2, n = 32, PyTorch float64",
                        "exact step (explicit J, F, Cholesky), 4-64-2, n = 128",
                        "minres-qlp on golden c02 (p = 450), rtol 1e-6"})
    EXPECT_NE(table.find(c), std::string::npos) << c << "\n" << table;
  EXPECT_NE(table.find("pinned to core 0"), std::string::npos);
}

}  // namespace
