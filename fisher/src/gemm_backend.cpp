#include "fisherkit/fisher/gemm_backend.hpp"

#include "fisherkit/solvers/blas.hpp"

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace fisherkit::fisher {

namespace {

std::atomic<GemmBackend> chosen{GemmBackend::automatic};

GemmBackend resolve_automatic() {
  if (const char* env = std::getenv("FISHERKIT_GEMM"); env != nullptr && *env != '\0') {
    const std::string_view v(env);
    if (v == "eigen") return GemmBackend::eigen;
    if (v == "blas") return GemmBackend::blas;
    if (v != "automatic")
      throw std::invalid_argument("FISHERKIT_GEMM=" + std::string(v) +
                                  ": expected eigen, blas or automatic");
  }
#if defined(__AVX512F__)
  return solvers::blas_core_is_avx512() ? GemmBackend::blas : GemmBackend::eigen;
#else
  return GemmBackend::blas;
#endif
}

}  // namespace

void set_gemm_backend(GemmBackend backend) {
  chosen = backend;
}

GemmBackend gemm_backend() {
  const GemmBackend b = chosen.load(std::memory_order_relaxed);
  if (b != GemmBackend::automatic) return b;
  static const GemmBackend automatic = resolve_automatic();  // the BLAS's core is fixed at load
  return automatic;
}

std::string_view to_string(GemmBackend backend) {
  switch (backend) {
    case GemmBackend::automatic: return "automatic";
    case GemmBackend::eigen: return "eigen";
    case GemmBackend::blas: return "blas";
  }
  return "unknown";
}

}  // namespace fisherkit::fisher
