#pragma once
// Portable draws from std::mt19937_64: the same numbers with every standard library.
//
// The standard specifies its engines bit for bit but not its distributions:
// std::uniform_real_distribution and std::uniform_int_distribution turn one engine state into
// different numbers with libstdc++ and libc++. Every draw of a fisherkit run — the environments'
// resets and LunarLander's terrain and dispersion, the network's initialisation, ε-greedy, replay
// sampling — goes through these mappings instead, so a seed means the same run with any library.
// They are numpy's constructions (random(), uniform(low, high), integers(low, high)), one engine
// call per draw; the numbers are not numpy's (the engine is not its PCG64). Normal draws use
// Marsaglia's polar method (two engine calls per attempt, two draws per accepted pair).
//
// Header-only, with no dependency beyond the standard library: envs and fisher (and, through
// fisher, agent) include it; solvers does not.

#include <cmath>
#include <cstdint>
#include <random>

namespace fisherkit::random {

using Engine = std::mt19937_64;

/// u ∈ [0, 1) on the grid k·2⁻⁵³: the top 53 bits of one draw, times 2⁻⁵³ (exact).
inline double unit(Engine& e) {
  return static_cast<double>(e() >> 11) * 0x1.0p-53;
}

/// low + (high − low)·u from one draw: uniform on [low, high) (high itself only by rounding).
inline double uniform(Engine& e, double low, double high) {
  // The product is stored before the sum so that a build which contracts a·b + c into one FMA
  // (GCC does under -march=native unless -ffp-contract=off) cannot fuse them: the draw is the
  // definition's two roundings in every build, native or portable.
  const volatile double scaled = (high - low) * unit(e);
  return low + scaled;
}

/// low + ⌊u·(high − low)⌋ from one draw: an integer in [low, high), for high − low in [1, 2⁵³];
/// exactly uniform when high − low is a power of two, within (high − low)·2⁻⁵³ of it otherwise.
inline std::int64_t integer(Engine& e, std::int64_t low, std::int64_t high) {
  return low + static_cast<std::int64_t>(std::floor(unit(e) * static_cast<double>(high - low)));
}

/// True with probability p (u < p): ε-greedy's coin.
inline bool bernoulli(Engine& e, double p) {
  return unit(e) < p;
}

/// Standard normal draws by Marsaglia's polar method on unit(): the pair (u, v) uniform on the
/// square is accepted inside the unit disc, and gives u·√(−2 ln s / s) now and v·√(−2 ln s / s) at
/// the next call. The same construction, draw for draw, as the λmax estimators' start vectors
/// (solvers' detail::PortableNormal, which keeps its own copy because solvers depends on nothing
/// of ours; tests/fisher pins the two together).
class Normal {
 public:
  explicit Normal(Engine& engine) : engine_(&engine) {}

  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0, v = 0, s = 0;
    do {
      u = 2 * unit(*engine_) - 1;
      v = 2 * unit(*engine_) - 1;
      // Both squares are stored before the sum, so that no build contracts them into an FMA
      // and the draws are the same native or portable.
      const volatile double uu = u * u, vv = v * v;
      s = uu + vv;
    } while (s >= 1 || s == 0);
    const double scale = std::sqrt(-2 * std::log(s) / s);
    spare_ = v * scale;
    has_spare_ = true;
    return u * scale;
  }

 private:
  Engine* engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace fisherkit::random
