cmake_minimum_required(VERSION 3.25)
project(fisherkit VERSION 0.1.0 LANGUAGES CXX)

# Release unless told otherwise: the benchmarks and the study are meaningless in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(FISHERKIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FISHERKIT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FISHERKIT_BUILD_BENCHMARKS "Build the Google Benchmark suites" ON)
option(FISHERKIT_FUZZ "Build the libFuzzer targets of fuzz/ (clang; ASan and UBSan everywhere)" OFF)
# OFF here, so that a package built from this tree runs on any x86-64 unless its builder asks for
# more; scripts/build.sh (the Quick start, CI) turns it ON, because the study's runs and
# benchmarks are made on the machine that builds them.
option(FISHERKIT_NATIVE "Compile for the building machine's processor (-march=native)" OFF)
set(FISHERKIT_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "The shared/ folder with the golden reference data (tests read it in place)")

# Directory-scoped so they apply to our code only, never to what the installed package exports.
add_compile_options(-Wall -Wextra -Wpedantic)
if(FISHERKIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FISHERKIT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FISHERKIT_FUZZ needs clang (e.g. CXX=clang++-14 CC=clang-14)")
  endif()
  # Every library is instrumented for coverage; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every translation unit of the tree must target the same instruction set: Eigen's aligned
# loads assume its allocation alignment (16 bytes with SSE2, 64 with AVX-512), so code of two
# ISAs passing Eigen objects between them can fault. The same flag is exported to the installed
# package's users for that reason (fisherkit::solvers' interface, solvers/CMakeLists.txt).
set(FISHERKIT_ARCH_FLAGS "")
if(FISHERKIT_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native FISHERKIT_COMPILER_HAS_MARCH_NATIVE)
  if(FISHERKIT_COMPILER_HAS_MARCH_NATIVE)
    set(FISHERKIT_ARCH_FLAGS -march=native)
    # GCC before 12.3 warns about its own AVX-512 headers (GCC bug 105593: the self-initialised
    # "undefined" operand of the _mm512 intrinsics, inlined through Eigen's reductions), hundreds
    # of times a file. Only such a build loses the warning, and only here in the tree.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 12.3)
      include(CheckCXXSourceCompiles)
      set(CMAKE_REQUIRED_FLAGS -march=native)
      check_cxx_source_compiles("#ifndef __AVX512F__\n#error no AVX-512\n#endif\nint main() {}"
                                FISHERKIT_NATIVE_HAS_AVX512)
      unset(CMAKE_REQUIRED_FLAGS)
      if(FISHERKIT_NATIVE_HAS_AVX512)
        add_compile_options(-Wno-maybe-uninitialized)
      endif()
    endif()
  else()
    message(WARNING "FISHERKIT_NATIVE: ${CMAKE_CXX_COMPILER_ID} does not take -march=native; "
                    "building for the compiler's default target")
  endif()
endif()
add_compile_options(${FISHERKIT_ARCH_FLAGS})

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CHOLMOD REQUIRED)

# Dependencies flow one way: solvers <- fisher <- agent (with envs) <- bench, analysis <- sweep;
# random (the portable draws, header-only) <- fisher, envs; cli (the tools' option checks,
# header-only) <- the command-line tools only.
foreach(dir cli solvers random fisher envs agent bench analysis sweep)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(FISHERKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The fuzz targets (FISHERKIT_FUZZ) and, in every build with tests, the replay of their
# regression inputs.
if(FISHERKIT_FUZZ OR FISHERKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(fuzz)
endif()

# The installed CMake package: find_package(fisherkit) gives fisherkit::solvers.
install(EXPORT fisherkitTargets NAMESPACE fisherkit::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fisherkit)
configure_package_config_file(cmake/fisherkitConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/fisherkitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fisherkit)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/fisherkitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fisherkitConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/fisherkitConfigVersion.cmake
              cmake/FindCHOLMOD.cmake
              cmake/FindSleef.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fisherkit)
