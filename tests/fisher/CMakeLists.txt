# One test executable per file: test_<name>.cpp -> tests/fisher_<name>.
# The log tests also build broken files with HDF5 directly.
find_package(HDF5 REQUIRED COMPONENTS C)
file(GLOB FISHERKIT_FISHER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${FISHERKIT_FISHER_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "^test_" "" stem ${stem})
  fisherkit_add_test(NAME fisher_${stem} SOURCES ${src} LIBS fisherkit::fisher fisherkit::random HDF5::HDF5)
endforeach()
