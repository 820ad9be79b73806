# fisherkit::agent — NGDQN and the DQN baselines: replay, exploration, the natural-gradient and
# Adam steps, damping adaptation, presets, checkpoints, the Fisher log hook, and the ngdqn command.
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)

file(GLOB FISHERKIT_AGENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fisherkit_agent STATIC ${FISHERKIT_AGENT_SOURCES})
add_library(fisherkit::agent ALIAS fisherkit_agent)
set_target_properties(fisherkit_agent PROPERTIES EXPORT_NAME agent POSITION_INDEPENDENT_CODE ON)
target_include_directories(fisherkit_agent PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(fisherkit_agent PUBLIC cxx_std_20)
target_link_libraries(fisherkit_agent PUBLIC fisherkit::fisher fisherkit::solvers fisherkit::envs
                                             nlohmann_json::nlohmann_json
                                      PRIVATE fisherkit::random)

add_executable(ngdqn ${CMAKE_CURRENT_SOURCE_DIR}/tools/ngdqn.cpp)
target_link_libraries(ngdqn PRIVATE fisherkit::agent fisherkit::cli CLI11::CLI11)
