// Fuzz target: config.json as the agent reads it (`ngdqn train --resume`): nlohmann's parser
// (its json::exception is the documented refusal there), agent::config_from_json (documented:
// std::invalid_argument, which includes a configuration whose stores exceed kMaxStoreValues) and
// the Trainer built from the result (std::invalid_argument for an unsuitable environment).
// Anything else escapes and is a crash. A configuration that is accepted must survive to_json and
// config_from_json unchanged.
#include "fisherkit/agent/config.hpp"
#include "fisherkit/agent/trainer.hpp"
#include "fuzz_support.hpp"

#include <cstdlib>
#include <new>
#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fa = fisherkit::agent;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(data, data + size);
  } catch (const nlohmann::json::exception& e) {
    fisherkit::fuzz::refused(e.what());
    return 0;
  }
  fa::Config c;
  try {
    c = fa::config_from_json(j);
  } catch (const std::invalid_argument& e) {
    fisherkit::fuzz::refused(e.what());
    return 0;
  }
  if (fa::to_json(fa::config_from_json(fa::to_json(c))) != fa::to_json(c)) std::abort();
  try {
    const fa::Trainer trainer(c);
    (void)trainer.parameters().size();
  } catch (const std::invalid_argument& e) {
    fisherkit::fuzz::refused(e.what());
  } catch (const std::bad_alloc&) {
    // validate() bounds every store at kMaxStoreValues (16 GiB of doubles), above what the fuzz
    // runs let a process allocate (ASAN_OPTIONS max_allocation_size_mb): a configuration within
    // the bounds may still be more than the machine has, which is not the reader's to refuse.
    fisherkit::fuzz::refused("std::bad_alloc: a valid configuration larger than this process");
  }
  return 0;
}
