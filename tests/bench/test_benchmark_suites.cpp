// The Google Benchmark suites run and report what their issues list: bench_fisher every product
// for the paper's three networks at n = 32 and 128, bench_envs every environment, bench_solvers
// every solver and estimator; each writes JSON whose context names the libraries measured.
#include <fisherkit/solvers/build_info.hpp>
#include <fisherkit/test_support/run_tool.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

using fisherkit::test_support::run_tool;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::ToolRun;

// The benchmark names a suite registers (`--benchmark_list_tests`).
std::set<std::string> listed(const std::string& suite) {
  const ToolRun r = run_tool(suite, {"--benchmark_list_tests"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::set<std::string> names;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) names.insert(line);
  return names;
}

bool has(const std::set<std::string>& names, const std::string& name) {
  return names.count(name) == 1;
}

// Runs the benchmarks of `suite` matching `filter` briefly and returns its JSON report.
nlohmann::json report(const ScratchFolder& dir, const std::string& suite,
                      const std::string& filter) {
  const auto json = dir / (suite + ".json");
  const ToolRun r =
      run_tool(suite, {"--benchmark_filter=" + filter, "--benchmark_min_time=0.01",
                       "--benchmark_out=" + json.string(), "--benchmark_out_format=json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(json);
  return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
}

// Every suite's context names the build the timings come from (solvers/build_info.hpp).
void expect_build_context(const nlohmann::json& context) {
  const fisherkit::solvers::BuildInfo b = fisherkit::solvers::build_info();
  EXPECT_EQ(context.value("fisherkit_build", ""), b.native ? "native" : "portable");
  EXPECT_EQ(context.value("fisherkit_isa", ""), b.isa);
  EXPECT_EQ(context.value("fisherkit_isa_features", ""), b.features);
}

TEST(BenchmarkSuites, BenchFisherTimesEveryProductForThePapersNetworksAtBothBatchSizes) {
  const auto names = listed("bench_fisher");
  for (const char* family :
       {"BM_Forward", "BM_Vjp", "BM_ForwardBackward", "BM_Jvp", "BM_FisherVector",
        "BM_ExplicitJacobian", "BM_LayerwiseGram", "BM_JacobianThenGram"})
    for (const char* net : {"0", "1", "2"})
      for (const char* n : {"32", "128"})
        EXPECT_TRUE(has(names, std::string(family) + "/net:" + net + "/n:" + n))
            << family << " net " << net << " n " << n;
  const ScratchFolder dir("bench");
  const auto r = report(dir, "bench_fisher", "net:0/n:32$");
  ASSERT_FALSE(r.is_discarded());
  EXPECT_EQ(r["context"]["fisherkit_networks"], "0: 4-64-2, 1: 6-64-64-3, 2: 8-256-128-4");
  EXPECT_FALSE(r["context"]["eigen"].get<std::string>().empty());
  expect_build_context(r["context"]);
  EXPECT_NE(r["context"]["fisherkit_tanh"].get<std::string>().find("Sleef_tanh"),
            std::string::npos);
  EXPECT_GE(r["benchmarks"].size(), 8u);
}

TEST(BenchmarkSuites, BenchEnvsStepsEveryEnvironment) {
  const auto names = listed("bench_envs");
  for (const char* env :
       {"CartPole-v0", "CartPole-v1", "Acrobot-v1", "LunarLander-v2", "LunarLanderContinuous-v2"}) {
    EXPECT_TRUE(has(names, std::string("EnvStep/") + env)) << env;
    EXPECT_TRUE(has(names, std::string("EnvStepInto/") + env)) << env;
  }
  const ScratchFolder dir("bench");
  const auto r = report(dir, "bench_envs", "CartPole-v0");
  ASSERT_FALSE(r.is_discarded());
  EXPECT_TRUE(r["context"].contains("fisherkit_envs"));
  expect_build_context(r["context"]);
  ASSERT_EQ(r["benchmarks"].size(), 2u);
  for (const auto& b : r["benchmarks"]) EXPECT_GT(b["items_per_second"].get<double>(), 0.0);
}

TEST(BenchmarkSuites, BenchSolversCoversEverySolverAndEstimatorAtThePapersSizes) {
  const auto names = listed("bench_solvers");
  std::set<std::string> families;
  for (const auto& n : names) families.insert(n.substr(0, n.find('/')));
  for (const char* family :
       {"BM_MinresQlpSolve", "BM_CgSolve", "BM_GaussJordan", "BM_LapackInverse", "BM_DenseCholesky",
        "BM_CholmodFactor", "BM_WoodburySolve", "BM_WoodburyWithGram", "BM_SymmetricEigen",
        "BM_Dgemm", "BM_FisherFromJacobian", "BM_DenseSymmetricProduct", "BM_PowerIteration",
        "BM_Lanczos", "BM_RayleighAscent", "BM_MinresQlpPerIteration", "BM_CgPerIteration",
        "BM_EigenMinresPerIteration", "BM_EigenCgPerIteration"})
    EXPECT_EQ(families.count(family), 1u) << family;
  for (const char* p : {"p:450/", "p:4803/", "p:35716/"}) {
    bool krylov_at_p = false;
    for (const auto& n : names)
      krylov_at_p |= n.rfind("BM_MinresQlpSolve/", 0) == 0 && n.find(p) != std::string::npos;
    EXPECT_TRUE(krylov_at_p) << "no MINRES-QLP benchmark at " << p;
  }
}

// The dense methods report their GFlop/s and its fraction of dgemm's rate at the same size,
// measured in the same run on the same BLAS threads (one unless --threads says otherwise).
TEST(BenchmarkSuites, BenchSolversDenseMethodsReportTheirRateAgainstDgemm) {
  const ScratchFolder dir("bench");
  const auto json = dir / "dense.json";
  const ToolRun r = run_tool(
      "bench_solvers",
      {"--threads", "2",
       "--benchmark_filter=^BM_(Dgemm/p:450|DenseCholesky/p:450/neglog10_d:2|LapackInverse/"
       "p:450/neglog10_d:2|FisherFromJacobian/p:450)/",
       "--benchmark_min_time=0.01", "--benchmark_out=" + json.string(),
       "--benchmark_out_format=json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(json);
  const auto report = nlohmann::json::parse(in);
  EXPECT_NE(report["context"]["blas"].get<std::string>().find("OpenBLAS"), std::string::npos);
  EXPECT_EQ(report["context"]["blas_threads"], "2");
  std::set<std::string> seen;
  for (const auto& b : report["benchmarks"]) {
    const std::string name = b["name"];
    seen.insert(name.substr(0, name.find('/')));
    SCOPED_TRACE(name);
    ASSERT_TRUE(b.contains("GFlops"));
    ASSERT_TRUE(b.contains("of_dgemm"));
    EXPECT_GT(b["GFlops"].get<double>(), 0.0);
    EXPECT_GT(b["of_dgemm"].get<double>(), 0.0);
    EXPECT_EQ(b["blas_threads"].get<double>(), 2.0);
    // BM_Dgemm sets the reference the later ones are measured against: its own fraction is 1.
    if (name.rfind("BM_Dgemm/", 0) == 0) {
      EXPECT_DOUBLE_EQ(b["of_dgemm"].get<double>(), 1.0);
    }
  }
  EXPECT_EQ(seen, (std::set<std::string>{"BM_Dgemm", "BM_DenseCholesky", "BM_LapackInverse",
                                         "BM_FisherFromJacobian"}));
}

TEST(BenchmarkSuites, BenchSolversRefusesABadThreadCount) {
  for (const char* bad : {"0", "-1", "two", "1.5"}) {
    const ToolRun r = run_tool("bench_solvers", {"--threads", bad, "--benchmark_list_tests"});
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--threads"), std::string::npos) << r.err;
  }
  const ToolRun missing = run_tool("bench_solvers", {"--threads"});
  EXPECT_EQ(missing.exit_code, 2);
}

}  // namespace
