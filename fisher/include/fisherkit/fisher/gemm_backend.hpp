#pragma once
// Which matrix-multiply kernel runs the network passes (forward, JVP, VJP, the per-output
// backpropagation and the layer-wise Gram): Eigen's, compiled for this build's vectors, or the
// BLAS's (OpenBLAS, which picks its kernel for the processor at run time).
//
// automatic, the default, takes the BLAS unless this build has AVX-512 and the BLAS's kernel does
// not. On this project's machine (AMD EPYC with 512-bit vector units) Debian's OpenBLAS 0.3.21
// picks its AVX-512 Cooperlake kernel and runs dgemm at p = 450 at about 85 GFlop/s, against
// about 50 for Eigen 3.4's AVX-512 kernel; with OPENBLAS_CORETYPE=Haswell in the environment (as
// this workplace sets it) OpenBLAS runs its AVX2 kernel at about 51, below Eigen's, and automatic
// keeps Eigen. FISHERKIT_GEMM=eigen|blas in the environment overrides automatic (for comparing
// the two; any other value is refused). The two kernels add in different orders, so the choice
// changes the last bits of every pass: run.json's "build" records it.

#include <string_view>

namespace fisherkit::fisher {

enum class GemmBackend { automatic, eigen, blas };

/// For every later pass, process-wide.
void set_gemm_backend(GemmBackend backend);

/// The kernel the passes use now: eigen or blas (automatic resolved as above, once).
/// std::invalid_argument for a FISHERKIT_GEMM it does not know.
GemmBackend gemm_backend();

std::string_view to_string(GemmBackend backend);

}  // namespace fisherkit::fisher
