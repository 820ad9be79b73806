# fisherkit::cli — the command-line tools' shared CLI11 checks, header-only. Only the tools link
# it (privately); no library below includes it, and it is not installed.
find_package(CLI11 REQUIRED)
add_library(fisherkit_cli INTERFACE)
add_library(fisherkit::cli ALIAS fisherkit_cli)
target_include_directories(fisherkit_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(fisherkit_cli INTERFACE cxx_std_20)
target_link_libraries(fisherkit_cli INTERFACE CLI11::CLI11)
