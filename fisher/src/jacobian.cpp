#include "fisherkit/fisher/jacobian.hpp"

#include "fisherkit/solvers/blas.hpp"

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
  // Accumulated in output-major order (row a·n + i), permuted at the end.
  Matrix om = Matrix::Zero(m, m);
  Matrix hh(n, n);
  Matrix dd = Matrix::Zero(m, m);  // dsyrk fills the lower triangle; the upper stays zero
  for (int l = 0; l < L; ++l) {
    const Matrix& h = ws.layer_input(l);
    hh.setConstant(1.0);  // the bias column of [h; 1]
    solvers::blas::syrk_lower(solvers::blas::Op::none, 1.0, h, 1.0, hh);
    hh.triangularView<Eigen::StrictlyUpper>() = hh.transpose();
    if (l == L - 1) {
      // Output layer: δ_{ia} = e_a, so only the diagonal output blocks get H Hᵀ + 1.
      for (Eigen::Index a = 0; a < k; ++a) om.block(a * n, a * n, n, n) += hh;
      continue;
    }
    const Matrix& seed = ws.output_seed(l);
    solvers::blas::syrk_lower(solvers::blas::Op::none, 1.0, seed, 0.0, dd);
    for (Eigen::Index b = 0; b < k; ++b)
      for (Eigen::Index a = b; a < k; ++a)
        om.block(a * n, b * n, n, n).array() += dd.block(a * n, b * n, n, n).array() * hh.array();
  }
  // Only the lower output blocks (and the lower triangle of the diagonal blocks of dd) are
  // valid; rebuild the full symmetric matrix while permuting to sample-major order.
  gram.resize(m, m);
  for (Eigen::Index b = 0; b < k; ++b)
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index a = 0; a < k; ++a)
        for (Eigen::Index i = 0; i < n; ++i) {
          Eigen::Index r = a * n + i;
          Eigen::Index c = b * n + j;
          if (r < c) std::swap(r, c);
          gram(i * k + a, j * k + b) = om(r, c);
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
