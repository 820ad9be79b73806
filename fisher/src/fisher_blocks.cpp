#include "fisherkit/fisher/fisher_blocks.hpp"

#include "fisherkit/fisher/fisher_operator.hpp"

namespace fisherkit::fisher {

void fisher_diagonal(const Mlp& net, ConstVectorRef theta, MlpWorkspace& ws, double beta,
                     Vector& diagonal) {
  net.backpropagate_outputs(theta, ws);
  const Eigen::Index n = ws.batch_size();
  const Eigen::Index k = net.outputs();
  const double s = beta * beta / static_cast<double>(n);
  diagonal.resize(net.num_params());
  Matrix squared_seeds, squared_inputs;
  for (int l = 0; l < net.num_layers(); ++l) {
    const Matrix& seed = ws.output_seed(l);  // rows a·n + i
    // Σ_a δ_{ia}(o)², n × out: summing over outputs first makes the GEMM k times smaller.
    squared_seeds = seed.topRows(n).array().square();
    for (Eigen::Index a = 1; a < k; ++a)
      squared_seeds.array() += seed.middleRows(a * n, n).array().square();
    squared_inputs = ws.layer_input(l).array().square();
    Eigen::Map<RowMatrix>(diagonal.data() + net.weight_offset(l), net.fan_out(l), net.fan_in(l))
        .noalias() = s * squared_seeds.transpose() * squared_inputs;
    Eigen::Map<Vector>(diagonal.data() + net.bias_offset(l), net.fan_out(l)) =
        s * squared_seeds.colwise().sum().transpose();
  }
}

void kfac_factors(const Mlp& net, ConstVectorRef theta, MlpWorkspace& ws, double beta,
                  std::vector<solvers::KroneckerBlock>& blocks) {
  net.backpropagate_outputs(theta, ws);
  const Eigen::Index n = ws.batch_size();
  const double inv_n = 1.0 / static_cast<double>(n);
  blocks.resize(static_cast<std::size_t>(net.num_layers()));
  for (int l = 0; l < net.num_layers(); ++l) {
    solvers::KroneckerBlock& blk = blocks[static_cast<std::size_t>(l)];
    const Matrix& h = ws.layer_input(l);
    const Matrix& seed = ws.output_seed(l);
    const Eigen::Index in = net.fan_in(l);
    const Eigen::Index out = net.fan_out(l);
    // Both factors by GEMM, then mirrored so they are symmetric to the bit: Eigen's rank update
    // (SYRK) does half the arithmetic but ran 2.5 times slower at 256 × 512.
    // A = (1/n) [H 1]ᵀ [H 1]: the input second moments, the column means beside them, 1 last.
    blk.a.resize(in + 1, in + 1);
    blk.a.topLeftCorner(in, in).noalias() = inv_n * h.transpose() * h;
    blk.a.block(in, 0, 1, in) = h.colwise().mean();
    blk.a(in, in) = 1.0;
    blk.a.triangularView<Eigen::StrictlyUpper>() = blk.a.transpose();
    // G = (β²/n) Σ_{i,a} δ_{ia} δ_{ia}ᵀ over all k·n seed rows.
    blk.g.resize(out, out);
    blk.g.noalias() = (beta * beta * inv_n) * seed.transpose() * seed;
    blk.g.triangularView<Eigen::StrictlyUpper>() = blk.g.transpose();
    // [W b](o, m) in column-major order: W is row-major in θ, the bias column apart.
    blk.index.resize(static_cast<std::size_t>(out * (in + 1)));
    for (Eigen::Index m = 0; m <= in; ++m)
      for (Eigen::Index o = 0; o < out; ++o)
        blk.index[static_cast<std::size_t>(o + m * out)] =
            m < in ? net.weight_offset(l) + o * in + m : net.bias_offset(l) + o;
  }
}

void FisherOperator::diagonal(Vector& d) const {
  fisher_diagonal(*net_, *theta_, ws(), beta_, d);
}

void FisherOperator::kronecker_factors(std::vector<solvers::KroneckerBlock>& blocks) const {
  kfac_factors(*net_, *theta_, ws(), beta_, blocks);
}

}  // namespace fisherkit::fisher
