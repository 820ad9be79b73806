#include "fisherkit/solvers/blas.hpp"

#include <algorithm>
#include <atomic>
#include <climits>
#include <cstddef>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>

// The Fortran interface, declared here rather than through cblas.h or lapacke.h: Debian's OpenBLAS
// ships no LAPACKE, and these symbols are what every BLAS and LAPACK exports. Routines compiled
// from Fortran take the length of each character argument as a trailing hidden argument
// (gfortran's convention, LAPACK_FORTRAN_STRLEN_END in lapacke's terms), so it is passed.
// Integers are 32-bit: Debian's OpenBLAS is built without INTERFACE64.
extern "C" {
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
            const double* alpha, const double* a, const int* lda, const double* b, const int* ldb,
            const double* beta, double* c, const int* ldc, std::size_t, std::size_t);
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* beta, double* c, const int* ldc,
            std::size_t, std::size_t);
void dsymv_(const char* uplo, const int* n, const double* alpha, const double* a, const int* lda,
            const double* x, const int* incx, const double* beta, double* y, const int* incy,
            std::size_t);
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info, std::size_t);
void dpotrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             double* b, const int* ldb, int* info, std::size_t);
void dgetrf_(const int* m, const int* n, double* a, const int* lda, int* ipiv, int* info);
void dgetri_(const int* n, double* a, const int* lda, const int* ipiv, double* work,
             const int* lwork, int* info);
void dsyevd_(const char* jobz, const char* uplo, const int* n, double* a, const int* lda, double* w,
             double* work, const int* lwork, int* iwork, const int* liwork, int* info, std::size_t,
             std::size_t);

// OpenBLAS's own entry points.
void openblas_set_num_threads(int threads);
int openblas_get_num_threads(void);
char* openblas_get_corename(void);
char* openblas_get_config(void);
}

namespace fisherkit::solvers {

namespace {

std::atomic<bool> threads_chosen{false};

// A dimension or leading dimension as LAPACK's 32-bit integer.
int to_int(Eigen::Index v, const char* what) {
  if (v < 0 || v > INT_MAX)
    throw std::invalid_argument(std::string("blas: ") + what + " " + std::to_string(v) +
                                " does not fit LAPACK's 32-bit integers");
  return static_cast<int>(v);
}

// LAPACK wants lda >= max(1, rows), even for an empty matrix.
int leading(Eigen::Index outer_stride, Eigen::Index rows) {
  return to_int(std::max<Eigen::Index>({outer_stride, rows, 1}), "leading dimension");
}

// The message is built only on failure: the kernels run inside training loops that allocate
// nothing per step.
template <class Message>
void require(bool ok, const char* routine, const Message& what) {
  if (!ok) throw std::invalid_argument(std::string(routine) + ": " + what());
}

std::string dims(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + " x " + std::to_string(c);
}

// A negative info names a bad argument: a bug here, not a property of the matrix.
int checked(int info, const char* routine) {
  if (info < 0)
    throw std::logic_error(std::string(routine) + ": argument " + std::to_string(-info) +
                           " is invalid");
  return info;
}

char op_char(blas::Op op) {
  return op == blas::Op::none ? 'N' : 'T';
}

}  // namespace

namespace detail {
void ensure_blas_defaults() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (threads_chosen.load()) return;
    // A user's OPENBLAS_NUM_THREADS is theirs; OpenBLAS read it when it loaded.
    if (std::getenv("OPENBLAS_NUM_THREADS") != nullptr) return;
    openblas_set_num_threads(1);
  });
}
}  // namespace detail

void set_blas_threads(int threads) {
  if (!BlasSettings::threads_range.contains(threads))
    throw std::invalid_argument("blas threads must be " + BlasSettings::threads_range.describe() +
                                ", got " + std::to_string(threads));
  threads_chosen = true;
  detail::ensure_blas_defaults();
  openblas_set_num_threads(threads);
}

int blas_threads() {
  detail::ensure_blas_defaults();
  return openblas_get_num_threads();
}

std::string blas_version() {
  std::string config = openblas_get_config();
  while (!config.empty() && config.back() == ' ') config.pop_back();
  return config;
}

std::string blas_core() {
  const char* name = openblas_get_corename();
  return name == nullptr ? std::string() : std::string(name);
}

bool blas_core_is_avx512() {
  // OpenBLAS 0.3.21's AVX-512 kernel families (its DYNAMIC_ARCH core names).
  const std::string core = blas_core();
  for (const char* wide : {"SkylakeX", "Cooperlake", "SapphireRapids"})
    if (core == wide) return true;
  return false;
}

namespace blas {

void gemm(Op op_a, Op op_b, double alpha, ConstMatrixView a, ConstMatrixView b, double beta,
          MatrixView c) {
  const Eigen::Index m = op_a == Op::none ? a.rows() : a.cols();
  const Eigen::Index k = op_a == Op::none ? a.cols() : a.rows();
  const Eigen::Index kb = op_b == Op::none ? b.rows() : b.cols();
  const Eigen::Index n = op_b == Op::none ? b.cols() : b.rows();
  require(k == kb && c.rows() == m && c.cols() == n, "gemm", [&] {
    return "op(A) " + dims(m, k) + ", op(B) " + dims(kb, n) + ", C " + dims(c.rows(), c.cols());
  });
  if (m == 0 || n == 0) return;
  detail::ensure_blas_defaults();
  const char ta = op_char(op_a), tb = op_char(op_b);
  const int im = to_int(m, "rows"), in = to_int(n, "columns"), ik = to_int(k, "depth");
  const int lda = leading(a.outerStride(), a.rows()), ldb = leading(b.outerStride(), b.rows()),
            ldc = leading(c.outerStride(), c.rows());
  dgemm_(&ta, &tb, &im, &in, &ik, &alpha, a.data(), &lda, b.data(), &ldb, &beta, c.data(), &ldc, 1,
         1);
}

void syrk_lower(Op op_a, double alpha, ConstMatrixView a, double beta, MatrixView c) {
  const Eigen::Index n = op_a == Op::none ? a.rows() : a.cols();
  const Eigen::Index k = op_a == Op::none ? a.cols() : a.rows();
  require(c.rows() == n && c.cols() == n, "syrk",
          [&] { return "op(A) is " + dims(n, k) + ", C is " + dims(c.rows(), c.cols()); });
  if (n == 0) return;
  detail::ensure_blas_defaults();
  const char uplo = 'L', trans = op_char(op_a);
  const int in = to_int(n, "order"), ik = to_int(k, "depth");
  const int lda = leading(a.outerStride(), a.rows()), ldc = leading(c.outerStride(), c.rows());
  dsyrk_(&uplo, &trans, &in, &ik, &alpha, a.data(), &lda, &beta, c.data(), &ldc, 1, 1);
}

void symv_lower(double alpha, ConstMatrixView a, ConstVectorRef x, double beta, VectorRef y) {
  const Eigen::Index n = a.rows();
  require(a.cols() == n && x.size() == n && y.size() == n, "symv", [&] {
    return "A is " + dims(a.rows(), a.cols()) + ", x has " + std::to_string(x.size()) +
           " entries, y " + std::to_string(y.size());
  });
  if (n == 0) return;
  detail::ensure_blas_defaults();
  const char uplo = 'L';
  const int in = to_int(n, "order"), lda = leading(a.outerStride(), n), one = 1;
  dsymv_(&uplo, &in, &alpha, a.data(), &lda, x.data(), &one, &beta, y.data(), &one, 1);
}

}  // namespace blas

namespace lapack {

int potrf_lower(MatrixView a) {
  require(a.rows() == a.cols(), "potrf",
          [&] { return "A is " + dims(a.rows(), a.cols()) + ", not square"; });
  if (a.rows() == 0) return 0;
  detail::ensure_blas_defaults();
  const char uplo = 'L';
  const int n = to_int(a.rows(), "order"), lda = leading(a.outerStride(), a.rows());
  int info = 0;
  dpotrf_(&uplo, &n, a.data(), &lda, &info, 1);
  return checked(info, "dpotrf");
}

void potrs_lower(ConstMatrixView l, MatrixView b) {
  require(l.rows() == l.cols() && b.rows() == l.rows(), "potrs", [&] {
    return "L is " + dims(l.rows(), l.cols()) + ", B is " + dims(b.rows(), b.cols());
  });
  if (l.rows() == 0 || b.cols() == 0) return;
  detail::ensure_blas_defaults();
  const char uplo = 'L';
  const int n = to_int(l.rows(), "order"), nrhs = to_int(b.cols(), "right-hand sides");
  const int lda = leading(l.outerStride(), l.rows()), ldb = leading(b.outerStride(), b.rows());
  int info = 0;
  dpotrs_(&uplo, &n, &nrhs, l.data(), &lda, b.data(), &ldb, &info, 1);
  checked(info, "dpotrs");
}

int getrf(MatrixView a, std::vector<int>& ipiv) {
  const int m = to_int(a.rows(), "rows"), n = to_int(a.cols(), "columns");
  ipiv.resize(static_cast<std::size_t>(std::min(m, n)));
  if (m == 0 || n == 0) return 0;
  detail::ensure_blas_defaults();
  const int lda = leading(a.outerStride(), a.rows());
  int info = 0;
  dgetrf_(&m, &n, a.data(), &lda, ipiv.data(), &info);
  return checked(info, "dgetrf");
}

int getri(MatrixView lu, const std::vector<int>& ipiv) {
  require(lu.rows() == lu.cols() && ipiv.size() == static_cast<std::size_t>(lu.rows()), "getri",
          [&] {
            return "LU is " + dims(lu.rows(), lu.cols()) + " with " + std::to_string(ipiv.size()) +
                   " pivots";
          });
  if (lu.rows() == 0) return 0;
  detail::ensure_blas_defaults();
  const int n = to_int(lu.rows(), "order"), lda = leading(lu.outerStride(), lu.rows());
  int info = 0, query = -1;
  double size = 0;
  dgetri_(&n, lu.data(), &lda, ipiv.data(), &size, &query, &info);
  checked(info, "dgetri");
  const int lwork = std::max(n, static_cast<int>(size));
  std::vector<double> work(static_cast<std::size_t>(lwork));
  dgetri_(&n, lu.data(), &lda, ipiv.data(), work.data(), &lwork, &info);
  return checked(info, "dgetri");
}

int syevd_lower(MatrixView a, Vector& w) {
  require(a.rows() == a.cols(), "syevd",
          [&] { return "A is " + dims(a.rows(), a.cols()) + ", not square"; });
  w.resize(a.rows());
  if (a.rows() == 0) return 0;
  detail::ensure_blas_defaults();
  const char jobz = 'V', uplo = 'L';
  const int n = to_int(a.rows(), "order"), lda = leading(a.outerStride(), a.rows());
  int info = 0, lwork_query = -1, liwork_query = -1, iwork_size = 0;
  double work_size = 0;
  dsyevd_(&jobz, &uplo, &n, a.data(), &lda, w.data(), &work_size, &lwork_query, &iwork_size,
          &liwork_query, &info, 1, 1);
  checked(info, "dsyevd");
  const int lwork = static_cast<int>(work_size), liwork = iwork_size;
  std::vector<double> work(static_cast<std::size_t>(lwork));
  std::vector<int> iwork(static_cast<std::size_t>(liwork));
  dsyevd_(&jobz, &uplo, &n, a.data(), &lda, w.data(), work.data(), &lwork, iwork.data(), &liwork,
          &info, 1, 1);
  return checked(info, "dsyevd");
}

}  // namespace lapack

namespace {
void mirror_lower(Matrix& c) {
  c.triangularView<Eigen::StrictlyUpper>() = c.transpose();
}
}  // namespace

void scaled_jtj(const Matrix& j, double alpha, Matrix& out) {
  out.resize(j.cols(), j.cols());
  blas::syrk_lower(blas::Op::transpose, alpha, j, 0.0, out);
  mirror_lower(out);
}

void scaled_jjt(const Matrix& j, double alpha, Matrix& out) {
  out.resize(j.rows(), j.rows());
  blas::syrk_lower(blas::Op::none, alpha, j, 0.0, out);
  mirror_lower(out);
}

}  // namespace fisherkit::solvers
