// Scale invariance of the Krylov solvers: (c A) x = b and A x = c b are solved for any
// representable c whose solution is representable, as A x = b is and with the same status — not
// stopped on a sum of squares that overflowed, nor ended on one that underflowed to a false β = 0
// or a false b = 0.
#include "fisherkit/solvers/cg.hpp"
#include "fisherkit/solvers/minres_qlp.hpp"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>
#include <string>
#include <vector>

using namespace fisherkit::solvers;

namespace {

// An SPD system with a spread spectrum: diag(1..20) in a random orthogonal basis, so no Krylov
// step ends early on an eigenvector.
struct System {
  Matrix a;
  Vector b;
  Vector x;  // the exact solution
};

System make_system() {
  const int n = 20;
  Matrix g(n, n);  // any well-conditioned matrix: its QR factor is the basis
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) g(i, j) = std::sin(1.0 + 3.0 * i + 7.0 * j * j);
  const Matrix q = Eigen::HouseholderQR<Matrix>(g).householderQ();
  Vector eig(n);
  for (int i = 0; i < n; ++i) eig[i] = 1.0 + i;
  System s;
  s.a = q * eig.asDiagonal() * q.transpose();
  s.a = 0.5 * (s.a + s.a.transpose());
  s.b = Vector::LinSpaced(n, -1.0, 1.0);
  s.x = s.a.ldlt().solve(s.b);
  return s;
}

struct Scaling {
  const char* name;
  double a_scale;  // solve (a_scale A) x = b_scale b: x = (b_scale / a_scale) x₁
  double b_scale;
  bool preconditioned;
};

std::string scaling_name(const ::testing::TestParamInfo<Scaling>& info) {
  return info.param.name;
}

class KrylovScaling : public ::testing::TestWithParam<Scaling> {};

// The parameter's scaled system, its exact solution, and a Jacobi preconditioner from the scaled
// matrix's diagonal when asked. Norms are stableNorm: at these scales norm() over- or underflows.
struct ScaledCase {
  Matrix a;
  Vector b, x, inverse_diagonal;

  explicit ScaledCase(const Scaling& c) {
    const System s = make_system();
    a = c.a_scale * s.a;
    b = c.b_scale * s.b;
    x = (c.b_scale / c.a_scale) * s.x;
    inverse_diagonal = a.diagonal().cwiseInverse();
  }

  template <class Options>
  Options options(bool preconditioned) const {
    Options o;
    o.rtol = 1e-12;
    if (preconditioned)
      o.preconditioner = [this](ConstVectorRef r, VectorRef z) {
        z = inverse_diagonal.cwiseProduct(r);
      };
    return o;
  }

  void expect_solution(const SolveResult& r) const {
    EXPECT_GT(r.stats.iterations, 1);
    EXPECT_LE((r.x - x).stableNorm(), 1e-10 * x.stableNorm());
    EXPECT_NEAR(r.stats.xnorm / x.stableNorm(), 1.0, 1e-8);
    EXPECT_LE(r.stats.true_residual_norm, 1e-10 * b.stableNorm());
  }
};

TEST_P(KrylovScaling, MinresQlpSolvesTheScaledSystemAsTheUnscaledOne) {
  const ScaledCase t(GetParam());
  const SolveResult r =
      minres_qlp(make_operator(t.a), t.b, t.options<MinresQlpOptions>(GetParam().preconditioned));
  ASSERT_TRUE(r.ok()) << r.message;
  t.expect_solution(r);
}

TEST_P(KrylovScaling, CgSolvesTheScaledSystemAsTheUnscaledOne) {
  const ScaledCase t(GetParam());
  auto o = t.options<CgOptions>(GetParam().preconditioned);
  o.record_history = true;
  const SolveResult r = cg(make_operator(t.a), t.b, o);
  ASSERT_EQ(r.status, Status::solved_rtol) << r.message;
  t.expect_solution(r);
  ASSERT_FALSE(r.stats.residual_history.empty());
  EXPECT_DOUBLE_EQ(r.stats.residual_history.front(), t.b.stableNorm());  // at b's own scale
}

INSTANTIATE_TEST_SUITE_P(Scales, KrylovScaling,
                         ::testing::Values(Scaling{"unscaled", 1, 1, false},
                                           Scaling{"A_times_1e170", 1e170, 1, false},
                                           Scaling{"A_times_1e300", 1e300, 1, false},
                                           Scaling{"A_times_1e_minus_170", 1e-170, 1, false},
                                           Scaling{"A_times_1e_minus_300", 1e-300, 1, false},
                                           Scaling{"b_times_1e200", 1, 1e200, false},
                                           Scaling{"b_times_1e_minus_200", 1, 1e-200, false},
                                           Scaling{"b_times_1e_minus_300", 1, 1e-300, false},
                                           Scaling{"A_times_1e170_jacobi", 1e170, 1, true},
                                           Scaling{"A_times_1e_minus_170_jacobi", 1e-170, 1, true},
                                           Scaling{"b_times_1e200_jacobi", 1, 1e200, true},
                                           Scaling{"b_times_1e_minus_200_jacobi", 1, 1e-200, true}),
                         scaling_name);

TEST(KrylovScaling, ACallbackSeesTheUnscaledIterate) {
  const System s = make_system();
  const Vector b = 1e-200 * s.b;
  CgOptions o;
  o.rtol = 1e-12;
  std::vector<double> xnorms;
  o.callback = [&](const IterationInfo& info) {
    xnorms.push_back(info.x.stableNorm() / info.xnorm);
    return false;
  };
  const SolveResult r = cg(make_operator(s.a), b, o);
  ASSERT_EQ(r.status, Status::solved_rtol) << r.message;
  ASSERT_FALSE(xnorms.empty());
  for (double ratio : xnorms) EXPECT_NEAR(ratio, 1.0, 1e-12);
  EXPECT_LE((r.x - 1e-200 * s.x).stableNorm(), 1e-10 * 1e-200 * s.x.stableNorm());
}

}  // namespace
