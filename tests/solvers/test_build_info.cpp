// build_info: the native flag follows the configuration, and the ISA level and features are the
// ones this tree was compiled for (tests and libraries share one set of flags).

#include "fisherkit/solvers/build_info.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>

namespace fisherkit::solvers {
namespace {

using ::testing::HasSubstr;

std::set<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::set<std::string> out;
  for (std::string w; in >> w;) out.insert(w);
  return out;
}

TEST(BuildInfo, NativeIsWhatTheConfigurationAskedFor) {
  EXPECT_EQ(build_info().native, FISHERKIT_TEST_EXPECT_NATIVE == 1);
}

TEST(BuildInfo, FeaturesAreTheCompilersForThisTree) {
  const std::set<std::string> f = words(build_info().features);
  const auto has = [&f](const char* name) { return f.count(name) == 1; };
#ifdef __AVX512F__
  EXPECT_TRUE(has("avx512f"));
#else
  EXPECT_FALSE(has("avx512f"));
#endif
#ifdef __AVX2__
  EXPECT_TRUE(has("avx2"));
#else
  EXPECT_FALSE(has("avx2"));
#endif
#ifdef __FMA__
  EXPECT_TRUE(has("fma"));
#else
  EXPECT_FALSE(has("fma"));
#endif
#ifdef __SSE2__
  EXPECT_TRUE(has("sse2"));
#endif
}

TEST(BuildInfo, TheLevelAgreesWithTheFeatures) {
  const BuildInfo b = build_info();
  const std::set<std::string> f = words(b.features);
  const auto has_all = [&f](std::initializer_list<const char*> names) {
    for (const char* n : names)
      if (f.count(n) == 0) return false;
    return true;
  };
  const bool v2 = has_all({"sse2", "sse3", "ssse3", "sse4.1", "sse4.2", "popcnt"});
  const bool v3 = v2 && has_all({"avx", "avx2", "bmi", "bmi2", "f16c", "fma", "lzcnt", "movbe"});
  const bool v4 = v3 && has_all({"avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"});
#ifdef __x86_64__
  EXPECT_EQ(b.isa, v4   ? "x86-64-v4"
                   : v3 ? "x86-64-v3"
                   : v2 ? "x86-64-v2"
                        : "x86-64-v1")
      << b.features;
#else
  EXPECT_FALSE(v2);
  EXPECT_FALSE(b.isa.empty());
#endif
}

TEST(BuildInfo, OneLineNamesBoth) {
  const BuildInfo b = build_info();
  const std::string line = to_string(b);
  EXPECT_THAT(line, HasSubstr(b.native ? "native" : "portable"));
  EXPECT_THAT(line, HasSubstr(b.isa));
  EXPECT_THAT(line, HasSubstr(b.features));
}

}  // namespace
}  // namespace fisherkit::solvers
