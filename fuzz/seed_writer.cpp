// fuzz_seed_writer OUT: writes the small seeds that are outputs of the library itself (tiny
// Fisher logs from FisherLogWriter, checkpoints from the configurations the checkpoint target
// restores into, every preset's config.json, small Matrix Market files from the writer) into
// OUT/<target>/. fuzz/make_seeds.sh adds the tools' outputs and runs this at test time; nothing
// generated is committed.
#include "agent_fuzz_configs.hpp"
#include "fisherkit/agent/trainer.hpp"
#include "fisherkit/fisher/fisher_log.hpp"
#include "fisherkit/solvers/matrix_market.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace fs = std::filesystem;
using namespace fisherkit;

namespace {

void fisher_logs(const fs::path& dir) {
  fisher::FisherLogHeader h;
  h.spec.layers = {2, 3, 2};
  h.beta = 1.0;
  h.env = "CartPole-v0";
  h.seed = 7;
  fisher::FisherLogWriterOptions o;
  o.reserved_snapshots = 4;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  const fisher::Mlp net(h.spec);
  auto snapshot = [&](int i, bool with_x) {
    fisher::Snapshot s;
    s.theta = net.init_params(rng);
    s.states = fisher::Matrix::NullaryExpr(3, 2, [&] { return normal(rng); });
    s.actions = Eigen::VectorXi::LinSpaced(3, 0, 1);
    s.targets = fisher::Vector::NullaryExpr(3, [&] { return normal(rng); });
    s.grad = fisher::Vector::NullaryExpr(net.num_params(), [&] { return normal(rng); });
    if (with_x) {
      fisher::SolveRecord r;
      r.x = s.grad;
      r.solver = "cg";
      r.message = "converged";
      r.stats.iterations = 3;
      s.solve = r;
    }
    s.damping = 6.0;
    s.learning_rate = 0.01;
    s.update = i;
    s.episode = i / 2;
    return s;
  };
  { fisher::FisherLogWriter w((dir / "empty.h5").string(), h, o); }
  {
    fisher::FisherLogWriter w((dir / "two_snapshots.h5").string(), h, o);
    w.append(snapshot(0, true));
    w.append(snapshot(1, false));
  }
  h.spec.layers = {1, 1};
  h.spec.activation = fisher::Activation::relu;
  {
    const fisher::Mlp tiny(h.spec);
    fisher::FisherLogWriter w((dir / "linear.h5").string(), h, o);
    fisher::Snapshot s;
    s.theta = fisher::Vector::Ones(tiny.num_params());
    s.states = fisher::Matrix::Ones(1, 1);
    s.actions = Eigen::VectorXi::Zero(1);
    s.targets = fisher::Vector::Ones(1);
    s.grad = s.theta;
    w.append(s);
  }
}

void checkpoints(const fs::path& dir) {
  for (const bool dqn : {false, true}) {
    agent::Trainer t(fuzz::checkpoint_config(dqn));
    const std::string name = dqn ? "dqn" : "ngdqn";
    t.save_checkpoint((dir / (name + "_start.bin")).string());
    t.run(3);
    t.save_checkpoint((dir / (name + "_3_episodes.bin")).string());
  }
}

void configs(const fs::path& dir) {
  for (const auto& p : agent::preset_names())
    for (const auto& e : agent::preset_envs())
      std::ofstream(dir / (p + "_" + e + ".json"))
          << agent::to_json(agent::make_preset(p, e)).dump(2);
}

void matrices(const fs::path& dir) {
  Eigen::MatrixXd a(3, 3);
  a << 4, 1, 0, 1, 3, -1, 0, -1, 2;
  solvers::write_matrix_market((dir / "symmetric.mtx").string(), a, true);
  solvers::write_matrix_market((dir / "general.mtx").string(), a.leftCols(2), false);
  solvers::write_matrix_market_vector((dir / "vector.mtx").string(), Eigen::VectorXd::Ones(3));
  std::ofstream(dir / "coordinate.mtx") << "%%MatrixMarket matrix coordinate real symmetric\n"
                                           "3 3 4\n1 1 2.5\n2 1 -1\n3 3 4\n3 2 7e-1\n";
  std::ofstream(dir / "coordinate_general.mtx")
      << "%%MatrixMarket matrix coordinate integer general\n2 3 2\n2 1 3\n1 3 -4\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seed_writer OUT\n");
    return 2;
  }
  const fs::path out(argv[1]);
  for (const char* t : {"fisher_log", "agent_checkpoint", "agent_config", "matrix_market"})
    fs::create_directories(out / t);
  fisher_logs(out / "fisher_log");
  checkpoints(out / "agent_checkpoint");
  configs(out / "agent_config");
  matrices(out / "matrix_market");
  return 0;
}
