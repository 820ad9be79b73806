# One test executable per file: test_<name>.cpp -> tests/envs_<name>.
file(GLOB FISHERKIT_SOLVERS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${FISHERKIT_SOLVERS_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "^test_" "" stem ${stem})
  fisherkit_add_test(NAME envs_${stem} SOURCES ${src} LIBS fisherkit::envs)
endforeach()

# test_env_rollout runs the built command line tool.
if(TARGET envs_env_rollout AND TARGET env_rollout)
  add_dependencies(envs_env_rollout env_rollout)
endif()
if(TARGET envs_env_rollout_lunar AND TARGET env_rollout)
  add_dependencies(envs_env_rollout_lunar env_rollout)
endif()
