# One test executable per file: test_<name>.cpp -> tests/bench_<name>.
# The tests of the Google Benchmark suites need them built (FISHERKIT_BUILD_BENCHMARKS).
set(FISHERKIT_SUITE_TESTS test_bench_solvers.cpp test_benchmark_suites.cpp test_peers.cpp)
file(GLOB FISHERKIT_BENCH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${FISHERKIT_BENCH_TESTS})
  get_filename_component(file ${src} NAME)
  if(file IN_LIST FISHERKIT_SUITE_TESTS AND NOT TARGET bench_solvers)
    continue()
  endif()
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "^test_" "" stem ${stem})
  fisherkit_add_test(NAME bench_${stem} SOURCES ${src} LIBS fisherkit::bench)
endforeach()

# The end-to-end tests run the tools (and a short `ngdqn train`): build them first.
add_dependencies(bench_bench_inversion bench_inversion ngdqn)
add_dependencies(bench_bench_inversion_scale bench_inversion)
add_dependencies(bench_bench_inversion_axes bench_inversion)
# The regime test checks the logged θ₀ against the agent's init stream (agent::stream_seed).
add_dependencies(bench_bench_inversion_regime bench_inversion)
target_link_libraries(bench_bench_inversion_regime PRIVATE fisherkit::agent)
if(TARGET bench_solvers)
  add_dependencies(bench_bench_solvers bench_solvers ngdqn)
  add_dependencies(bench_benchmark_suites bench_solvers bench_fisher bench_envs)
  add_dependencies(bench_peers bench_solvers bench_fisher)
endif()
add_dependencies(bench_refused_inputs_keep_outputs bench_inversion ngdqn analyze)
# Corrupts checkpoints field by field (test_support/checkpoint_layout.hpp reads them).
target_link_libraries(bench_refused_inputs_keep_outputs PRIVATE fisherkit::agent)
add_dependencies(bench_update_cost ngdqn)
