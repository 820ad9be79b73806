#include "fisherkit/solvers/symmetric_product.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace fisherkit::solvers {

namespace {

[[noreturn]] void shape_error(Eigen::Index rows, Eigen::Index cols, Eigen::Index x,
                              Eigen::Index y) {
  throw std::invalid_argument("symmetric_product_lower: A is " + std::to_string(rows) + " × " +
                              std::to_string(cols) + ", x has " + std::to_string(x) +
                              " entries, y " + std::to_string(y) + " (A must be square, x and y " +
                              "its order)");
}

#if defined(__AVX512F__)
// Up to this order the lower triangle (4 MB) stays in this machine's caches between products and
// the kernel below is the faster; beyond it the product streams A from memory, where dsymv's
// prefetching wins (p = 4,803: 4.4 ms against 5.2–6.1 ms, BM_DenseSymmetricProduct).
constexpr Eigen::Index kLargestInCache = 1024;

// Four columns per pass: each 8-row slice of them is loaded once and used twice, for y's rows
// below the block (y_i += A(i, j..j+3) x(j..j+3)) and for the block's own rows (the dot products
// A(i, j..j+3)·x_i, in four accumulators). Four columns keep A, x, y and the accumulators in
// registers; eight measured slower (bench note in the header).
void product_avx512(Eigen::Index n, const double* a, Eigen::Index lda, const double* x, double* y) {
  std::fill(y, y + n, 0.0);
  Eigen::Index j = 0;
  for (; j + 4 <= n; j += 4) {
    const double* a0 = a + j * lda;
    const double* a1 = a0 + lda;
    const double* a2 = a1 + lda;
    const double* a3 = a2 + lda;
    const double x0 = x[j], x1 = x[j + 1], x2 = x[j + 2], x3 = x[j + 3];
    // The 4 × 4 diagonal block, from its lower triangle.
    const double t0 = a0[j] * x0 + a0[j + 1] * x1 + a0[j + 2] * x2 + a0[j + 3] * x3;
    const double t1 = a0[j + 1] * x0 + a1[j + 1] * x1 + a1[j + 2] * x2 + a1[j + 3] * x3;
    const double t2 = a0[j + 2] * x0 + a1[j + 2] * x1 + a2[j + 2] * x2 + a2[j + 3] * x3;
    const double t3 = a0[j + 3] * x0 + a1[j + 3] * x1 + a2[j + 3] * x2 + a3[j + 3] * x3;
    const __m512d b0 = _mm512_set1_pd(x0), b1 = _mm512_set1_pd(x1), b2 = _mm512_set1_pd(x2),
                  b3 = _mm512_set1_pd(x3);
    __m512d s0 = _mm512_setzero_pd(), s1 = s0, s2 = s0, s3 = s0;
    for (Eigen::Index i = j + 4; i < n; i += 8) {
      const Eigen::Index left = n - i;
      const __mmask8 m = left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1);
      const __m512d xi = _mm512_maskz_loadu_pd(m, x + i);
      const __m512d c0 = _mm512_maskz_loadu_pd(m, a0 + i), c1 = _mm512_maskz_loadu_pd(m, a1 + i),
                    c2 = _mm512_maskz_loadu_pd(m, a2 + i), c3 = _mm512_maskz_loadu_pd(m, a3 + i);
      __m512d yi = _mm512_maskz_loadu_pd(m, y + i);
      yi = _mm512_fmadd_pd(c0, b0, yi);
      yi = _mm512_fmadd_pd(c1, b1, yi);
      yi = _mm512_fmadd_pd(c2, b2, yi);
      yi = _mm512_fmadd_pd(c3, b3, yi);
      _mm512_mask_storeu_pd(y + i, m, yi);
      s0 = _mm512_fmadd_pd(c0, xi, s0);
      s1 = _mm512_fmadd_pd(c1, xi, s1);
      s2 = _mm512_fmadd_pd(c2, xi, s2);
      s3 = _mm512_fmadd_pd(c3, xi, s3);
    }
    y[j] += t0 + _mm512_reduce_add_pd(s0);
    y[j + 1] += t1 + _mm512_reduce_add_pd(s1);
    y[j + 2] += t2 + _mm512_reduce_add_pd(s2);
    y[j + 3] += t3 + _mm512_reduce_add_pd(s3);
  }
  for (; j < n; ++j) {  // the last n mod 4 columns
    const double* col = a + j * lda;
    double t = col[j] * x[j];
    for (Eigen::Index i = j + 1; i < n; ++i) {
      y[i] += col[i] * x[j];
      t += col[i] * x[i];
    }
    y[j] += t;
  }
}
#endif

}  // namespace

void symmetric_product_lower(blas::ConstMatrixView a, ConstVectorRef x, VectorRef y) {
  const Eigen::Index n = a.rows();
  if (a.cols() != n || x.size() != n || y.size() != n) shape_error(n, a.cols(), x.size(), y.size());
  if (n == 0) return;
#if defined(__AVX512F__)
  if (n <= kLargestInCache) {
    product_avx512(n, a.data(), a.outerStride(), x.data(), y.data());
    return;
  }
#endif
  blas::symv_lower(1.0, a, x, 0.0, y);
}

std::string_view symmetric_product_kernel() {
#if defined(__AVX512F__)
  return "AVX-512, 4 columns per pass, to order 1024; BLAS dsymv above";
#else
  return "BLAS dsymv";
#endif
}

}  // namespace fisherkit::solvers
