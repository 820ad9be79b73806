// Fuzz target: the agent's checkpoint reader, Trainer::load_checkpoint(path), as `ngdqn train
// --resume` calls it. Documented errors are std::runtime_error; anything else is a finding
// (tolerance.hpp). A checkpoint that loads must leave a Trainer that can train on: one episode
// is run from the restored state.
#include "agent_fuzz_configs.hpp"
#include "fisherkit/agent/trainer.hpp"
#include "fuzz_support.hpp"
#include "tolerance.hpp"

#include <cstring>
#include <stdexcept>

namespace {

// Returns true when the checkpoint loaded; false when it was refused (or tolerated).
bool load_into(fisherkit::agent::Trainer& trainer, const std::string& path, bool& other_config) {
  other_config = false;
  try {
    trainer.load_checkpoint(path);
    return true;
  } catch (const std::runtime_error& e) {
    other_config = std::strstr(e.what(), "different configuration") != nullptr;
    fisherkit::fuzz::refused(e.what());
  } catch (const std::exception& e) {
    fisherkit::fuzz::undocumented(e, "Trainer::load_checkpoint");
    fisherkit::fuzz::refused(e.what());
  }
  return false;
}

// The configuration a checkpoint embeds (after the 8-byte magic and the 4-byte version, a
// length-prefixed JSON string), for the known-issue filter of a tolerant run.
bool embeds_known_float_cast_issue(const std::uint8_t* data, std::size_t size) {
  std::uint64_t n = 0;
  if (size < 20) return false;
  std::memcpy(&n, data + 12, sizeof n);
  if (n > size - 20) return false;
  try {
    return fisherkit::fuzz::known_float_cast_issue(nlohmann::json::parse(data + 20, data + 20 + n));
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fa = fisherkit::agent;
  if (fisherkit::fuzz::tolerant() && embeds_known_float_cast_issue(data, size)) {
    fisherkit::fuzz::refused("skipped: known issue A (a float in an integer field)");
    return 0;
  }
  const std::string path = fisherkit::fuzz::write_input(
      "checkpoint.bin", std::string_view(reinterpret_cast<const char*>(data), size));
  for (const bool dqn : {false, true}) {
    fa::Trainer trainer(fisherkit::fuzz::checkpoint_config(dqn));
    bool other_config = false;
    if (load_into(trainer, path, other_config)) {
      fisherkit::fuzz::last_refusal().clear();
      // Known issue F: DQN's update indexes Q with restored actions unchecked (a heap overflow);
      // NGDQN's TD loss checks them. A tolerant run trains on from DQN checkpoints no further.
      if (dqn && fisherkit::fuzz::tolerant()) return 0;
      try {
        trainer.run_episode();
      } catch (const fa::TrainingFault& e) {
        // Non-finite restored values stop training with a named fault: a clean outcome.
        fisherkit::fuzz::refused(e.what());
      } catch (const std::exception& e) {
        // Known issue F: a restored replay memory is not validated (actions out of range).
        fisherkit::fuzz::undocumented(e, "Trainer::run_episode after load_checkpoint");
        fisherkit::fuzz::refused(e.what());
      }
      return 0;
    }
    if (!other_config) return 0;
  }
  return 0;
}
