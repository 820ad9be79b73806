// Fuzz target: the agent's checkpoint reader, Trainer::load_checkpoint(path), as `ngdqn train
// --resume` calls it. Documented errors are std::runtime_error; anything else escapes and is a
// crash. A checkpoint that loads must leave a Trainer that can train on: one episode is run from
// the restored state, where only a TrainingFault (non-finite values) may stop it.
#include "agent_fuzz_configs.hpp"
#include "fisherkit/agent/trainer.hpp"
#include "fuzz_support.hpp"

#include <cstring>
#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fa = fisherkit::agent;
  const std::string path = fisherkit::fuzz::write_input(
      "checkpoint.bin", std::string_view(reinterpret_cast<const char*>(data), size));
  // The input may come from either configuration: the second is tried when the first refuses it
  // for being another's.
  for (const bool dqn : {false, true}) {
    fa::Trainer trainer(fisherkit::fuzz::checkpoint_config(dqn));
    try {
      trainer.load_checkpoint(path);
    } catch (const std::runtime_error& e) {
      fisherkit::fuzz::refused(e.what());
      if (std::strstr(e.what(), "different configuration") != nullptr) continue;
      return 0;
    }
    fisherkit::fuzz::last_refusal().clear();
    try {
      trainer.run_episode();
    } catch (const fa::TrainingFault& e) {
      fisherkit::fuzz::refused(e.what());
    }
    return 0;
  }
  return 0;
}
