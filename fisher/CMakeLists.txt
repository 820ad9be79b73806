# fisherkit::fisher — MLP Q-networks with JVP/VJP, Fisher operators, and the HDF5 Fisher log.
# FindHDF5 probes its C wrapper with a C compiler, so C must be enabled (the project is CXX).
enable_language(C)
find_package(HDF5 REQUIRED COMPONENTS C)
# SLEEF's vectorised tanh for the hidden layers (src/vector_tanh.cpp: Eigen 3.4 evaluates double
# tanh one element at a time through libm).
find_package(Sleef 3 REQUIRED)

file(GLOB FISHERKIT_FISHER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fisherkit_fisher STATIC ${FISHERKIT_FISHER_SOURCES})
add_library(fisherkit::fisher ALIAS fisherkit_fisher)
set_target_properties(fisherkit_fisher PROPERTIES EXPORT_NAME fisher POSITION_INDEPENDENT_CODE ON)
target_include_directories(fisherkit_fisher PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fisherkit_fisher PUBLIC cxx_std_20)
target_link_libraries(fisherkit_fisher PUBLIC fisherkit::solvers PRIVATE HDF5::HDF5 fisherkit::random
                                                                    Sleef::sleef)

install(TARGETS fisherkit_fisher EXPORT fisherkitTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
