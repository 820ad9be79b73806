# fisher_solve: solve (A + d I) x = b from Matrix Market files with any fisherkit solver.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(fisher_solve fisher_solve.cpp)
target_link_libraries(fisher_solve PRIVATE fisherkit::solvers fisherkit::cli CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS fisher_solve RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
