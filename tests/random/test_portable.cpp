// The portable mappings pinned: the first draws from std::mt19937_64 seeded 0 and 42. The engine
// is the standard's (its outputs are specified bit for bit); the expected numbers were computed
// from the mappings' definitions alone (an independent implementation of the engine, checked
// against the standard's 10000th output, and IEEE double arithmetic), so they hold with libstdc++,
// libc++ or any other library — which std::uniform_*_distribution's do not.

#include "fisherkit/random/portable.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace fr = fisherkit::random;

TEST(PortableDraws, TheEngineIsTheStandardsMt19937_64) {
  fr::Engine e(5489);
  e.discard(9999);
  EXPECT_EQ(e(), 9981545732273789042ULL);  // [rand.predef]
  fr::Engine zero(0);
  EXPECT_EQ(zero(), 2947667278772165694ULL);
  EXPECT_EQ(zero(), 18301848765998365067ULL);
  EXPECT_EQ(zero(), 729919693006235833ULL);
}

TEST(PortableDraws, UnitIsTheTop53BitsTimesTwoToTheMinus53) {
  fr::Engine e(0);
  EXPECT_EQ(fr::unit(e), 0x1.4741be2e5a0ecp-3);
  EXPECT_EQ(fr::unit(e), 0x1.fbfa74f87c81fp-1);
  EXPECT_EQ(fr::unit(e), 0x1.442642fe065d0p-5);
  fr::Engine f(42);
  EXPECT_EQ(fr::unit(f), 0x1.82a3befaddcbcp-1);
  EXPECT_EQ(fr::unit(f), 0x1.472f1f73724a0p-1);
  EXPECT_EQ(fr::unit(f), 0x1.81192cfe1cbcfp-1);
  // By definition, from the raw draw.
  fr::Engine g(7), h(7);
  for (int i = 0; i < 1000; ++i) {
    const double u = fr::unit(g);
    EXPECT_EQ(u, static_cast<double>(h() >> 11) / 9007199254740992.0);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

TEST(PortableDraws, UniformIsLowPlusSpanTimesUnit) {
  fr::Engine e(0);
  EXPECT_EQ(fr::uniform(e, -0.05, 0.05), -0x1.16b280ba42608p-5);
  EXPECT_EQ(fr::uniform(e, -0.05, 0.05), 0x1.932a54c0c7366p-5);
  EXPECT_EQ(fr::uniform(e, -0.05, 0.05), -0x1.792f5fb365c38p-5);
  fr::Engine f(42);
  EXPECT_EQ(fr::uniform(f, -0.05, 0.05), 0x1.a20bfcbc5f58cp-6);
  EXPECT_EQ(fr::uniform(f, -0.05, 0.05), 0x1.c793fc7c750d0p-7);
  EXPECT_EQ(fr::uniform(f, -0.05, 0.05), 0x1.9d1d5cc6c25ccp-6);
}

TEST(PortableDraws, IntegerIsLowPlusTheFloorOfUnitTimesTheSpan) {
  fr::Engine e(0), f(42), g(0), h(42);
  std::vector<std::int64_t> a, b, c, d;
  for (int i = 0; i < 3; ++i) {
    a.push_back(fr::integer(e, 0, 10));
    b.push_back(fr::integer(f, 0, 10));
    c.push_back(fr::integer(g, -3, 50000));
    d.push_back(fr::integer(h, -3, 50000));
  }
  EXPECT_EQ(a, (std::vector<std::int64_t>{1, 9, 0}));
  EXPECT_EQ(b, (std::vector<std::int64_t>{7, 6, 7}));
  EXPECT_EQ(c, (std::vector<std::int64_t>{7987, 49607, 1975}));
  EXPECT_EQ(d, (std::vector<std::int64_t>{37757, 31950, 37606}));
  // Never the upper end, even for the largest unit draw.
  fr::Engine k(1);
  for (int i = 0; i < 10000; ++i) {
    const std::int64_t x = fr::integer(k, 5, 8);
    EXPECT_GE(x, 5);
    EXPECT_LT(x, 8);
  }
  EXPECT_LT((1.0 - 0x1.0p-53) * 3.0, 3.0);
}

TEST(PortableDraws, BernoulliIsUnitBelowP) {
  fr::Engine e(0), f(0);
  for (double p : {0.0, 0.1597933633704608, 0.15979336337046081, 0.5, 1.0})
    EXPECT_EQ(fr::bernoulli(e, p), fr::unit(f) < p);
  fr::Engine g(0);
  EXPECT_FALSE(fr::bernoulli(g, 0x1.4741be2e5a0ecp-3));  // u < p is strict
  fr::Engine h(0);
  EXPECT_TRUE(fr::bernoulli(h, 0x1.4741be2e5a0edp-3));
}
