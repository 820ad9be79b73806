// make(id) and registered_ids(): every Gym id the project promises, with Gym's registration,
// and a clear error for an unknown id.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "fisherkit/envs/env.hpp"

namespace fisherkit::envs {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

struct Registered {
  std::string id;
  int observation_size, num_actions, max_episode_steps;
  double reward_threshold;
};

void PrintTo(const Registered& r, std::ostream* os) {
  *os << r.id;
}

class RegistryEntry : public ::testing::TestWithParam<Registered> {};

TEST_P(RegistryEntry, MakesTheEnvironmentWithGymsRegistration) {
  const Registered& e = GetParam();
  EXPECT_THAT(registered_ids(), Contains(e.id));
  const auto env = make(e.id);
  ASSERT_NE(env, nullptr);
  EXPECT_EQ(env->id(), e.id);
  EXPECT_EQ(env->observation_size(), e.observation_size);
  EXPECT_EQ(env->num_actions(), e.num_actions);
  EXPECT_EQ(env->max_episode_steps(), e.max_episode_steps);
  EXPECT_EQ(env->reward_threshold(), e.reward_threshold);
}

INSTANTIATE_TEST_SUITE_P(Classic, RegistryEntry,
                         ::testing::Values(Registered{"CartPole-v0", 4, 2, 200, 195.0},
                                           Registered{"CartPole-v1", 4, 2, 500, 475.0},
                                           Registered{"Acrobot-v1", 6, 3, 500, -100.0}),
                         [](const auto& info) {
                           std::string name = info.param.id;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST(Registry, EveryRegisteredIdMakesAWorkingEnvironment) {
  ASSERT_FALSE(registered_ids().empty());
  for (const std::string& id : registered_ids()) {
    SCOPED_TRACE(id);
    const auto env = make(id);
    EXPECT_EQ(env->id(), id);
    const std::vector<float> obs = env->reset(1);
    EXPECT_EQ(static_cast<int>(obs.size()), env->observation_size());
    const StepResult r =
        env->num_actions() > 0 ? env->step(0) : env->step(env->action_bounds()->low);
    EXPECT_EQ(static_cast<int>(r.obs.size()), env->observation_size());
    EXPECT_EQ(env->elapsed_steps(), 1);
  }
}

TEST(Registry, EachMakeReturnsAnIndependentEnvironment) {
  const auto a = make("CartPole-v1");
  const auto b = make("CartPole-v1");
  a->reset(1);
  b->reset(2);
  EXPECT_NE(a->state(), b->state());
  a->step(1);
  EXPECT_EQ(a->elapsed_steps(), 1);
  EXPECT_EQ(b->elapsed_steps(), 0);
}

TEST(Registry, UnknownIdIsAnInvalidArgumentListingTheKnownIds) {
  EXPECT_THROW(make("CartPole-v2"), std::invalid_argument);
  std::string message;
  try {
    make("cartpole-v1");  // ids are case-sensitive, as in Gym
  } catch (const std::invalid_argument& e) {
    message = e.what();
  }
  EXPECT_THAT(message, HasSubstr("cartpole-v1"));
  for (const std::string& id : registered_ids()) EXPECT_THAT(message, HasSubstr(id));
}

}  // namespace
}  // namespace fisherkit::envs
