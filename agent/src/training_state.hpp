#pragma once
// The state a training run carries from one update and one episode to the next: exactly what a
// checkpoint holds besides the configuration. The loop and the update steps read and write it;
// what they own themselves (buffers, solver workspaces, the environment mid-episode) is scratch,
// rebuilt from this state and the configuration.

#include "fisherkit/agent/adam.hpp"
#include "fisherkit/agent/episode_log.hpp"
#include "fisherkit/agent/exploration.hpp"
#include "fisherkit/agent/replay_memory.hpp"
#include "fisherkit/agent/trainer.hpp"

#include <Eigen/Core>

#include <chrono>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace fisherkit::agent {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// The run's wall time: earlier sessions (restored from a checkpoint) plus this one.
struct WallClock {
  double offset = 0;
  Clock::time_point session_start = Clock::now();
  double seconds() const { return offset + seconds_since(session_start); }
  /// A new session whose earlier sessions took `earlier` seconds.
  void restart(double earlier) {
    offset = earlier;
    session_start = Clock::now();
  }
};

/// Sums over the run's updates, for UpdateTiming.
struct UpdateSums {
  double update_seconds = 0;
  double solve_seconds = 0;
  double iterations = 0;
};

/// What one update reports to the loop.
struct UpdateStats {
  double update_seconds = 0;  ///< the whole update
  double solve_seconds = 0;   ///< NGDQN: the inner solve; DQN: the Adam step
  int iterations = 0;         ///< Krylov iterations (0 for exact methods' and Adam's steps)
};

struct TrainingState {
  TrainingState(ReplayMemory memory, EpsilonSchedule epsilon)
      : memory(std::move(memory)), epsilon(std::move(epsilon)) {}

  std::int64_t episodes = 0;  ///< episodes finished
  std::int64_t steps = 0;     ///< environment steps taken
  std::int64_t updates = 0;   ///< updates made
  double learning_rate = 0;   ///< the α of the next update
  double damping = 0;         ///< the d of the next natural-gradient solve
  WallClock wall;
  UpdateSums sums;
  Eigen::VectorXd theta;         ///< the online network's parameters
  Eigen::VectorXd theta_target;  ///< the target network's (DQN with target_update_every > 1)
  std::optional<Adam> adam;      ///< DQN's optimiser
  ReplayMemory memory;
  EpsilonSchedule epsilon;
  std::mt19937_64 explore_rng;  ///< ε-greedy draws
  std::mt19937_64 replay_rng;   ///< minibatch sampling
  std::vector<EpisodeRecord> history;
};

/// Stops the run: a TrainingFault naming the update and the episode it happened in.
[[noreturn]] inline void fault(const TrainingState& s, const std::string& what) {
  throw TrainingFault(what, s.updates, s.episodes);
}

}  // namespace fisherkit::agent
