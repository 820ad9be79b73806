# One test executable per file: test_<name>.cpp -> tests/solvers_<name>.
file(GLOB FISHERKIT_SOLVERS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${FISHERKIT_SOLVERS_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "^test_" "" stem ${stem})
  fisherkit_add_test(NAME solvers_${stem} SOURCES ${src} LIBS fisherkit::solvers)
endforeach()

# test_build_info checks the native flag against the configuration.
if(TARGET solvers_build_info)
  if(FISHERKIT_ARCH_FLAGS)
    target_compile_definitions(solvers_build_info PRIVATE FISHERKIT_TEST_EXPECT_NATIVE=1)
  else()
    target_compile_definitions(solvers_build_info PRIVATE FISHERKIT_TEST_EXPECT_NATIVE=0)
  endif()
endif()
