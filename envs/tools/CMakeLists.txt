# env_rollout: replays an action list or a policy in one environment and writes the trajectory
# as CSV in the golden files' format.
find_package(CLI11 REQUIRED)
add_executable(env_rollout env_rollout.cpp rollout_actions.cpp rollout_csv.cpp rollout_policy.cpp)
target_link_libraries(env_rollout PRIVATE fisherkit::envs fisherkit::random CLI11::CLI11)
