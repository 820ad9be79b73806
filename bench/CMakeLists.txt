# Google Benchmark suites: bench/<area>/*.cpp -> bench_<area> (bench_solvers, bench_fisher,
# bench_envs; each area has its own main.cpp), plus the fisherkit::bench library and bench_inversion (bench/library.cmake).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/library.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/library.cmake)
endif()

if(FISHERKIT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  foreach(area solvers fisher envs)
    file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
    if(srcs AND TARGET fisherkit::${area})
      add_executable(bench_${area} ${srcs})
      target_link_libraries(bench_${area} PRIVATE fisherkit::${area} benchmark::benchmark)  # each suite has its own main.cpp (custom context)
    endif()
  endforeach()
  # Every suite's JSON context names the build's instruction set (solvers' build_info).
  if(TARGET bench_envs)
    target_link_libraries(bench_envs PRIVATE fisherkit::solvers)
  endif()
  # bench_solvers --fisher-log: every solver on logged operators, timed as the study times them.
  if(TARGET bench_solvers AND TARGET fisherkit_bench)
    target_link_libraries(bench_solvers PRIVATE fisherkit::bench fisherkit::fisher)
  endif()
endif()
