#pragma once
// The instruction set this build of fisherkit was compiled for, for run.json and benchmark
// contexts: a native build and a portable one give different floating-point results (FMA,
// vector widths), so a number is only reproducible together with the build that made it.

#include <string>

namespace fisherkit::solvers {

struct BuildInfo {
  bool native = false;   ///< compiled with -march=native (the CMake option FISHERKIT_NATIVE)
  std::string isa;       ///< the x86-64 psABI level targeted, "x86-64-v1" to "x86-64-v4", or the
                         ///< architecture's name elsewhere ("aarch64", "unknown")
  std::string features;  ///< the vector and arithmetic extensions enabled, widest first, e.g.
                         ///< "avx512f avx512dq avx512cd avx512bw avx512vl avx2 avx fma ... sse2"
};

/// Read from the macros the compiler predefined for the solvers library's own sources, so it
/// describes the code that runs, not the flags of whoever calls it.
BuildInfo build_info();

/// One line: "native, x86-64-v4: avx512f ... sse2" or "portable, x86-64-v1: sse2".
std::string to_string(const BuildInfo& info);

}  // namespace fisherkit::solvers
