# env_rollout: replays an action list or a policy in one environment and writes the trajectory
# as CSV in the golden files' format.
find_package(CLI11 REQUIRED)
add_executable(env_rollout env_rollout.cpp rollout_actions.cpp rollout_csv.cpp rollout_policy.cpp)
target_link_libraries(env_rollout PRIVATE fisherkit::envs fisherkit::random CLI11::CLI11)
# As envs itself (envs/CMakeLists.txt): the random policy's continuous actions are computed here
# (the portable uniform's low + (high - low) u), and must not become FMAs in a native build, so
# that a rollout is the same bit for bit native or portable.
target_compile_options(env_rollout PRIVATE -ffp-contract=off)
