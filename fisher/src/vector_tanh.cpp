#include "fisherkit/fisher/vector_tanh.hpp"

#include <sleef.h>

#include <algorithm>
#include <cstddef>

namespace fisherkit::fisher {

namespace {

#define FISHERKIT_STRINGIFY_(x) #x
#define FISHERKIT_STRINGIFY(x) FISHERKIT_STRINGIFY_(x)
#define FISHERKIT_SLEEF_VERSION                                              \
  "SLEEF " FISHERKIT_STRINGIFY(SLEEF_VERSION_MAJOR) "." FISHERKIT_STRINGIFY( \
      SLEEF_VERSION_MINOR) "." FISHERKIT_STRINGIFY(SLEEF_VERSION_PATCHLEVEL)

// Each branch names a variant explicitly: SLEEF's unsuffixed names (Sleef_tanhd4_u10) dispatch
// on the processor at run time, which would let one binary give different bits on two machines.
// SLEEF's avx2 variants also use FMA, hence both macros.
#if defined(__AVX512F__)
constexpr std::size_t kLanes = 8;
using Packet = __m512d;
inline Packet load(const double* p) {
  return _mm512_loadu_pd(p);
}
inline void store(double* p, Packet v) {
  _mm512_storeu_pd(p, v);
}
#define FISHERKIT_SLEEF_TANH Sleef_tanhd8_u10avx512f
#define FISHERKIT_SLEEF_LANES "8 doubles"
#elif defined(__AVX__)
constexpr std::size_t kLanes = 4;
using Packet = __m256d;
inline Packet load(const double* p) {
  return _mm256_loadu_pd(p);
}
inline void store(double* p, Packet v) {
  _mm256_storeu_pd(p, v);
}
#if defined(__AVX2__) && defined(__FMA__)
#define FISHERKIT_SLEEF_TANH Sleef_tanhd4_u10avx2
#else
#define FISHERKIT_SLEEF_TANH Sleef_tanhd4_u10avx
#endif
#define FISHERKIT_SLEEF_LANES "4 doubles"
#elif defined(__SSE2__)
constexpr std::size_t kLanes = 2;
using Packet = __m128d;
inline Packet load(const double* p) {
  return _mm_loadu_pd(p);
}
inline void store(double* p, Packet v) {
  _mm_storeu_pd(p, v);
}
#if defined(__SSE4_1__)
#define FISHERKIT_SLEEF_TANH Sleef_tanhd2_u10sse4
#else
#define FISHERKIT_SLEEF_TANH Sleef_tanhd2_u10sse2
#endif
#define FISHERKIT_SLEEF_LANES "2 doubles"
#else
// No x86 vector unit the header declares functions for: SLEEF's scalar function, the same
// algorithm one element at a time.
constexpr std::size_t kLanes = 1;
using Packet = double;
inline Packet load(const double* p) {
  return *p;
}
inline void store(double* p, Packet v) {
  *p = v;
}
#define FISHERKIT_SLEEF_TANH Sleef_tanh_u10
#define FISHERKIT_SLEEF_LANES "1 double"
#endif

inline Packet tanh_packet(Packet v) {
  return FISHERKIT_SLEEF_TANH(v);
}
constexpr std::string_view kName = FISHERKIT_SLEEF_VERSION
    " " FISHERKIT_STRINGIFY(FISHERKIT_SLEEF_TANH) " (" FISHERKIT_SLEEF_LANES ")";

}  // namespace

void tanh_in_place(std::span<double> x) {
  const std::size_t n = x.size();
  const std::size_t full = n - n % kLanes;
  double* p = x.data();
  for (std::size_t i = 0; i < full; i += kLanes) store(p + i, tanh_packet(load(p + i)));
  if (full == n) return;
  // The tail through a zero-padded vector rather than a scalar loop: SLEEF's scalar and vector
  // variants may round differently, and a batch's last rows would then differ from the same
  // values anywhere else.
  double tail[kLanes] = {};
  std::copy(p + full, p + n, tail);
  store(tail, tanh_packet(load(tail)));
  std::copy(tail, tail + (n - full), p + full);
}

std::string_view tanh_implementation() {
  return kName;
}

int tanh_lanes() {
  return static_cast<int>(kLanes);
}

}  // namespace fisherkit::fisher
