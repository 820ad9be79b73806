# fisherkit::envs — CartPole, Acrobot and LunarLander (Box2D 2.4), faithful to Gym.
find_package(box2d REQUIRED)
file(GLOB FISHERKIT_ENVS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fisherkit_envs STATIC ${FISHERKIT_ENVS_SOURCES})
add_library(fisherkit::envs ALIAS fisherkit_envs)
set_target_properties(fisherkit_envs PROPERTIES EXPORT_NAME envs POSITION_INDEPENDENT_CODE ON)
target_include_directories(fisherkit_envs PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(fisherkit_envs PUBLIC cxx_std_20)
# Bit-for-bit agreement with Gym's float64 dynamics: no FMA contraction.
target_compile_options(fisherkit_envs PRIVATE -ffp-contract=off)
target_link_libraries(fisherkit_envs PRIVATE box2d::box2d fisherkit::random)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
