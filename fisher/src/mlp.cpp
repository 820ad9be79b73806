#include "fisherkit/fisher/mlp.hpp"

#include "fisherkit/fisher/vector_tanh.hpp"
#include "gemm.hpp"

#include "fisherkit/random/portable.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fisherkit::fisher {

namespace {

using detail::gemm_add;
using detail::Layout;

// out += x · Wᵀ: x is n × in (column-major), W the row-major out × in block of θ at w, so Wᵀ is
// column-major with leading dimension in.
void add_times_wt(const ConstMatrixRef& x, const double* w, Eigen::Index fan_out, Matrix& out,
                  Vector& ba, Vector& bb) {
  gemm_add<Layout::col_major, Layout::col_major>(x.rows(), fan_out, x.cols(), x.data(),
                                                 x.outerStride(), w, x.cols(), out.data(),
                                                 out.rows(), 1.0, ba, bb);
}

// out += d · W: d is n × out (column-major), W the row-major out × in block of θ at w.
void add_times_w(const ConstMatrixRef& d, const double* w, Eigen::Index fan_in, Matrix& out,
                 Vector& ba, Vector& bb) {
  gemm_add<Layout::col_major, Layout::row_major>(d.rows(), fan_in, d.cols(), d.data(),
                                                 d.outerStride(), w, fan_in, out.data(), out.rows(),
                                                 1.0, ba, bb);
}

// g += dᵀ · h written as the row-major out × in block at g, i.e. gᵀ (column-major in × out)
// += hᵀ · d, with hᵀ the row-major view of the column-major n × in h.
void add_gradient(const ConstMatrixRef& d, const ConstMatrixRef& h, double* g, Vector& ba,
                  Vector& bb) {
  gemm_add<Layout::row_major, Layout::col_major>(h.cols(), d.cols(), h.rows(), h.data(),
                                                 h.outerStride(), d.data(), d.outerStride(), g,
                                                 h.cols(), 1.0, ba, bb);
}

}  // namespace

std::string_view to_string(Activation a) {
  switch (a) {
    case Activation::tanh: return "tanh";
    case Activation::relu: return "relu";
  }
  return "unknown";
}

Activation activation_from_string(std::string_view name) {
  if (name == "tanh") return Activation::tanh;
  if (name == "relu") return Activation::relu;
  throw std::invalid_argument("unknown activation \"" + std::string(name) +
                              "\" (expected \"tanh\" or \"relu\")");
}

std::string_view to_string(Init init) {
  switch (init) {
    case Init::glorot: return "glorot";
    case Init::normal: return "normal";
  }
  return "unknown";
}

Init init_from_string(std::string_view name) {
  if (name == "glorot") return Init::glorot;
  if (name == "normal") return Init::normal;
  throw std::invalid_argument("unknown initialisation \"" + std::string(name) +
                              "\" (expected \"glorot\" or \"normal\")");
}

Mlp::Mlp(MlpSpec spec) : spec_(std::move(spec)) {
  if (spec_.layers.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::invalid_argument("Mlp: too many layers");
  if (spec_.layers.size() < 2)
    throw std::invalid_argument("Mlp: need at least two layer sizes (inputs and outputs), got " +
                                std::to_string(spec_.layers.size()));
  for (std::size_t i = 0; i < spec_.layers.size(); ++i)
    if (spec_.layers[i] <= 0)
      throw std::invalid_argument("Mlp: layer size " + std::to_string(i) + " is " +
                                  std::to_string(spec_.layers[i]) + " (must be positive)");
  if (spec_.activation != Activation::tanh && spec_.activation != Activation::relu)
    throw std::invalid_argument("Mlp: invalid activation");
  offsets_.resize(num_layers());
  Eigen::Index off = 0;
  for (int l = 0; l < num_layers(); ++l) {
    offsets_[l] = off;
    // At most 2^31 · (2^31 + 1) each; the sum is checked.
    const Eigen::Index block = Eigen::Index(fan_out(l)) * (Eigen::Index(fan_in(l)) + 1);
    if (off > std::numeric_limits<Eigen::Index>::max() - block)
      throw std::invalid_argument("Mlp: the layer sizes give more parameters than an index holds");
    off += block;
  }
  num_params_ = off;
}

Vector Mlp::init_params(std::mt19937_64& rng, Init init) const {
  Vector theta = Vector::Zero(num_params_);
  if (init == Init::normal) {
    random::Normal normal(rng);
    for (int l = 0; l < num_layers(); ++l) {
      const Eigen::Index count = Eigen::Index(fan_out(l)) * fan_in(l);
      for (Eigen::Index i = 0; i < count; ++i) theta[weight_offset(l) + i] = normal();
    }
    return theta;
  }
  for (int l = 0; l < num_layers(); ++l) {
    const double limit = std::sqrt(6.0 / (fan_in(l) + fan_out(l)));
    const Eigen::Index count = Eigen::Index(fan_out(l)) * fan_in(l);
    for (Eigen::Index i = 0; i < count; ++i)
      theta[weight_offset(l) + i] = random::uniform(rng, -limit, limit);
  }
  return theta;
}

void Mlp::check_theta(Eigen::Index size, const char* what) const {
  if (size != num_params_)
    throw std::invalid_argument(std::string("Mlp::") + what + ": parameter vector has size " +
                                std::to_string(size) + ", the network has " +
                                std::to_string(num_params_) + " parameters");
}

void Mlp::check_forward(const MlpWorkspace& ws, const char* what) const {
  if (!ws.has_forward() || ws.h_.size() != std::size_t(num_layers()) + 1 ||
      ws.output().cols() != outputs())
    throw std::invalid_argument(std::string("Mlp::") + what +
                                ": the workspace holds no forward pass of this network");
}

void Mlp::forward(ConstVectorRef theta, const Matrix& states, MlpWorkspace& ws) const {
  check_theta(theta.size(), "forward");
  if (states.cols() != inputs())
    throw std::invalid_argument("Mlp::forward: states have " + std::to_string(states.cols()) +
                                " columns, the network has " + std::to_string(inputs()) +
                                " inputs");
  if (states.rows() == 0) throw std::invalid_argument("Mlp::forward: empty batch");
  if (!states.allFinite()) throw std::invalid_argument("Mlp::forward: states contain NaN or Inf");
  const Eigen::Index n = states.rows();
  const int L = num_layers();
  ws.states_ = &states;
  ws.n_ = n;
  ws.h_.resize(L + 1);
  ws.d_.resize(L);
  for (int l = 0; l < L; ++l) {
    const Matrix& in = ws.layer_input(l);
    Matrix& z = ws.h_[l + 1];
    z.resize(n, fan_out(l));  // no allocation when the size is unchanged
    z.noalias() = bias(theta, l).transpose().replicate(n, 1);
    add_times_wt(in, theta.data() + weight_offset(l), fan_out(l), z, ws.gemm_a_, ws.gemm_b_);
    if (l + 1 == L) break;
    Matrix& d = ws.d_[l + 1];
    d.resize(n, fan_out(l));
    if (spec_.activation == Activation::tanh) {
      tanh_in_place({z.data(), static_cast<std::size_t>(z.size())});
      d = 1.0 - z.array().square();  // tanh' from the activations just stored, no second tanh
    } else {
      d = (z.array() > 0.0).cast<double>();
      z = z.cwiseMax(0.0);
    }
  }
}

Matrix Mlp::operator()(ConstVectorRef theta, const Matrix& states) const {
  MlpWorkspace ws;
  forward(theta, states, ws);
  return ws.output();
}

void Mlp::jvp(ConstVectorRef theta, ConstVectorRef v, MlpWorkspace& ws, Matrix& jv) const {
  check_theta(theta.size(), "jvp");
  check_theta(v.size(), "jvp (direction)");
  check_forward(ws, "jvp");
  const Eigen::Index n = ws.n_;
  const int L = num_layers();
  ws.t_.resize(L + 1);
  for (int l = 0; l < L; ++l) {
    Matrix& dz = (l + 1 == L) ? jv : ws.t_[l + 1];
    dz.resize(n, fan_out(l));
    Eigen::Map<const RowMatrix> dw(v.data() + weight_offset(l), fan_out(l), fan_in(l));
    Eigen::Map<const Vector> db(v.data() + bias_offset(l), fan_out(l));
    // d z_{l+1} = d h_l Wᵀ + h_l dWᵀ + 1 dbᵀ, with d h_0 = 0 (the states are constant).
    dz.noalias() = db.transpose().replicate(n, 1);
    add_times_wt(ws.layer_input(l), dw.data(), fan_out(l), dz, ws.gemm_a_, ws.gemm_b_);
    if (l > 0)
      add_times_wt(ws.t_[l], theta.data() + weight_offset(l), fan_out(l), dz, ws.gemm_a_,
                   ws.gemm_b_);
    if (l + 1 < L) dz.array() *= ws.d_[l + 1].array();
  }
}

void Mlp::vjp(ConstVectorRef theta, const ConstMatrixRef& u, MlpWorkspace& ws,
              VectorRef grad) const {
  check_theta(theta.size(), "vjp");
  check_theta(grad.size(), "vjp (gradient)");
  check_forward(ws, "vjp");
  if (u.rows() != ws.n_ || u.cols() != outputs())
    throw std::invalid_argument("Mlp::vjp: output weights are " + std::to_string(u.rows()) + " × " +
                                std::to_string(u.cols()) + ", expected " + std::to_string(ws.n_) +
                                " × " + std::to_string(outputs()));
  const Eigen::Index n = ws.n_;
  const int L = num_layers();
  ws.delta_.resize(L);
  for (int l = L - 1; l >= 0; --l) {
    const ConstMatrixRef delta = (l + 1 == L) ? u : ConstMatrixRef(ws.delta_[l + 1]);
    Eigen::Map<RowMatrix> gw(grad.data() + weight_offset(l), fan_out(l), fan_in(l));
    Eigen::Map<Vector> gb(grad.data() + bias_offset(l), fan_out(l));
    gw.setZero();
    add_gradient(delta, ws.layer_input(l), gw.data(), ws.gemm_a_, ws.gemm_b_);
    gb.noalias() = delta.colwise().sum().transpose();
    if (l == 0) break;
    Matrix& prev = ws.delta_[l];
    prev.setZero(n, fan_in(l));
    add_times_w(delta, theta.data() + weight_offset(l), fan_in(l), prev, ws.gemm_a_, ws.gemm_b_);
    prev.array() *= ws.d_[l].array();
  }
}

void Mlp::backpropagate_outputs(ConstVectorRef theta, MlpWorkspace& ws) const {
  check_theta(theta.size(), "backpropagate_outputs");
  check_forward(ws, "backpropagate_outputs");
  const Eigen::Index n = ws.n_;
  const int k = outputs();
  const int L = num_layers();
  ws.seed_.resize(L);
  // Output layer: ∂Q_{ia}/∂z_i = e_a.
  Matrix& top = ws.seed_[L - 1];
  top.setZero(k * n, k);
  for (int a = 0; a < k; ++a) top.block(a * n, a, n, 1).setOnes();
  for (int l = L - 2; l >= 0; --l) {
    Matrix& s = ws.seed_[l];
    s.resize(k * n, fan_out(l));
    if (l == L - 2) {
      // The seeds above are unit vectors: row a·n + i is W_{L-1}.row(a) ∘ σ'(z_i).
      const auto w = weights(theta, L - 1);
      for (int a = 0; a < k; ++a)
        s.middleRows(a * n, n) = ws.d_[l + 1].array().rowwise() * w.row(a).array();
    } else {
      s.setZero();
      add_times_w(ws.seed_[l + 1], theta.data() + weight_offset(l + 1), fan_in(l + 1), s,
                  ws.gemm_a_, ws.gemm_b_);
      for (int a = 0; a < k; ++a) s.middleRows(a * n, n).array() *= ws.d_[l + 1].array();
    }
  }
}

}  // namespace fisherkit::fisher
