// make(id): the table of Gym ids. Registering an environment is one line in kRegistry.

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "fisherkit/envs/acrobot.hpp"
#include "fisherkit/envs/cartpole.hpp"
#include "fisherkit/envs/env.hpp"
#include "fisherkit/envs/lunar_lander.hpp"

namespace fisherkit::envs {
namespace {

struct Registration {
  std::string_view id;
  std::unique_ptr<Env> (*create)();
};

template <class E, auto... Args>
std::unique_ptr<Env> create() {
  return std::make_unique<E>(Args...);
}

template <bool Continuous>
std::unique_ptr<Env> create_lunar_lander() {
  return std::make_unique<LunarLander>(LunarLanderOptions{.continuous = Continuous});
}

constexpr std::array kRegistry = {
    Registration{"CartPole-v0", &create<CartPole, CartPole::Version::v0>},
    Registration{"CartPole-v1", &create<CartPole, CartPole::Version::v1>},
    Registration{"Acrobot-v1", &create<Acrobot>},
    Registration{"LunarLander-v2", &create_lunar_lander<false>},
    Registration{"LunarLanderContinuous-v2", &create_lunar_lander<true>},
};

}  // namespace

std::unique_ptr<Env> make(std::string_view id) {
  for (const Registration& r : kRegistry) {
    if (r.id == id) return r.create();
  }
  std::string known;
  for (const Registration& r : kRegistry) known += (known.empty() ? "" : ", ") + std::string(r.id);
  throw std::invalid_argument("unknown environment id '" + std::string(id) +
                              "' (known ids: " + known + ")");
}

std::vector<std::string> registered_ids() {
  std::vector<std::string> ids;
  for (const Registration& r : kRegistry) ids.emplace_back(r.id);
  return ids;
}

}  // namespace fisherkit::envs
