# fisherkit::bench — the inversion study (every solver on the same Fisher system at each update,
# against an exact reference) and its files; bench_inversion drives it from live training or a log.
# FindHDF5 probes with a C compiler; the top-level project enables only CXX.
enable_language(C)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)

# The git revision is regenerated at every build, not frozen at configure time.
set(FISHERKIT_BENCH_GIT_REVISION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/git_revision.cpp)
add_custom_target(fisherkit_bench_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${FISHERKIT_BENCH_GIT_REVISION_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/git_revision.cmake
  BYPRODUCTS ${FISHERKIT_BENCH_GIT_REVISION_CPP}
  COMMENT "Recording the git revision for run.json"
  VERBATIM)

file(GLOB FISHERKIT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fisherkit_bench STATIC ${FISHERKIT_BENCH_SOURCES} ${FISHERKIT_BENCH_GIT_REVISION_CPP})
add_library(fisherkit::bench ALIAS fisherkit_bench)
add_dependencies(fisherkit_bench fisherkit_bench_git_revision)
set_target_properties(fisherkit_bench PROPERTIES EXPORT_NAME bench POSITION_INDEPENDENT_CODE ON)
target_include_directories(fisherkit_bench PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(fisherkit_bench PUBLIC cxx_std_20)
target_link_libraries(fisherkit_bench
  PUBLIC fisherkit::fisher fisherkit::solvers nlohmann_json::nlohmann_json
  PRIVATE HDF5::HDF5)

# The study's command line drives the agent and ends with the analysis library's summary.
# (analysis is added after bench by the top-level CMakeLists, so test for its folder, not target.)
if(EXISTS ${PROJECT_SOURCE_DIR}/agent/CMakeLists.txt AND EXISTS ${PROJECT_SOURCE_DIR}/analysis/CMakeLists.txt)
  add_executable(bench_inversion ${CMAKE_CURRENT_SOURCE_DIR}/tools/bench_inversion.cpp)
  target_link_libraries(bench_inversion PRIVATE fisherkit::bench fisherkit::agent
                        fisherkit::analysis fisherkit::cli CLI11::CLI11)
endif()
