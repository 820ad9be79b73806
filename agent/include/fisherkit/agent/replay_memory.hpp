#pragma once
// Fixed-capacity replay memory (a ring buffer, oldest overwritten first, as Baselines'
// ReplayBuffer) with uniform sampling with or without replacement.

#include <Eigen/Core>

#include <cstdint>
#include <iosfwd>
#include <random>
#include <vector>

namespace fisherkit::agent {

/// A sampled minibatch: row j of `states` / `next_states` is transition j.
/// `terminal[j]` = 1 when the target must not bootstrap from next_states.row(j).
struct Batch {
  Eigen::MatrixXd states;              ///< n × observation size
  Eigen::MatrixXd next_states;         ///< n × observation size
  Eigen::VectorXi actions;             ///< n
  Eigen::VectorXd rewards;             ///< n
  std::vector<std::uint8_t> terminal;  ///< n
  int size() const { return static_cast<int>(actions.size()); }
};

class ReplayMemory {
 public:
  /// capacity ≥ 1 and observation_size ≥ 1, else std::invalid_argument.
  ReplayMemory(int capacity, int observation_size);

  /// Stores one transition; `terminal` means "do not bootstrap from next_state".
  void push(const Eigen::Ref<const Eigen::VectorXd>& state, int action, double reward,
            const Eigen::Ref<const Eigen::VectorXd>& next_state, bool terminal);

  int size() const { return size_; }
  int capacity() const { return capacity_; }
  int observation_size() const { return obs_; }

  /// Draws n indices uniformly from [0, size()): with replacement, independent draws (Baselines);
  /// without, n distinct indices (Floyd's algorithm; needs n ≤ size()). `indices` is resized.
  /// One fisherkit::random::integer draw per index: the same indices with any standard library.
  void sample_indices(int n, bool with_replacement, std::mt19937_64& rng,
                      std::vector<int>& indices) const;
  /// Copies the transitions at `indices` into `batch`, reusing its storage when sizes match.
  void gather(const std::vector<int>& indices, Batch& batch) const;
  /// sample_indices then gather.
  void sample(int n, bool with_replacement, std::mt19937_64& rng, Batch& batch);

  /// Transition i in storage order (0 ≤ i < size()), for tests and inspection.
  Eigen::VectorXd state(int i) const { return states_.row(i).transpose(); }
  Eigen::VectorXd next_state(int i) const { return next_states_.row(i).transpose(); }
  int action(int i) const { return actions_[i]; }
  double reward(int i) const { return rewards_[i]; }
  bool terminal(int i) const { return terminal_[i] != 0; }
  /// The slot the next push writes.
  int next_index() const { return next_; }

  /// Exact binary round trip of the whole memory (contents, fill level, write position).
  void save(std::ostream& out) const;
  /// Restores what save() wrote from a seekable stream. What push() could not have stored with an
  /// environment of `num_actions` discrete actions is refused with std::runtime_error naming the
  /// transition: an action outside [0, num_actions), a terminal flag other than 0 or 1, a
  /// non-finite state, next state or reward; so are another capacity or observation size, a fill
  /// level or write position a ring buffer cannot have, array lengths that do not match the fill
  /// level, and a short stream. The memory is unchanged when load throws.
  void load(std::istream& in, int num_actions);

 private:
  int capacity_;
  int obs_;
  int size_ = 0;
  int next_ = 0;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> states_, next_states_;
  std::vector<int> actions_;
  std::vector<double> rewards_;
  std::vector<std::uint8_t> terminal_;
  std::vector<int> scratch_;
};

}  // namespace fisherkit::agent
