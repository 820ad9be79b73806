# GoogleTest suites, mirroring the source layout. Each TEST becomes one CTest test.
find_package(GTest REQUIRED)
include(GoogleTest)

# fisherkit_add_test(NAME <target> SOURCES <files...> LIBS <targets...>)
function(fisherkit_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gmock GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_compile_definitions(${T_NAME} PRIVATE
    FISHERKIT_SHARED_DIR="${FISHERKIT_SHARED_DIR}"
    FISHERKIT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
    FISHERKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES TIMEOUT 300)
endfunction()

foreach(dir cli solvers random fisher envs agent bench analysis sweep)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The README's embedding example, built as an outside project against `cmake --install`.
add_test(NAME readme_embedding_example
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-embedding.sh ${CMAKE_BINARY_DIR})
set_tests_properties(readme_embedding_example PROPERTIES TIMEOUT 600)
