# fisherkit::random — portable draws from std::mt19937_64 (the same numbers with every standard
# library), header-only. envs and fisher link it; solvers does not.
add_library(fisherkit_random INTERFACE)
add_library(fisherkit::random ALIAS fisherkit_random)
set_target_properties(fisherkit_random PROPERTIES EXPORT_NAME random)
target_include_directories(fisherkit_random INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fisherkit_random INTERFACE cxx_std_20)

install(TARGETS fisherkit_random EXPORT fisherkitTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
