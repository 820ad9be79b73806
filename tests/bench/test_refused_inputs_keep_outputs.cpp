// Issue 10: "A refused input never truncates or overwrites an output that existed before", for
// every tool that writes files: bench_inversion (--out folder), ngdqn train (the run folder and
// its Fisher log), analyze inversion and analyze runs. Each test fills the outputs with known
// bytes, runs the tool on bad input, expects exit 2 with a message naming the bad file, and
// compares every output byte for byte. (fisher_solve: tests/solvers/test_fisher_solve_inputs.cpp.)
#include <fisherkit/test_support/checkpoint_layout.hpp>
#include <fisherkit/test_support/run_tool.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fisherkit::test_support::read_file;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::ToolRun;
using fisherkit::test_support::write_file;
using ::testing::HasSubstr;

ToolRun run(const std::string& tool, const std::vector<std::string>& args) {
  return fisherkit::test_support::run_tool(tool, args);
}

// Fills `names` in `dir` with distinct contents and returns what each holds.
std::map<fs::path, std::string> plant(const fs::path& dir, const std::vector<std::string>& names) {
  std::map<fs::path, std::string> files;
  for (const auto& n : names) {
    files[dir / n] = "existing " + n + " before the refused run\n";
    write_file(dir / n, files[dir / n]);
  }
  return files;
}

// Every file of `dir` (recursively) with its bytes.
std::map<fs::path, std::string> snapshot(const fs::path& dir) {
  std::map<fs::path, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[e.path()] = read_file(e.path());
  return files;
}

void expect_refused(const ToolRun& r, const std::string& message) {
  EXPECT_EQ(r.signal, 0);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(message));
}

const char* kPerUpdate =
    "update,episode,method,step_norm,angle_to_exact,relative_residual,iterations,"
    "operator_applications,seconds\n0,0,cg,0.9,0.05,1e-4,10,10,0.001\n";
const char* kEigen =
    "update,damping,lambda_max_exact,lambda_max_power,lambda_max_lanczos,lambda_max_paper,"
    "power_operator_applications,lanczos_operator_applications,paper_operator_applications,"
    "exact_step_norm\n0,6,80,79.9,80,79,20,30,4000,1\n";

const std::vector<std::string> kInversionOutputs = {"summary.json",
                                                    "summary.md",
                                                    "inversion.dat",
                                                    "inversion.gp",
                                                    "inversion.png",
                                                    "inversion.svg",
                                                    "lambda_max_estimators.dat",
                                                    "lambda_max_estimators.gp",
                                                    "lambda_max_estimators.png",
                                                    "lambda_max_estimators.svg"};

TEST(RefusedInputsKeepOutputs, AnalyzeInversion) {
  const ScratchFolder dir("keep_outputs");
  const fs::path study = dir / "study";
  write_file(study / "per_update.csv", kPerUpdate);
  write_file(study / "eigen.csv", kEigen);
  plant(study, kInversionOutputs);
  plant(dir / "elsewhere", kInversionOutputs);
  struct Case {
    std::string file, content, message;
  };
  const Case cases[] = {
      {"eigen.csv", std::string(kEigen) + "1,6,eighty,1,1,1,1,1,1,1\n", "eigen.csv:3"},
      {"per_update.csv", "update,episode\n0,0\n", "per_update.csv: missing column"},
      {"run.json", "{\"env\": ", "run.json: not valid JSON"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    write_file(study / c.file, c.content);
    const auto before = snapshot(dir.path());
    expect_refused(run("analyze", {"inversion", study.string()}), c.message);
    expect_refused(
        run("analyze", {"inversion", study.string(), "--out", (dir / "elsewhere").string()}),
        c.message);
    EXPECT_EQ(snapshot(dir.path()), before);
    write_file(study / "per_update.csv", kPerUpdate);
    write_file(study / "eigen.csv", kEigen);
    fs::remove(study / "run.json");
  }
}

TEST(RefusedInputsKeepOutputs, AnalyzeRuns) {
  const ScratchFolder dir("keep_outputs");
  const fs::path good = dir / "good", bad = dir / "bad";
  for (const auto& r : {good, bad}) {
    write_file(r / "config.json", R"({"preset": "ngdqn-cg", "env": "CartPole-v0", "seed": 1})");
    write_file(r / "episodes.csv", "episode,steps,return\n0,10,10\n1,12,12\n");
  }
  plant(dir / "out", {"runs.csv", "groups.csv", "summary.json", "summary.md", "training_curves.png",
                      "training_curves.svg", "training_curves.dat", "training_curves.gp",
                      "training_runs.png", "best100_boxplot.png", "best100_boxplot.svg"});
  struct Case {
    std::string file, content, message;
  };
  const Case cases[] = {
      {"config.json", R"({"env": "CartPole-v0", "seed": 1})", "config.json: no \"preset\""},
      {"config.json", "{", "config.json: not valid JSON"},
      {"episodes.csv", "episode,steps,return\n0,10\n", "episodes.csv:2"},
      {"summary.json", "[1, 2", "summary.json: not valid JSON"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file + ": " + c.content);
    const std::string kept = fs::exists(bad / c.file) ? read_file(bad / c.file) : "";
    write_file(bad / c.file, c.content);
    const auto before = snapshot(dir / "out");
    expect_refused(
        run("analyze", {"runs", good.string(), bad.string(), "--out", (dir / "out").string()}),
        c.message);
    EXPECT_EQ(snapshot(dir / "out"), before);
    if (kept.empty())
      fs::remove(bad / c.file);
    else
      write_file(bad / c.file, kept);
  }
}

TEST(RefusedInputsKeepOutputs, BenchInversionReplayOfALogWithAMalformedSnapshot) {
  const ScratchFolder dir("keep_outputs");
  // A real log (10 episodes, every 10th update), then snapshot 1's theta cut
  // short with h5py: the header and snapshot 0 read, the comparison would fail half-way.
  const fs::path live = dir / "live";
  const auto trained = run("bench_inversion", {"--episodes", "10", "--seed", "3", "--every", "10",
                                               "--no-figures", "--out", live.string()});
  ASSERT_EQ(trained.exit_code, 0) << trained.err;
  const fs::path log = dir / "bad.h5";
  fs::copy_file(live / "fisher.h5", log);
  const std::string script =
      "import h5py, sys\n"
      "f = h5py.File(sys.argv[1], 'r+')\n"
      "s = f['snapshots']\n"
      "assert len(s) >= 2, len(s)\n"
      "g = s['1']\n"
      "t = g['theta'][...]\n"
      "del g['theta']\n"
      "g['theta'] = t[:-1]\n";
  write_file(dir / "cut.py", script);
  ASSERT_EQ(
      std::system(("/usr/bin/python3 " + (dir / "cut.py").string() + " " + log.string()).c_str()),
      0);
  const fs::path out = dir / "out";
  plant(out, {"per_update.csv", "eigen.csv", "run.json", "summary.json", "summary.md",
              "inversion.png", "inversion.svg", "fisher.h5"});
  const auto before = snapshot(out);
  expect_refused(
      run("bench_inversion", {"--replay", log.string(), "--no-figures", "--out", out.string()}),
      "snapshot 1");
  EXPECT_EQ(snapshot(out), before);
  write_file(dir / "not_hdf5.h5", "not an HDF5 file\n");
  expect_refused(
      run("bench_inversion", {"--replay", (dir / "not_hdf5.h5").string(), "--out", out.string()}),
      "not_hdf5.h5");
  EXPECT_EQ(snapshot(out), before);
}

TEST(RefusedInputsKeepOutputs, NgdqnResumeOfACorruptRunFolder) {
  const ScratchFolder dir("keep_outputs");
  const fs::path run_dir = dir / "run";
  const fs::path log = dir / "fisher.h5";
  const auto trained =
      run("ngdqn", {"train", "--preset", "ngdqn-cg", "--env", "CartPole-v0", "--episodes", "2",
                    "--checkpoint-every", "1", "--log-fisher", log.string(), "--progress", "none",
                    "--set", "batch_size=8", "--set", "memory_size=64", "--out", run_dir.string()});
  ASSERT_EQ(trained.exit_code, 0) << trained.err;
  const std::string checkpoint = read_file(run_dir / "checkpoint.bin");
  const std::string run_json = read_file(run_dir / "run.json");
  const std::string config_json = read_file(run_dir / "config.json");
  const std::string fisher_log = read_file(log);
  ASSERT_GT(checkpoint.size(), 100u);
  namespace ts = fisherkit::test_support;
  const std::size_t first_action = ts::checkpoint_layout(checkpoint).replay_actions + 8;
  // The fuzzers' 22-byte checkpoint: magic, version 1, a 4 GiB configuration length and "{}".
  const std::string four_gib_length =
      "FKAGENT1" + std::string("\x01\0\0\0", 4) + std::string("\xff\xff\xff\xff\0\0\0\0", 8) + "{}";
  struct Case {
    std::string name;
    fs::path file;
    std::string content, message;
  };
  const Case cases[] = {
      {"truncated checkpoint", run_dir / "checkpoint.bin",
       checkpoint.substr(0, checkpoint.size() / 2), "checkpoint.bin"},
      {"checkpoint of garbage", run_dir / "checkpoint.bin", "FKCKPT01 but nothing after",
       "checkpoint.bin"},
      {"checkpoint whose configuration is not JSON", run_dir / "checkpoint.bin",
       ts::with_config(checkpoint, R"({"preset": )"),
       "checkpoint.bin: checkpoint corrupt at config: not JSON"},
      {"checkpoint with a 4 GiB length in 22 bytes", run_dir / "checkpoint.bin", four_gib_length,
       "checkpoint.bin: checkpoint corrupt at config: 4294967295 bytes announced, 2 left"},
      // NGDQN's TD loss refused it only at the first update, after episodes.csv was rewritten.
      {"checkpoint with a replay action CartPole does not have", run_dir / "checkpoint.bin",
       ts::patched<std::int32_t>(checkpoint, first_action, 7),
       "checkpoint.bin: checkpoint replay memory is corrupt: transition 0 has action 7, outside "
       "[0, 2)"},
      {"run.json with log_every 0", run_dir / "run.json",
       R"({"log_fisher": ")" + log.string() +
           R"(", "log_every": 0, "log_episodes": -1, "checkpoint_every": 1})",
       "--log-every"},
      {"run.json without fields", run_dir / "run.json", "{}", "log_fisher"},
      {"config.json of the wrong type", run_dir / "config.json", "{\"preset\": 1}", "preset"},
      {"corrupt Fisher log", log, "not an HDF5 file", "fisher.h5"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    write_file(c.file, c.content);
    const auto before = snapshot(dir.path());
    expect_refused(run("ngdqn", {"train", "--resume", run_dir.string(), "--progress", "none"}),
                   c.message);
    EXPECT_EQ(snapshot(dir.path()), before);
    write_file(run_dir / "checkpoint.bin", checkpoint);
    write_file(run_dir / "run.json", run_json);
    write_file(run_dir / "config.json", config_json);
    write_file(log, fisher_log);
  }
  // A fresh run over an existing folder (--force) with bad options writes nothing either.
  const auto before = snapshot(dir.path());
  expect_refused(run("ngdqn", {"train", "--preset", "ngdqn-cg", "--env", "CartPole-v0", "--force",
                               "--set", "gamma=2", "--out", run_dir.string()}),
                 "gamma");
  expect_refused(run("ngdqn", {"train", "--preset", "ngdqn-cg", "--env", "CartPole-v0", "--force",
                               "--log-fisher", (dir / "no_such_folder" / "f.h5").string(), "--out",
                               run_dir.string()}),
                 "no_such_folder");
  EXPECT_EQ(snapshot(dir.path()), before);
}

}  // namespace
