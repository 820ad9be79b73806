#pragma once
// C += alpha · A · B for the network passes, with packing buffers kept in the workspace.
//
// Why not `c.noalias() += a * b`: Eigen's GEMM packs its operands into buffers it allocates on
// every call once they exceed EIGEN_STACK_ALLOCATION_LIMIT (128 KB, i.e. a depth above 128 for
// 128-row panels). glibc then maps, faults in and trims those pages every time, which made the
// 8-256-128-4 passes about 4× slower than the arithmetic. Eigen's kernel accepts caller-owned
// buffers through its level-3 blocking object; this uses that (Eigen 3.4 internal API).

#include "fisherkit/fisher/gemm_backend.hpp"
#include "fisherkit/solvers/blas.hpp"

#include <Eigen/Core>

namespace fisherkit::fisher::detail {

/// The storage of a GEMM operand: column-major, or row-major (a transposed column-major view).
enum class Layout { col_major, row_major };

class GemmBlocking : public Eigen::internal::level3_blocking<double, double> {
 public:
  /// B's packed panel: a kc × nc block for a general product; the whole kc × cols panel for
  /// Eigen's one-triangle product, which packs all of the right-hand side at once.
  enum class PanelB { block, whole };

  GemmBlocking(Eigen::VectorXd& buffer_a, Eigen::VectorXd& buffer_b, Eigen::Index rows,
               Eigen::Index cols, Eigen::Index depth, PanelB panel_b = PanelB::block) {
    Eigen::Index kc = depth, mc = rows, nc = cols;
    Eigen::internal::computeProductBlockingSizes<double, double, 1, Eigen::Index>(kc, mc, nc, 1);
    m_kc = kc;
    m_mc = mc;
    m_nc = nc;
    const Eigen::Index b_cols = panel_b == PanelB::whole ? cols : nc;
    // Grow only: in a training loop the sizes repeat, so this allocates once.
    if (buffer_a.size() < kc * mc) buffer_a.resize(kc * mc);
    if (buffer_b.size() < kc * b_cols) buffer_b.resize(kc * b_cols);
    m_blockA = buffer_a.data();
    m_blockB = buffer_b.data();
  }
};

/// C (rows × cols, column-major, leading dimension ldc) += alpha · A (rows × depth) · B
/// (depth × cols), each operand given by its storage layout and leading dimension.
template <Layout LA, Layout LB>
void gemm_add(Eigen::Index rows, Eigen::Index cols, Eigen::Index depth, const double* a,
              Eigen::Index lda, const double* b, Eigen::Index ldb, double* c, Eigen::Index ldc,
              double alpha, Eigen::VectorXd& buffer_a, Eigen::VectorXd& buffer_b) {
  if (rows == 0 || cols == 0 || depth == 0) return;
  if (gemm_backend() == GemmBackend::blas) {
    // A row-major operand is the transpose of a column-major one with the same leading dimension.
    using ConstMap = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
    using Op = solvers::blas::Op;
    const ConstMap ma = LA == Layout::col_major
                            ? ConstMap(a, rows, depth, Eigen::OuterStride<>(lda))
                            : ConstMap(a, depth, rows, Eigen::OuterStride<>(lda));
    const ConstMap mb = LB == Layout::col_major
                            ? ConstMap(b, depth, cols, Eigen::OuterStride<>(ldb))
                            : ConstMap(b, cols, depth, Eigen::OuterStride<>(ldb));
    Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> mc(c, rows, cols,
                                                            Eigen::OuterStride<>(ldc));
    solvers::blas::gemm(LA == Layout::col_major ? Op::none : Op::transpose,
                        LB == Layout::col_major ? Op::none : Op::transpose, alpha, ma, mb, 1.0, mc);
    return;
  }
  constexpr int kOrderA = LA == Layout::col_major ? Eigen::ColMajor : Eigen::RowMajor;
  constexpr int kOrderB = LB == Layout::col_major ? Eigen::ColMajor : Eigen::RowMajor;
  GemmBlocking blocking(buffer_a, buffer_b, rows, cols, depth);
  Eigen::internal::general_matrix_matrix_product<Eigen::Index, double, kOrderA, false, double,
                                                 kOrderB, false, Eigen::ColMajor,
                                                 1>::run(rows, cols, depth, a, lda, b, ldb, c, 1,
                                                         ldc, alpha, blocking, nullptr);
}

/// The lower triangle of C (size × size, column-major, leading dimension ldc) += alpha · A Aᵀ,
/// A column-major (size × depth, leading dimension lda); the strict upper triangle is not touched.
/// Eigen's triangular GEMM, or dsyrk when the passes run on the BLAS (gemm_backend.hpp): Eigen's
/// AVX-512 kernel is about 1.4× OpenBLAS 0.3.21's Haswell dsyrk at the Gram's shapes (84 against
/// 115 µs for 256 × 64), and OpenBLAS's AVX-512 kernel faster again.
inline void syrk_lower_add(Eigen::Index size, Eigen::Index depth, const double* a, Eigen::Index lda,
                           double* c, Eigen::Index ldc, double alpha, Eigen::VectorXd& buffer_a,
                           Eigen::VectorXd& buffer_b) {
  if (size == 0 || depth == 0) return;
  if (gemm_backend() == GemmBackend::blas) {
    const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> ma(a, size, depth,
                                                                        Eigen::OuterStride<>(lda));
    Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> mc(c, size, size,
                                                            Eigen::OuterStride<>(ldc));
    solvers::blas::syrk_lower(solvers::blas::Op::none, alpha, ma, 1.0, mc);
    return;
  }
  GemmBlocking blocking(buffer_a, buffer_b, size, size, depth, GemmBlocking::PanelB::whole);
  Eigen::internal::general_matrix_matrix_triangular_product<
      Eigen::Index, double, Eigen::ColMajor, false, double, Eigen::RowMajor, false, Eigen::ColMajor,
      1, Eigen::Lower>::run(size, depth, a, lda, a, lda, c, 1, ldc, alpha, blocking);
}

}  // namespace fisherkit::fisher::detail
