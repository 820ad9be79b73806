# fisherkit::envs — CartPole, Acrobot and LunarLander (Box2D 2.4), faithful to Gym.
find_package(box2d REQUIRED)
file(GLOB FISHERKIT_ENVS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fisherkit_envs STATIC ${FISHERKIT_ENVS_SOURCES})
add_library(fisherkit::envs ALIAS fisherkit_envs)
set_target_properties(fisherkit_envs PROPERTIES EXPORT_NAME envs POSITION_INDEPENDENT_CODE ON)
target_include_directories(fisherkit_envs PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(fisherkit_envs PUBLIC cxx_std_20)
# Bit-for-bit agreement with Gym's float64 dynamics: no FMA contraction. GCC contracts a * b + c
# into one FMA by default in C++ whenever the target has FMA, so a native build (FISHERKIT_NATIVE)
# would otherwise round differently from numpy. The flag covers only what the compiler contracts:
# the sources here use no Eigen (whose packet code calls FMA intrinsics under -mfma whatever this
# says) and no explicit std::fma, and their libm calls are glibc's own, chosen by the processor
# at run time the same way in either build. This keeps envs the same bit for bit native or not.
target_compile_options(fisherkit_envs PRIVATE -ffp-contract=off)
target_link_libraries(fisherkit_envs PRIVATE box2d::box2d fisherkit::random)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
