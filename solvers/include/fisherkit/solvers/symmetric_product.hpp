#pragma once
// y = A x for a symmetric A stored column-major, reading its lower triangle only: the product
// under every Krylov solve on an explicit matrix (MatrixSystem, fisher_solve, bench_solvers
// --system).
//
// Why not dsymv alone: Debian 12's OpenBLAS 0.3.21 runs its Haswell (AVX2) dsymv on this
// project's AVX-512 machine, and on a 450 × 450 Fisher matrix — the golden c02 system, whose
// whole MINRES-QLP and CG solve time is this product — the kernel here, built with AVX-512,
// takes 12 µs against dsymv's 16 µs (bench_solvers BM_DenseSymmetricProduct; at p = 4,803
// the product streams from memory and dsymv is the faster, so it runs above order 1024). Builds
// without AVX-512 call dsymv.

#include "fisherkit/solvers/blas.hpp"

#include <string_view>

namespace fisherkit::solvers {

/// y = A x, A symmetric, of which only the lower triangle (diagonal included) is read; y is
/// overwritten (its prior contents are never read) and must not alias x or A. Throws
/// std::invalid_argument on mismatched shapes.
void symmetric_product_lower(blas::ConstMatrixView a, ConstVectorRef x, VectorRef y);

/// Which kernels symmetric_product_lower runs in this build, for benchmark labels and reports.
std::string_view symmetric_product_kernel();

}  // namespace fisherkit::solvers
