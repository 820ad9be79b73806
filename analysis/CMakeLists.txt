# fisherkit::analysis — summaries and gnuplot figures from the files runs wrote (CSV, JSON).
# It reads outputs, never internals; of the other libraries it uses only the solvers' method
# registry (the names and order of the methods it tabulates).
find_package(nlohmann_json 3.11 REQUIRED)
file(GLOB FISHERKIT_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fisherkit_analysis STATIC ${FISHERKIT_ANALYSIS_SOURCES})
add_library(fisherkit::analysis ALIAS fisherkit_analysis)
set_target_properties(fisherkit_analysis PROPERTIES EXPORT_NAME analysis POSITION_INDEPENDENT_CODE ON)
target_include_directories(fisherkit_analysis PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(fisherkit_analysis PUBLIC cxx_std_20)
target_link_libraries(fisherkit_analysis PUBLIC nlohmann_json::nlohmann_json PRIVATE fisherkit::solvers)

add_subdirectory(tools)
