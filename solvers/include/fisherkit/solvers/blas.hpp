#pragma once
// The BLAS and LAPACK under the dense methods (OpenBLAS, the library CHOLMOD already runs on):
// its thread count, its version, and the few kernels the methods call on Eigen's column-major
// matrices. Eigen's own factorisations and eigensolvers run an exact step's work 2.5× (dsyevd) to
// over 10× (JᵀJ by dsyrk, against a build without -march) slower at p = 450, so those run here;
// blas_core() says which kernel family OpenBLAS picked (OPENBLAS_CORETYPE can pin it), which the
// fisher library's network passes follow (fisher/gemm_backend.hpp).
//
// Threads. OpenBLAS starts one thread per core and its idle threads spin between calls; at the
// sizes of a Q-network's Fisher matrix that costs more than it gains on a shared machine, and a
// threaded reduction need not add in the same order run to run. fisherkit therefore runs BLAS on
// one thread unless told otherwise: set_blas_threads(n) (the tools' --threads), or
// OPENBLAS_NUM_THREADS in the environment, which is left as the user set it. The default is
// applied just before the first kernel or CHOLMOD call, not at load time, so a program that calls
// set_blas_threads first keeps its choice.

#include "fisherkit/solvers/field_table.hpp"
#include "fisherkit/solvers/linear_operator.hpp"

#include <string>
#include <string_view>
#include <tuple>
#include <vector>

namespace fisherkit::solvers {

/// The BLAS thread count as a setting (the --threads option of the tools reads its range and doc).
struct BlasSettings {
  static constexpr Interval threads_range = at_least(1);
  static constexpr std::string_view threads_doc =
      "threads of the BLAS and LAPACK under the dense methods and CHOLMOD (OpenBLAS; 1 by default, "
      "or OPENBLAS_NUM_THREADS when set; one thread gives the same numbers run to run)";

  int threads = 1;

  static constexpr auto fields() {
    return std::tuple{field("threads", &BlasSettings::threads, threads_range, threads_doc)};
  }
};

/// Sets the BLAS thread count for every later call. Throws std::invalid_argument when threads is
/// out of BlasSettings::threads_range; OpenBLAS caps it at the maximum it was built for (64 for
/// Debian's), and blas_threads() reports what it kept.
void set_blas_threads(int threads);

/// The thread count of the next BLAS call (the default applied first if nothing set it yet).
int blas_threads();

/// OpenBLAS's configuration, with the kernel it chose for this CPU: "OpenBLAS 0.3.21 NO_LAPACKE
/// DYNAMIC_ARCH NO_AFFINITY Haswell MAX_THREADS=64".
std::string blas_version();

/// The kernel family OpenBLAS chose for this processor (its core name: "Haswell", "SkylakeX",
/// "Cooperlake", "SapphireRapids", …; OPENBLAS_CORETYPE in the environment overrides its choice).
std::string blas_core();

/// Whether that kernel family computes on 512-bit vectors (the AVX-512 cores), i.e. whether the
/// BLAS's GEMM is at least as wide as an AVX-512 build's own.
bool blas_core_is_avx512();

namespace detail {
/// Applies the default thread count once, unless set_blas_threads ran first. Every kernel below
/// calls it; so does CHOLMOD's wrapper before it factorises.
void ensure_blas_defaults();
}  // namespace detail

/// The kernels. Views are column-major blocks with an outer stride (a whole Matrix binds to them);
/// sizes are checked and a mismatch throws std::invalid_argument.
namespace blas {

using MatrixView = Eigen::Ref<Matrix, 0, Eigen::OuterStride<>>;
using ConstMatrixView = Eigen::Ref<const Matrix, 0, Eigen::OuterStride<>>;

enum class Op { none, transpose };

/// C = alpha op(A) op(B) + beta C (dgemm).
void gemm(Op op_a, Op op_b, double alpha, ConstMatrixView a, ConstMatrixView b, double beta,
          MatrixView c);

/// The lower triangle of C = alpha op(A) op(A)ᵀ + beta C, with op(A) = A (Op::none: A Aᵀ) or
/// Aᵀ (Op::transpose: AᵀA) (dsyrk). The strict upper triangle of C is left as it was.
void syrk_lower(Op op_a, double alpha, ConstMatrixView a, double beta, MatrixView c);

/// y = alpha A x + beta y for a symmetric A, of which only the lower triangle is read (dsymv).
void symv_lower(double alpha, ConstMatrixView a, ConstVectorRef x, double beta, VectorRef y);

}  // namespace blas

/// LAPACK routines; each returns LAPACK's info (0 on success, > 0 for a numerical failure as the
/// routine defines it; a negative info, an argument error, throws std::logic_error).
namespace lapack {

using blas::ConstMatrixView;
using blas::MatrixView;

/// A = L Lᵀ in place from A's lower triangle (dpotrf); info k > 0: the leading minor of order k
/// is not positive definite.
int potrf_lower(MatrixView a);

/// Solves L Lᵀ X = B in place, L from potrf_lower (dpotrs); B may be a vector.
void potrs_lower(ConstMatrixView l, MatrixView b);

/// P A = L U in place with partial pivoting (dgetrf); ipiv receives the 1-based row interchanges.
/// info k > 0: U(k, k) is exactly zero.
int getrf(MatrixView a, std::vector<int>& ipiv);

/// A⁻¹ in place from getrf's L U and ipiv (dgetri); info k > 0: U(k, k) is exactly zero.
int getri(MatrixView lu, const std::vector<int>& ipiv);

/// Eigenvalues (ascending, into w) and orthonormal eigenvectors (over A) of a symmetric A, its
/// lower triangle read, by divide and conquer (dsyevd); info > 0: the algorithm failed to
/// converge.
int syevd_lower(MatrixView a, Vector& w);

}  // namespace lapack

/// out = alpha JᵀJ (both triangles; the lower computed by dsyrk and mirrored).
void scaled_jtj(const Matrix& j, double alpha, Matrix& out);

/// out = alpha J Jᵀ (both triangles).
void scaled_jjt(const Matrix& j, double alpha, Matrix& out);

}  // namespace fisherkit::solvers
