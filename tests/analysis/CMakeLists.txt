# One test executable per file: test_<name>.cpp -> tests/analysis_<name>.
file(GLOB FISHERKIT_ANALYSIS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${FISHERKIT_ANALYSIS_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "^test_" "" stem ${stem})
  fisherkit_add_test(NAME analysis_${stem} SOURCES ${src} LIBS fisherkit::analysis)
  target_include_directories(analysis_${stem} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
# The command-line tests run the real executable.
if(TARGET analysis_analyze_command)
  add_dependencies(analysis_analyze_command analyze)
endif()
