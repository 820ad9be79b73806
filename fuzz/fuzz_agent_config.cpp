// Fuzz target: config.json as the agent reads it (`ngdqn train --resume`): nlohmann's parser
// (its json::exception is the documented refusal there), agent::config_from_json (documented:
// std::invalid_argument) and the Trainer built from the result (std::invalid_argument for an
// unsuitable environment). Anything else is a finding (tolerance.hpp). A configuration that is
// accepted must survive to_json and config_from_json unchanged.
#include "fisherkit/agent/config.hpp"
#include "fisherkit/agent/trainer.hpp"
#include "fuzz_support.hpp"
#include "tolerance.hpp"

#include <cstdlib>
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
  if (fisherkit::fuzz::tolerant() && fisherkit::fuzz::known_float_cast_issue(j)) {
    fisherkit::fuzz::refused("skipped: known issue A (a float in an integer field)");
    return 0;
  }
  try {
    const fa::Config c = fa::config_from_json(j);
    if (fa::to_json(fa::config_from_json(fa::to_json(c))) != fa::to_json(c)) std::abort();
    const fa::Trainer trainer(c);
    (void)trainer.parameters().size();
  } catch (const std::invalid_argument& e) {
    fisherkit::fuzz::refused(e.what());
  } catch (const std::exception& e) {
    fisherkit::fuzz::undocumented(e, "config_from_json / Trainer");
    fisherkit::fuzz::refused(e.what());
  }
  return 0;
}
