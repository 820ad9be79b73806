#include "fisherkit/solvers/build_info.hpp"

namespace fisherkit::solvers {

namespace {

std::string enabled_features() {
  std::string s;
  [[maybe_unused]] auto add = [&s](const char* name) {
    if (!s.empty()) s += ' ';
    s += name;
  };
#ifdef __AVX512F__
  add("avx512f");
#endif
#ifdef __AVX512DQ__
  add("avx512dq");
#endif
#ifdef __AVX512CD__
  add("avx512cd");
#endif
#ifdef __AVX512BW__
  add("avx512bw");
#endif
#ifdef __AVX512VL__
  add("avx512vl");
#endif
#ifdef __AVX2__
  add("avx2");
#endif
#ifdef __AVX__
  add("avx");
#endif
#ifdef __FMA__
  add("fma");
#endif
#ifdef __F16C__
  add("f16c");
#endif
#ifdef __BMI2__
  add("bmi2");
#endif
#ifdef __BMI__
  add("bmi");
#endif
#ifdef __LZCNT__
  add("lzcnt");
#endif
#ifdef __MOVBE__
  add("movbe");
#endif
#ifdef __POPCNT__
  add("popcnt");
#endif
#ifdef __SSE4_2__
  add("sse4.2");
#endif
#ifdef __SSE4_1__
  add("sse4.1");
#endif
#ifdef __SSSE3__
  add("ssse3");
#endif
#ifdef __SSE3__
  add("sse3");
#endif
#ifdef __SSE2__
  add("sse2");
#endif
#ifdef __ARM_FEATURE_SVE
  add("sve");
#endif
#ifdef __ARM_NEON
  add("neon");
#endif
#ifdef __ARM_FEATURE_FMA
  add("fma");
#endif
  return s;
}

// The psABI levels by the extensions each adds that the features list names (CMPXCHG16B,
// LAHF-SAHF and XSAVE are taken as given with the rest of their level).
std::string isa_level() {
#if defined(__x86_64__)
#if defined(__SSE3__) && defined(__SSSE3__) && defined(__SSE4_1__) && defined(__SSE4_2__) && \
    defined(__POPCNT__)
#if defined(__AVX__) && defined(__AVX2__) && defined(__BMI__) && defined(__BMI2__) && \
    defined(__F16C__) && defined(__FMA__) && defined(__LZCNT__) && defined(__MOVBE__)
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512CD__) && \
    defined(__AVX512DQ__) && defined(__AVX512VL__)
  return "x86-64-v4";
#else
  return "x86-64-v3";
#endif
#else
  return "x86-64-v2";
#endif
#else
  return "x86-64-v1";
#endif
#elif defined(__aarch64__)
  return "aarch64";
#else
  return "unknown";
#endif
}

}  // namespace

BuildInfo build_info() {
  BuildInfo info;
#ifdef FISHERKIT_BUILT_NATIVE
  info.native = true;
#endif
  info.isa = isa_level();
  info.features = enabled_features();
  return info;
}

std::string to_string(const BuildInfo& info) {
  return std::string(info.native ? "native" : "portable") + ", " + info.isa +
         (info.features.empty() ? std::string() : ": " + info.features);
}

}  // namespace fisherkit::solvers
