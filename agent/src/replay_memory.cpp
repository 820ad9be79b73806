#include "fisherkit/agent/replay_memory.hpp"

#include "fisherkit/agent/binary_io.hpp"
#include "fisherkit/random/portable.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fisherkit::agent {

ReplayMemory::ReplayMemory(int capacity, int observation_size)
    : capacity_(capacity), obs_(observation_size) {
  if (capacity < 1) throw std::invalid_argument("ReplayMemory: capacity must be >= 1");
  if (observation_size < 1)
    throw std::invalid_argument("ReplayMemory: observation_size must be >= 1");
  states_.resize(capacity, observation_size);
  next_states_.resize(capacity, observation_size);
  actions_.resize(capacity);
  rewards_.resize(capacity);
  terminal_.resize(capacity);
}

void ReplayMemory::push(const Eigen::Ref<const Eigen::VectorXd>& state, int action, double reward,
                        const Eigen::Ref<const Eigen::VectorXd>& next_state, bool terminal) {
  if (state.size() != obs_ || next_state.size() != obs_)
    throw std::invalid_argument(
        "ReplayMemory::push: observation of size " + std::to_string(state.size()) + " / " +
        std::to_string(next_state.size()) + ", expected " + std::to_string(obs_));
  states_.row(next_) = state.transpose();
  next_states_.row(next_) = next_state.transpose();
  actions_[next_] = action;
  rewards_[next_] = reward;
  terminal_[next_] = terminal ? 1 : 0;
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
}

void ReplayMemory::sample_indices(int n, bool with_replacement, std::mt19937_64& rng,
                                  std::vector<int>& indices) const {
  if (n < 1) throw std::invalid_argument("ReplayMemory::sample: n must be >= 1");
  if (size_ == 0) throw std::invalid_argument("ReplayMemory::sample: the memory is empty");
  if (!with_replacement && n > size_)
    throw std::invalid_argument("ReplayMemory::sample: " + std::to_string(n) +
                                " distinct transitions requested from " + std::to_string(size_));
  indices.resize(n);
  if (with_replacement) {
    for (int j = 0; j < n; ++j) indices[j] = static_cast<int>(random::integer(rng, 0, size_));
    return;
  }
  // Floyd's algorithm: n distinct values from [0, size) in O(n²) comparisons and no O(size)
  // scratch.
  int filled = 0;
  for (int j = size_ - n; j < size_; ++j) {
    const int t = static_cast<int>(random::integer(rng, 0, j + 1));
    const bool seen =
        std::find(indices.begin(), indices.begin() + filled, t) != indices.begin() + filled;
    indices[filled++] = seen ? j : t;
  }
}

void ReplayMemory::gather(const std::vector<int>& indices, Batch& batch) const {
  const int n = static_cast<int>(indices.size());
  if (batch.states.rows() != n || batch.states.cols() != obs_) {
    batch.states.resize(n, obs_);
    batch.next_states.resize(n, obs_);
    batch.rewards.resize(n);
    batch.actions.resize(n);
  }
  batch.terminal.resize(n);
  for (int j = 0; j < n; ++j) {
    const int i = indices[j];
    if (i < 0 || i >= size_) throw std::out_of_range("ReplayMemory::gather: index out of range");
    batch.states.row(j) = states_.row(i);
    batch.next_states.row(j) = next_states_.row(i);
    batch.actions[j] = actions_[i];
    batch.rewards[j] = rewards_[i];
    batch.terminal[j] = terminal_[i];
  }
}

void ReplayMemory::sample(int n, bool with_replacement, std::mt19937_64& rng, Batch& batch) {
  sample_indices(n, with_replacement, rng, scratch_);
  gather(scratch_, batch);
}

void ReplayMemory::save(std::ostream& out) const {
  binary::write<std::int32_t>(out, capacity_);
  binary::write<std::int32_t>(out, obs_);
  binary::write<std::int32_t>(out, size_);
  binary::write<std::int32_t>(out, next_);
  const auto cells = static_cast<std::uint64_t>(size_) * obs_;
  binary::write_array(out, states_.data(), cells);
  binary::write_array(out, next_states_.data(), cells);
  binary::write_array(out, actions_.data(), size_);
  binary::write_array(out, rewards_.data(), size_);
  binary::write_array(out, terminal_.data(), size_);
}

void ReplayMemory::load(std::istream& in, int num_actions) {
  const auto capacity = binary::read<std::int32_t>(in, "replay capacity");
  const auto obs = binary::read<std::int32_t>(in, "replay observation size");
  if (capacity != capacity_ || obs != obs_)
    throw std::runtime_error("checkpoint replay memory has capacity " + std::to_string(capacity) +
                             " and observation size " + std::to_string(obs) + ", expected " +
                             std::to_string(capacity_) + " and " + std::to_string(obs_));
  const auto size = binary::read<std::int32_t>(in, "replay size");
  const auto next = binary::read<std::int32_t>(in, "replay position");
  // Until the ring buffer is full, push() writes the slot after the last one filled.
  if (size < 0 || size > capacity || next < 0 || next >= capacity ||
      (size < capacity && next != size))
    throw std::runtime_error("checkpoint replay memory is corrupt: fill level " +
                             std::to_string(size) + " and write position " + std::to_string(next) +
                             " with capacity " + std::to_string(capacity));
  const auto states = binary::read_vector<double>(in, "replay states");
  const auto next_states = binary::read_vector<double>(in, "replay next states");
  const auto actions = binary::read_vector<int>(in, "replay actions");
  const auto rewards = binary::read_vector<double>(in, "replay rewards");
  const auto terminal = binary::read_vector<std::uint8_t>(in, "replay terminal flags");
  const auto cells = static_cast<std::size_t>(size) * obs;
  if (states.size() != cells || next_states.size() != cells ||
      actions.size() != static_cast<std::size_t>(size) ||
      rewards.size() != static_cast<std::size_t>(size) ||
      terminal.size() != static_cast<std::size_t>(size))
    throw std::runtime_error("checkpoint replay memory is corrupt (array lengths)");
  // The update indexes Q by the stored action and the network refuses non-finite inputs: what a
  // run could not have pushed must not reach them.
  const auto bad = [](int i, const std::string& what) {
    return std::runtime_error("checkpoint replay memory is corrupt: transition " +
                              std::to_string(i) + " has " + what);
  };
  for (int i = 0; i < size; ++i) {
    if (actions[i] < 0 || actions[i] >= num_actions)
      throw bad(i, "action " + std::to_string(actions[i]) + ", outside [0, " +
                       std::to_string(num_actions) + ")");
    if (terminal[i] > 1) throw bad(i, "terminal flag " + std::to_string(terminal[i]));
    if (!std::isfinite(rewards[i])) throw bad(i, "a non-finite reward");
    for (int k = 0; k < obs; ++k) {
      const auto c = static_cast<std::size_t>(i) * obs + k;
      if (!std::isfinite(states[c]) || !std::isfinite(next_states[c]))
        throw bad(i, "a non-finite state or next state");
    }
  }
  size_ = size;
  next_ = next;
  std::copy(states.begin(), states.end(), states_.data());
  std::copy(next_states.begin(), next_states.end(), next_states_.data());
  std::copy(actions.begin(), actions.end(), actions_.begin());
  std::copy(rewards.begin(), rewards.end(), rewards_.begin());
  std::copy(terminal.begin(), terminal.end(), terminal_.begin());
}

}  // namespace fisherkit::agent
