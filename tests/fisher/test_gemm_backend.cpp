// The network passes give the same numbers, to rounding, on Eigen's matrix multiply and on the
// BLAS's; automatic resolves to one of them by the rule gemm_backend.hpp states; an unknown
// FISHERKIT_GEMM is refused.

#include "fisherkit/fisher/gemm_backend.hpp"
#include "fisherkit/fisher/mlp.hpp"
#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/test_support/run_tool.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

#include "network_cases.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

namespace fisherkit::fisher {
namespace {

using testing::NetworkCase;

// Every pass the library runs on a GEMM, on one backend.
struct Passes {
  Matrix q, jv, gram;
  Vector grad;
};

Passes run_passes(GemmBackend backend, const Mlp& net, const Vector& theta, const Matrix& states,
                  const Vector& v, const Matrix& u) {
  set_gemm_backend(backend);
  EXPECT_EQ(gemm_backend(), backend);
  MlpWorkspace ws;
  Passes p;
  net.forward(theta, states, ws);
  p.q = ws.output();
  net.jvp(theta, v, ws, p.jv);
  p.grad.resize(net.num_params());
  net.vjp(theta, u, ws, p.grad);
  jacobian_gram(net, theta, ws, p.gram);
  set_gemm_backend(GemmBackend::automatic);
  return p;
}

double relative(const Matrix& a, const Matrix& b) {
  return (a - b).norm() / b.norm();
}

class GemmBackendTest : public ::testing::TestWithParam<NetworkCase> {};

TEST_P(GemmBackendTest, EigenAndTheBlasAgreeToRounding) {
  const Mlp net({GetParam().layers, GetParam().activation});
  std::mt19937_64 rng(31);
  const Vector theta = testing::random_params(net, rng);
  // Batches below and above the sizes where a kernel blocks its operands.
  for (Eigen::Index n : {1, 7, 130}) {
    SCOPED_TRACE(n);
    const Matrix states = testing::random_matrix(n, net.inputs(), rng);
    const Vector v = testing::random_vector(net.num_params(), rng);
    const Matrix u = testing::random_matrix(n, net.outputs(), rng);
    const Passes e = run_passes(GemmBackend::eigen, net, theta, states, v, u);
    const Passes b = run_passes(GemmBackend::blas, net, theta, states, v, u);
    EXPECT_LE(relative(b.q, e.q), 1e-14);
    EXPECT_LE(relative(b.jv, e.jv), 1e-13);
    EXPECT_LE(relative(b.grad, e.grad), 1e-13);
    EXPECT_LE(relative(b.gram.triangularView<Eigen::Lower>().toDenseMatrix(),
                       e.gram.triangularView<Eigen::Lower>().toDenseMatrix()),
              1e-13);
  }
}

INSTANTIATE_TEST_SUITE_P(Networks, GemmBackendTest, ::testing::ValuesIn(testing::network_cases()),
                         [](const auto& info) { return testing::case_name(info.param); });

TEST(GemmBackend, AutomaticIsTheBlasUnlessOnlyThisBuildIsAvx512) {
  set_gemm_backend(GemmBackend::automatic);
  const GemmBackend resolved = gemm_backend();
#if defined(__AVX512F__)
  EXPECT_EQ(resolved, solvers::blas_core_is_avx512() ? GemmBackend::blas : GemmBackend::eigen)
      << "BLAS core " << solvers::blas_core();
#else
  EXPECT_EQ(resolved, GemmBackend::blas);
#endif
  EXPECT_EQ(to_string(GemmBackend::eigen), "eigen");
  EXPECT_EQ(to_string(GemmBackend::blas), "blas");
  EXPECT_FALSE(solvers::blas_core().empty());
}

TEST(GemmBackend, AnUnknownFisherkitGemmIsRefusedBeforeARunOrAStudyWritesAnything) {
  const test_support::ScratchFolder scratch("gemm_backend");
  const std::filesystem::path dir = scratch / "run";
  const auto r = test_support::run_program(
      "/usr/bin/env", {"FISHERKIT_GEMM=mkl", test_support::tool_path("ngdqn"), "train", "--preset",
                       "dqn", "--env", "CartPole-v0", "--episodes", "1", "--out", dir.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("FISHERKIT_GEMM=mkl: expected eigen, blas or automatic"));
  EXPECT_FALSE(std::filesystem::exists(dir));
  const auto study = test_support::run_program(
      "/usr/bin/env", {"FISHERKIT_GEMM=mkl", test_support::tool_path("bench_inversion"),
                       "--episodes", "1", "--out", dir.string()});
  EXPECT_EQ(study.exit_code, 2) << study.err;
  EXPECT_THAT(study.err, ::testing::HasSubstr("FISHERKIT_GEMM=mkl"));
  EXPECT_FALSE(std::filesystem::exists(dir));
}

}  // namespace
}  // namespace fisherkit::fisher
