# fisherkit::sweep — grids and seed trials of `ngdqn train` runs from a JSON spec, run N at a time on
# this machine or as a Slurm job array, with their status and their aggregation by `analyze runs`.
# Sits on top: uses fisherkit::agent (to validate every run's configuration before anything is
# written) and fisherkit::analysis (to aggregate); nothing below includes it.
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)

file(GLOB FISHERKIT_SWEEP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fisherkit_sweep STATIC ${FISHERKIT_SWEEP_SOURCES})
add_library(fisherkit::sweep ALIAS fisherkit_sweep)
set_target_properties(fisherkit_sweep PROPERTIES EXPORT_NAME sweep POSITION_INDEPENDENT_CODE ON)
target_include_directories(fisherkit_sweep PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(fisherkit_sweep PUBLIC cxx_std_20)
target_link_libraries(fisherkit_sweep PUBLIC fisherkit::agent fisherkit::analysis
                                             nlohmann_json::nlohmann_json)

# The runs are `ngdqn train` processes and the Slurm aggregation runs `analyze`: both are found
# beside the sweep executable, so building sweep builds them.
add_executable(sweep ${CMAKE_CURRENT_SOURCE_DIR}/tools/sweep.cpp)
target_link_libraries(sweep PRIVATE fisherkit::sweep fisherkit::cli CLI11::CLI11)
add_dependencies(sweep ngdqn analyze)
