# fisherkit::solvers — header-first Krylov, dense, CHOLMOD and low-rank solvers.
# Only Eigen, SuiteSparse CHOLMOD and BLAS/LAPACK below this line.

# The dense methods' products and factorisations (dsyrk, dgemm, dpotrf, dgetrf/dgetri, dsyevd) run
# on OpenBLAS, the BLAS/LAPACK CHOLMOD already runs on; asked for by name because blas.cpp sets
# its thread count (openblas_set_num_threads).
set(BLA_VENDOR OpenBLAS)
find_package(LAPACK REQUIRED)
file(GLOB FISHERKIT_SOLVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/methods/*.cpp)
add_library(fisherkit_solvers STATIC ${FISHERKIT_SOLVERS_SOURCES})
add_library(fisherkit::solvers ALIAS fisherkit_solvers)
set_target_properties(fisherkit_solvers PROPERTIES EXPORT_NAME solvers POSITION_INDEPENDENT_CODE ON)
target_include_directories(fisherkit_solvers PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fisherkit_solvers PUBLIC cxx_std_20)
target_link_libraries(fisherkit_solvers PUBLIC Eigen3::Eigen CHOLMOD::CHOLMOD LAPACK::LAPACK)
# The tree compiles with FISHERKIT_ARCH_FLAGS already (top-level CMakeLists.txt); a program built
# against the installed package gets them too, so its Eigen objects and ours agree on alignment.
target_compile_options(fisherkit_solvers INTERFACE $<INSTALL_INTERFACE:${FISHERKIT_ARCH_FLAGS}>)
# build_info() reports whether -march=native was given; the ISA it reads from the compiler.
if(FISHERKIT_ARCH_FLAGS)
  set_property(SOURCE src/build_info.cpp APPEND PROPERTY COMPILE_DEFINITIONS FISHERKIT_BUILT_NATIVE)
endif()

install(TARGETS fisherkit_solvers EXPORT fisherkitTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
