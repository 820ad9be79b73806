#include "fisherkit/fisher/jacobian.hpp"

#include "fisherkit/solvers/blas.hpp"
#include "gemm.hpp"

#include <algorithm>
#include <stdexcept>

namespace fisherkit::fisher {

void output_jacobian(const Mlp& net, ConstVectorRef theta, MlpWorkspace& ws, Matrix& jac) {
  net.backpropagate_outputs(theta, ws);
  const Eigen::Index n = ws.batch_size();
  const Eigen::Index k = net.outputs();
  jac.resize(n * k, net.num_params());
  for (int l = 0; l < net.num_layers(); ++l) {
    const Matrix& h = ws.layer_input(l);
    const Matrix& seed = ws.output_seed(l);  // rows a·n + i
    const int in = net.fan_in(l);
    const int out = net.fan_out(l);
    for (int j = 0; j < out; ++j) {
      for (int m = 0; m <= in; ++m) {
        // Column of W_l(j, m), or of b_l(j) for m == in.
        const Eigen::Index c =
            m < in ? net.weight_offset(l) + Eigen::Index(j) * in + m : net.bias_offset(l) + j;
        double* col = jac.col(c).data();
        for (Eigen::Index i = 0; i < n; ++i) {
          const double hv = m < in ? h(i, m) : 1.0;
          for (Eigen::Index a = 0; a < k; ++a) col[i * k + a] = seed(a * n + i, j) * hv;
        }
      }
    }
  }
}

void jacobian_gram(const Mlp& net, ConstVectorRef theta, MlpWorkspace& ws, Matrix& gram) {
  net.backpropagate_outputs(theta, ws);
  const Eigen::Index n = ws.batch_size();
  const Eigen::Index k = net.outputs();
  const Eigen::Index m = n * k;
  const int L = net.num_layers();
  // G = Σ_l (D_l D_lᵀ) ∘ ((H_l H_lᵀ + 1) ⊗ 1_{k×k}), with D_l the per-output adjoints of layer l
  // and H_l its input, built in J's sample-major row order (row i·k + a) and in the lower
  // triangle only, column by column, then mirrored once. (Accumulating in the seeds' output-major
  // order and permuting at the end read half the matrix transposed: three quarters of the time
  // at m = 512.)
  Matrix& hh = ws.gram_hh_;
  Matrix& hx = ws.gram_hx_;  // hx(i·k + a, j) = hh(i, j): the input Gram's rows, once per output
  Matrix& dd = ws.gram_dd_;
  Matrix& rows = ws.gram_om_;  // the seeds in sample-major order
  gram.resize(m, m);
  hh.resize(n, n);
  hx.resize(m, n);
  dd.resize(m, m);
  if (L == 1) gram.triangularView<Eigen::Lower>().setZero();
  for (int l = 0; l < L; ++l) {
    const Matrix& h = ws.layer_input(l);
    hh.triangularView<Eigen::Lower>().setConstant(1.0);  // the bias column of [h; 1]
    detail::syrk_lower_add(n, h.cols(), h.data(), h.outerStride(), hh.data(), hh.outerStride(), 1.0,
                           ws.gemm_a_, ws.gemm_b_);
    if (l == L - 1) {
      // Output layer: δ_{ia} = e_a, so G((i,a), (j,b)) gains [a = b] (H Hᵀ + 1)(i, j).
      for (Eigen::Index j = 0; j < n; ++j)
        for (Eigen::Index b = 0; b < k; ++b) {
          double* col = gram.col(j * k + b).data();
          for (Eigen::Index i = j; i < n; ++i) col[i * k + b] += hh(i, j);
        }
      continue;
    }
    // Only rows at or below column j·k are read below, i.e. samples i ≥ j.
    for (Eigen::Index j = 0; j < n; ++j) {
      double* to = hx.col(j).data();
      for (Eigen::Index i = j; i < n; ++i)
        for (Eigen::Index a = 0; a < k; ++a) to[i * k + a] = hh(i, j);
    }
    const Matrix& seed = ws.output_seed(l);  // row a·n + i
    // Grown, never shrunk: the layers' widths differ, and a resize per layer would reallocate
    // it twice on every call.
    if (rows.rows() != m || rows.cols() < seed.cols()) rows.resize(m, seed.cols());
    for (Eigen::Index o = 0; o < seed.cols(); ++o) {  // column by column: both stay in cache
      const double* from = seed.col(o).data();
      double* to = rows.col(o).data();
      for (Eigen::Index a = 0; a < k; ++a)
        for (Eigen::Index i = 0; i < n; ++i) to[i * k + a] = from[a * n + i];
    }
    dd.triangularView<Eigen::Lower>().setZero();
    detail::syrk_lower_add(m, seed.cols(), rows.data(), rows.outerStride(), dd.data(),
                           dd.outerStride(), 1.0, ws.gemm_a_, ws.gemm_b_);
    // The first layer assigns the lower triangle, the others add to it: no m × m clearing pass.
    for (Eigen::Index c = 0; c < m; ++c) {
      auto term = dd.col(c).tail(m - c).cwiseProduct(hx.col(c / k).tail(m - c));
      if (l == 0)
        gram.col(c).tail(m - c) = term;
      else
        gram.col(c).tail(m - c) += term;
    }
  }
  // The upper triangle from the lower, in tiles that stay in cache.
  constexpr Eigen::Index kTile = 16;
  for (Eigen::Index c0 = 0; c0 < m; c0 += kTile)
    for (Eigen::Index r0 = c0; r0 < m; r0 += kTile) {
      const Eigen::Index rows_in = std::min(kTile, m - r0), cols_in = std::min(kTile, m - c0);
      if (r0 == c0) {
        auto tile = gram.block(r0, c0, rows_in, cols_in);
        tile.triangularView<Eigen::StrictlyUpper>() = tile.transpose();
      } else {
        gram.block(c0, r0, cols_in, rows_in) = gram.block(r0, c0, rows_in, cols_in).transpose();
      }
    }
}

Matrix fisher_from_jacobian(const Matrix& jac, Eigen::Index batch_size, double beta) {
  if (batch_size <= 0)
    throw std::invalid_argument("fisher_from_jacobian: batch size must be positive");
  Matrix f;
  solvers::scaled_jtj(jac, beta * beta / static_cast<double>(batch_size), f);
  return f;
}

}  // namespace fisherkit::fisher
