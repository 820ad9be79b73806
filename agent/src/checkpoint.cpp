#include "checkpoint.hpp"

#include "fisherkit/agent/binary_io.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <fcntl.h>
#include <unistd.h>

namespace fisherkit::agent {
namespace {

constexpr char kMagic[8] = {'F', 'K', 'A', 'G', 'E', 'N', 'T', '1'};
constexpr std::uint32_t kCheckpointVersion = 1;
constexpr std::uint64_t kEndMarker = 0x444e454b43484b46ULL;  // "FKHCKEND" backwards

std::string engine_text(const std::mt19937_64& e) {
  std::ostringstream os;
  os << e;
  return os.str();
}

void engine_from(std::mt19937_64& e, const std::string& text, const char* what) {
  std::istringstream is(text);
  is >> e;
  if (!is)
    throw std::runtime_error(std::string("checkpoint has a malformed engine state: ") + what);
}

// The configuration a checkpoint must match: everything but the episode budget (a resumed run
// may be extended).
std::string identity(const Config& c) {
  auto j = to_json(c);
  j.erase("episodes");
  return j.dump();
}

void write_record(std::ostream& out, const EpisodeRecord& r) {
  for_each_episode_field([&](const auto& field) { binary::write(out, r.*field.member); });
}

// An episode record's bytes on disk: what a record count is checked against.
constexpr std::uint64_t record_bytes() {
  std::uint64_t n = 0;
  for_each_episode_field(
      [&](const auto& field) { n += sizeof(typename std::decay_t<decltype(field)>::type); });
  return n;
}

EpisodeRecord read_record(std::istream& in) {
  EpisodeRecord r;
  for_each_episode_field([&](const auto& field) {
    using T = typename std::decay_t<decltype(field)>::type;
    r.*field.member = binary::read<T>(in, "episode record");
  });
  return r;
}

// The configuration the checkpoint embeds. Text that is not JSON, or not a valid configuration,
// is a corrupt checkpoint like any other (the reader's errors are std::runtime_error).
Config read_config(std::istream& in) {
  const std::string text = binary::read_string(in, "config");
  try {
    return config_from_json(nlohmann::json::parse(text));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("checkpoint corrupt at config: not JSON (") + e.what() +
                             ")");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("checkpoint corrupt at config: ") + e.what());
  }
}

// A step size or a damping the run could not have reached: the solvers refuse a negative d, and
// NaN would only surface updates later.
void check_step_state(const Config& config, double learning_rate, double damping) {
  if (!(std::isfinite(learning_rate) && learning_rate >= 0))
    throw std::runtime_error("checkpoint corrupt at learning rate: " +
                             std::to_string(learning_rate));
  // Levenberg-Marquardt keeps a positive d positive; only a run started at d = 0 may hold 0.
  if (!(std::isfinite(damping) && (config.damping > 0 ? damping > 0 : damping >= 0)))
    throw std::runtime_error("checkpoint corrupt at damping: " + std::to_string(damping));
}

void read_state(std::istream& in, const Config& config, int num_actions, TrainingState& state) {
  char magic[8];
  if (!in.read(magic, sizeof magic) || std::string(magic, 8) != std::string(kMagic, 8))
    throw std::runtime_error("not a fisherkit agent checkpoint");
  const auto version = binary::read<std::uint32_t>(in, "version");
  if (version != kCheckpointVersion)
    throw std::runtime_error("checkpoint version " + std::to_string(version) +
                             ", this build reads version " + std::to_string(kCheckpointVersion));
  if (identity(read_config(in)) != identity(config))
    throw std::runtime_error("written by a run with a different configuration");

  // Read into a copy (the shapes to check against), committed only when everything was read.
  TrainingState s = state;
  s.episodes = binary::read_counter(in, "episode count");
  s.steps = binary::read_counter(in, "step count");
  s.updates = binary::read_counter(in, "update count");
  s.learning_rate = binary::read<double>(in, "learning rate");
  s.damping = binary::read<double>(in, "damping");
  check_step_state(config, s.learning_rate, s.damping);
  const auto wall = binary::read<double>(in, "wall time");
  s.sums.update_seconds = binary::read<double>(in, "update time");
  s.sums.solve_seconds = binary::read<double>(in, "solve time");
  s.sums.iterations = binary::read<double>(in, "iterations");
  auto theta = binary::read_eigen(in, "parameters");
  auto target = binary::read_eigen(in, "target parameters");
  if (theta.size() != state.theta.size() || target.size() != state.theta.size())
    throw std::runtime_error("parameter vector of the wrong size");
  s.theta = theta;
  s.theta_target = target;
  const auto has_adam = binary::read<std::uint8_t>(in, "optimiser flag");
  if ((has_adam != 0) != s.adam.has_value())
    throw std::runtime_error("optimiser state does not match the algorithm");
  if (s.adam) s.adam->load(in);
  s.epsilon.load(in);
  s.memory.load(in, num_actions);
  engine_from(s.explore_rng, binary::read_string(in, "exploration engine"), "exploration");
  engine_from(s.replay_rng, binary::read_string(in, "replay engine"), "replay");
  const auto n_records = binary::read_length(in, "episode records", record_bytes());
  if (n_records != static_cast<std::uint64_t>(s.episodes))
    throw std::runtime_error("episode records do not match the episode count");
  s.history.clear();
  s.history.reserve(n_records);
  for (std::uint64_t i = 0; i < n_records; ++i) s.history.push_back(read_record(in));
  if (binary::read<std::uint64_t>(in, "end marker") != kEndMarker)
    throw std::runtime_error("checkpoint is corrupt (bad end marker)");

  // Everything read: commit.
  s.wall.restart(wall);
  state = std::move(s);
}

}  // namespace

void write_checkpoint(const std::string& path, const Config& config, const TrainingState& s) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write checkpoint " + tmp);
    out.write(kMagic, sizeof kMagic);
    binary::write(out, kCheckpointVersion);
    binary::write_string(out, to_json(config).dump());
    binary::write(out, s.episodes);
    binary::write(out, s.steps);
    binary::write(out, s.updates);
    binary::write(out, s.learning_rate);
    binary::write(out, s.damping);
    binary::write(out, s.wall.seconds());
    binary::write(out, s.sums.update_seconds);
    binary::write(out, s.sums.solve_seconds);
    binary::write(out, s.sums.iterations);
    binary::write_vector(out, s.theta);
    binary::write_vector(out, s.theta_target);
    binary::write<std::uint8_t>(out, s.adam ? 1 : 0);
    if (s.adam) s.adam->save(out);
    s.epsilon.save(out);
    s.memory.save(out);
    binary::write_string(out, engine_text(s.explore_rng));
    binary::write_string(out, engine_text(s.replay_rng));
    binary::write<std::uint64_t>(out, s.history.size());
    for (const auto& r : s.history) write_record(out, r);
    binary::write(out, kEndMarker);
    out.flush();
    if (!out) throw std::runtime_error("error writing checkpoint " + tmp);
  }
  // The data must reach the disk before the rename, so a crash leaves the old or the new
  // checkpoint, never a torn one under the final name.
  if (const int fd = ::open(tmp.c_str(), O_RDONLY); fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  std::filesystem::rename(tmp, path);
}

void read_checkpoint(const std::string& path, const Config& config, int num_actions,
                     TrainingState& state) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open checkpoint " + path);
  // The pieces of the state read themselves and know only what they were reading: the file is
  // named here, for every refusal.
  try {
    read_state(in, config, num_actions, state);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace fisherkit::agent
