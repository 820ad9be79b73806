// bench/agent/update_cost.py: the NG-against-Adam table from short `ngdqn train` runs, and its
// refusals.
#include <fisherkit/test_support/run_tool.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fisherkit::test_support::read_file;
using fisherkit::test_support::run_program;
using fisherkit::test_support::ScratchFolder;

const fs::path kScript = fs::path(FISHERKIT_SOURCE_DIR) / "bench" / "agent" / "update_cost.py";
const std::string kBuild = fs::path(FISHERKIT_BIN_DIR).parent_path().string();

TEST(UpdateCost, TablesEachUpdateKindAgainstAdam) {
  ScratchFolder dir;
  const fs::path out = dir.path() / "cost.md";
  const auto run =
      run_program("/usr/bin/python3", {kScript.string(), "--build", kBuild, "--envs", "CartPole-v0",
                                       "--rounds", "1", "--core", "0", "--out", out.string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string table = read_file(out);
  const std::regex row(R"(\| CartPole-v0 \| ([^|]+) \| ([0-9]+) \| ([0-9.]+) ms \| ([0-9.]+) \|)");
  std::vector<std::string> kinds;
  for (std::sregex_iterator it(table.begin(), table.end(), row), end; it != end; ++it) {
    kinds.push_back((*it)[1]);
    EXPECT_GT(std::stoi((*it)[2]), 0) << (*it)[0];  // the run made updates
    EXPECT_GT(std::stod((*it)[3]), 0) << (*it)[0];
  }
  EXPECT_EQ(kinds, (std::vector<std::string>{"NG, CG", "NG, Woodbury", "Adam (dqn-target)"}))
      << table;
  EXPECT_NE(table.find("| Adam (dqn-target) | "), std::string::npos);
  EXPECT_NE(table.find(" | 1.00 |"), std::string::npos) << table;  // Adam against itself
  EXPECT_NE(table.find("pinned to core 0"), std::string::npos);
}

TEST(UpdateCost, RefusesAnUnknownEnvironmentAndAMissingBuild) {
  const auto bad_env = run_program("/usr/bin/python3", {kScript.string(), "--build", kBuild,
                                                        "--envs", "Pong-v0", "--rounds", "1"});
  EXPECT_NE(bad_env.exit_code, 0);
  EXPECT_NE(bad_env.err.find("unknown environment 'Pong-v0'"), std::string::npos) << bad_env.err;
  ScratchFolder dir;
  const auto no_build =
      run_program("/usr/bin/python3", {kScript.string(), "--build", dir.path().string()});
  EXPECT_NE(no_build.exit_code, 0);
  EXPECT_NE(no_build.err.find("ngdqn"), std::string::npos) << no_build.err;
}

}  // namespace
