# Fuzz targets for every reader of user files (one file per target, named by reader), and the
# replay of their regression inputs. See fuzz/README.md.
#
#   FISHERKIT_FUZZ=ON (clang): fuzz_<target> libFuzzer executables, fuzz_seed_writer, and CTest
#   tests labelled `fuzz`: fuzz_seeds makes the seed corpora from small real outputs, then each
#   fuzz_<target> runs for FISHERKIT_FUZZ_SECONDS on them, the regression inputs and the golden
#   files.
#   Every build with tests: fuzz_<target>_replay (the target without libFuzzer) and the tests
#   fuzz_regressions_<target>, which feed it every file of regressions/<target>/.

# target -> library it reads with, and libFuzzer's -max_len for it.
set(FISHERKIT_FUZZ_TARGETS
    matrix_market fisher_log analysis_inversion analysis_runs agent_checkpoint agent_config)
set(fuzz_lib_matrix_market fisherkit::solvers)
set(fuzz_lib_fisher_log fisherkit::fisher)
set(fuzz_lib_analysis_inversion fisherkit::analysis)
set(fuzz_lib_analysis_runs fisherkit::analysis)
set(fuzz_lib_agent_checkpoint fisherkit::agent)
set(fuzz_lib_agent_config fisherkit::agent)
set(fuzz_max_len_matrix_market 65536)
set(fuzz_max_len_fisher_log 131072)
set(fuzz_max_len_analysis_inversion 65536)
set(fuzz_max_len_analysis_runs 65536)
set(fuzz_max_len_agent_checkpoint 65536)
set(fuzz_max_len_agent_config 8192)
# Further sources (the agent targets' allocation functions, agent_allocation.cpp).
set(fuzz_extra_agent_checkpoint agent_allocation.cpp)
set(fuzz_extra_agent_config agent_allocation.cpp)
# Golden files read in place as further seeds.
set(fuzz_golden_matrix_market ${FISHERKIT_SHARED_DIR}/golden/solvers)
set(fuzz_golden_analysis_runs ${FISHERKIT_SHARED_DIR}/golden/envs)
set(fuzz_golden_analysis_inversion ${FISHERKIT_SHARED_DIR}/golden/envs)

set(FISHERKIT_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz-labelled CTest test fuzzes")

if(FISHERKIT_FUZZ)
  set(fuzz_work ${CMAKE_BINARY_DIR}/fuzz)
  add_executable(fuzz_seed_writer seed_writer.cpp)
  target_link_libraries(fuzz_seed_writer PRIVATE fisherkit::agent)
  add_custom_target(fuzzers)
  add_dependencies(fuzzers fuzz_seed_writer ngdqn bench_inversion)
  add_test(NAME fuzz_seeds COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.sh
                                   ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${fuzz_work}/seeds)
  set_tests_properties(fuzz_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_seeds TIMEOUT 600)
  foreach(t ${FISHERKIT_FUZZ_TARGETS})
    add_executable(fuzz_${t} fuzz_${t}.cpp ${fuzz_extra_${t}})
    target_link_libraries(fuzz_${t} PRIVATE ${fuzz_lib_${t}})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzzers fuzz_${t})
    # An allocation above 256 MiB fails (std::bad_alloc, agent_allocation.cpp) rather than
    # counting against libFuzzer's RSS limit: a reader that sizes a buffer on the word of a
    # corrupt file still crashes the target, as an exception it does not document.
    add_test(NAME fuzz_${t}
             COMMAND ${CMAKE_COMMAND} -E env
                     ASAN_OPTIONS=allocator_may_return_null=1:max_allocation_size_mb=256
                     bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh
                     $<TARGET_FILE:fuzz_${t}> ${FISHERKIT_FUZZ_SECONDS} ${fuzz_work}/${t}
                     -max_len=${fuzz_max_len_${t}} --
                     ${fuzz_work}/seeds/${t} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t}
                     ${fuzz_golden_${t}})
    math(EXPR timeout "${FISHERKIT_FUZZ_SECONDS} + 300")
    set_tests_properties(fuzz_${t} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_seeds
                                              TIMEOUT ${timeout})
  endforeach()
endif()

if(FISHERKIT_BUILD_TESTS)
  foreach(t ${FISHERKIT_FUZZ_TARGETS})
    add_executable(fuzz_${t}_replay fuzz_${t}.cpp replay_main.cpp ${fuzz_extra_${t}})
    target_link_libraries(fuzz_${t}_replay PRIVATE ${fuzz_lib_${t}})
    file(GLOB inputs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t}/*)
    list(FILTER inputs EXCLUDE REGEX "README\\.md$")
    if(inputs)
      add_test(NAME fuzz_regressions_${t}
               COMMAND fuzz_${t}_replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
      set_tests_properties(fuzz_regressions_${t} PROPERTIES TIMEOUT 300)
    endif()
  endforeach()
endif()
