find_package(CLI11 REQUIRED)
add_executable(analyze analyze.cpp)
target_link_libraries(analyze PRIVATE fisherkit::analysis fisherkit::cli CLI11::CLI11)
install(TARGETS analyze RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
