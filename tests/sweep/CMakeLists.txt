# The sweep library (spec, plan and names, Slurm scripts, status) in one executable; the sweep
# command's local backend, which runs real `ngdqn train` processes, in another.
fisherkit_add_test(NAME sweep_unit SOURCES test_spec.cpp test_plan.cpp test_slurm_scripts.cpp
                                           test_status.cpp
  LIBS fisherkit::sweep)
fisherkit_add_test(NAME sweep_local SOURCES test_sweep_local.cpp LIBS fisherkit::sweep)
add_dependencies(sweep_local sweep)

# The Slurm backend against a real cluster: scripts/slurm-local.sh up (CI brings it up and down
# around the tests). Labelled `slurm`; they fail when no cluster answers, unless
# FISHERKIT_SKIP_SLURM=1 (or `ctest -LE slurm`). One at a time: they share the node's CPUs.
add_executable(sweep_slurm test_sweep_slurm.cpp)
target_link_libraries(sweep_slurm PRIVATE fisherkit::sweep GTest::gmock GTest::gtest_main)
target_include_directories(sweep_slurm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_compile_definitions(sweep_slurm PRIVATE
  FISHERKIT_SHARED_DIR="${FISHERKIT_SHARED_DIR}"
  FISHERKIT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  FISHERKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(sweep_slurm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(sweep_slurm sweep)
gtest_discover_tests(sweep_slurm DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
  PROPERTIES TIMEOUT 300 LABELS slurm RESOURCE_LOCK slurm_cluster)
