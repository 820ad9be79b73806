// MINRES-QLP on singular systems (issue 10, part 1): the square_inconsistent counterexamples, and a
// property over many random singular systems — MINRES-QLP and the eigendecomposition path either
// return x = pinv(A) b to 1e-6 with a least-squares status (or a solved status when b is in the
// range to rtol), or a status with ok() == false; never ok() with a wrong x.
#include "fisherkit/solvers/minres_qlp.hpp"
#include "fisherkit/solvers/symmetric_eigen.hpp"

#include "krylov_test_problems.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

bool least_squares(Status s) {
  return s == Status::least_squares_rtol || s == Status::least_squares_eps;
}
bool solved(Status s) {
  return s == Status::solved_rtol || s == Status::solved_eps;
}

// ---- the counterexamples
// --------------------------------------------------------------------------- A = diag(0, d, …, d)
// (Krylov.jl's square_inconsistent for d = 1), optionally rotated to QᵀAQ, and b = ones or [1e-3,
// 1, …, 1] (rotated alike). The Krylov space is exhausted after two iterations with β₃ and |γ₂| at
// rounding level; the solver used to step ~1e15 along the null vector (xnorm_limit, or a
// least-squares status with x[0] ≈ 4.75e5 for b₀ = 1e-3).

struct Counterexample {
  int n;
  double d;
  bool rotated;
  double b0;
};

class SquareInconsistent : public ::testing::TestWithParam<Counterexample> {};

TEST_P(SquareInconsistent, GivesTheMinimumLengthSolutionAtEveryRtol) {
  const Counterexample c = GetParam();
  Vector diag = Vector::Constant(c.n, c.d);
  diag[0] = 0;
  Matrix a = diag.asDiagonal();
  Vector b = Vector::Ones(c.n);
  b[0] = c.b0;
  Vector xstar = b / c.d;  // pinv(A) b
  xstar[0] = 0;
  if (c.rotated) {
    const Matrix q = random_orthogonal(c.n, 100 + c.n);
    a = (q.transpose() * a * q).eval();
    a = (0.5 * (a + a.transpose())).eval();
    b = q.transpose() * b;
    xstar = q.transpose() * xstar;
  }
  for (double rtol : {1e-4, 1e-6, 1e-8, 1e-10, 1e-12}) {
    SCOPED_TRACE("rtol " + std::to_string(rtol));
    MinresQlpOptions opt;
    opt.rtol = rtol;
    const SolveResult r = minres_qlp(make_operator(a), b, opt);
    const Vector res = b - a * r.x;
    if (std::abs(c.b0) <= rtol * (c.d * xstar.norm() + b.norm())) {
      // b is in the range to rtol (the relres test): the first iterates are solutions already.
      EXPECT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
      EXPECT_LE(relative_error(r.x, xstar), 10 * rtol);
      continue;
    }
    EXPECT_TRUE(least_squares(r.status)) << to_string(r.status) << ": " << r.message;
    EXPECT_LE(relative_error(r.x, xstar), 1e-12) << r.x.transpose();
    // test_minres_qlp.jl, "Singular inconsistent system": ‖Aᵀr‖ / ‖Aᵀb‖ ≤ 1e-6.
    EXPECT_LE((a * res).norm() / (a * b).norm(), 1e-6);
    EXPECT_LE(r.stats.iterations, 3);
  }
}

std::vector<Counterexample> counterexamples() {
  std::vector<Counterexample> out;
  for (int n : {2, 3, 5, 10, 20, 100})
    for (double d : {1.0, 2.0})
      for (bool rotated : {false, true})
        for (double b0 : {1.0, 1e-3}) out.push_back({n, d, rotated, b0});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Issue10, SquareInconsistent, ::testing::ValuesIn(counterexamples()),
                         [](const auto& info) {
                           const Counterexample& c = info.param;
                           char name[64];
                           std::snprintf(name, sizeof name, "n%d_d%d_%s_%s", c.n,
                                         static_cast<int>(c.d), c.rotated ? "rotated" : "diagonal",
                                         c.b0 == 1.0 ? "ones" : "b0small");
                           return std::string(name);
                         });

// Issue 10's two examples (n = 10), checked entry by entry.
TEST(SquareInconsistent, IssueTenExamplesExactly) {
  Vector diag = Vector::Ones(10);
  diag[0] = 0;
  const Matrix a = diag.asDiagonal();
  Vector expected = Vector::Ones(10);
  expected[0] = 0;
  SolveResult r = minres_qlp(make_operator(a), Vector::Ones(10));
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_LE((r.x - expected).cwiseAbs().maxCoeff(), 1e-15);
  Vector b = Vector::Ones(10);
  b[0] = 1e-3;
  MinresQlpOptions opt;
  opt.rtol = 1e-10;
  r = minres_qlp(make_operator(a), b, opt);
  EXPECT_TRUE(least_squares(r.status)) << r.message;
  EXPECT_LE(std::abs(r.x[0]), 1e-15);
  EXPECT_LE((r.x - expected).norm(), 1e-14);
}

// ---- the property
// ----------------------------------------------------------------------------------

struct SingularSystem {
  Matrix a;
  Vector b, xstar;
  double null_norm = 0;  // ‖b_N‖, the part of b in the null space
  double fraction = 0;   // ‖b_N‖ / ‖b_R‖
  double anorm = 0;      // ‖A‖₂
  std::string describe;
};

// A seeded random singular system: n in [2, 300] (log-uniform; trials 0 and 1 take n = 2 and
// 300), nullity 1..n/3, PSD or indefinite, the nonzero eigenvalues spread over [1e-2, 1], a
// handful of distinct values, or clustered in [0.5, 1], times a scale 10^U(−3, 3); rotated by a
// random orthogonal Q (85 %) or left diagonal; b = b_R + b_N with ‖b_N‖ = 10^U(−12, 0) ‖b_R‖.
SingularSystem random_singular_system(int trial) {
  std::mt19937_64 rng(0x51e6a1a2ULL * 1000003ULL + static_cast<std::uint64_t>(trial));
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> normal;
  int n = 2 + static_cast<int>(std::pow(299.0, uni(rng)) - 0.5);
  if (trial == 0) n = 2;
  if (trial == 1) n = 300;
  n = std::clamp(n, 2, 300);
  const int nullity = 1 + static_cast<int>(uni(rng) * std::max(1, n / 3));
  const int rank = std::max(1, n - std::min(nullity, n - 1));
  const bool indefinite = uni(rng) < 0.5;
  const int kind = static_cast<int>(uni(rng) * 3);
  const double scale = std::pow(10.0, -3 + 6 * uni(rng));
  Vector lam = Vector::Zero(n);
  for (int i = 0; i < rank; ++i) {
    double m = kind == 0   ? std::pow(1e-2, uni(rng))
               : kind == 1 ? 1.0 / (1 + static_cast<int>(uni(rng) * 4))
                           : std::pow(0.5, uni(rng));
    lam[i] = (indefinite && uni(rng) < 0.4 ? -m : m) * scale;
  }
  const bool rotated = uni(rng) < 0.85;
  Matrix q = Matrix::Identity(n, n);
  if (rotated) {
    Matrix g(n, n);
    for (auto& v : g.reshaped()) v = normal(rng);
    q = Eigen::HouseholderQR<Matrix>(g).householderQ() * Matrix::Identity(n, n);
  }
  Vector cr = Vector::Zero(n), cn = Vector::Zero(n);
  for (int i = 0; i < rank; ++i) cr[i] = normal(rng);
  for (int i = rank; i < n; ++i) cn[i] = normal(rng);
  const double fraction = std::pow(10.0, -12 * uni(rng));
  cn *= fraction * cr.norm() / cn.norm();
  SingularSystem s;
  s.a = q * lam.asDiagonal() * q.transpose();
  s.a = (0.5 * (s.a + s.a.transpose())).eval();
  s.b = q * (cr + cn);
  Vector cx = Vector::Zero(n);
  for (int i = 0; i < rank; ++i) cx[i] = cr[i] / lam[i];
  s.xstar = q * cx;
  s.null_norm = cn.norm();
  s.fraction = fraction;
  s.anorm = lam.cwiseAbs().maxCoeff();
  char text[160];
  std::snprintf(text, sizeof text,
                "trial %d: n %d rank %d %s kind %d %s scale %.1e null fraction %.1e", trial, n,
                rank, indefinite ? "indefinite" : "PSD", kind, rotated ? "rotated" : "diagonal",
                scale, fraction);
  s.describe = text;
  return s;
}

// ok() ⇒ ‖x − pinv(A) b‖ ≤ 1e-6 ‖pinv(A) b‖ and the status fits: a least-squares one, or a solved
// one when b is in the range to the tolerance (‖b_N‖ ≤ rtol (‖A‖ ‖x*‖ + ‖b‖), the relres test).
// Returns whether the result was ok().
bool check_property(const SingularSystem& s, const SolveResult& r, double rtol,
                    const char* solver) {
  SCOPED_TRACE(std::string(solver) + ", " + s.describe + ": " + std::string(to_string(r.status)) +
               " (" + r.message + ")");
  if (!r.ok()) return false;
  EXPECT_LE(relative_error(r.x, s.xstar), 1e-6);
  const bool consistent = s.null_norm <= rtol * (s.anorm * s.xstar.norm() + s.b.norm());
  EXPECT_TRUE(least_squares(r.status) || (consistent && solved(r.status)));
  return true;
}

// 400 systems, each solved by MINRES-QLP at the default rtol (1e-10) and at 1e-12, and by
// eigen_solve: 1,200 checks. (At a loose rtol a solved status only bounds the backward error,
// and the forward error of x can exceed 1e-6 by the condition of the range part; the property is
// about the minimum length, so it is stated at tight tolerances.)
TEST(SingularProperty, NeverOkWithAWrongX) {
  constexpr int kTrials = 400;
  int minres_ok = 0, minres_runs = 0, eigen_ok = 0;
  for (int t = 0; t < kTrials; ++t) {
    const SingularSystem s = random_singular_system(t);
    for (double rtol : {1e-10, 1e-12}) {
      MinresQlpOptions opt;
      opt.rtol = rtol;
      minres_ok += check_property(s, minres_qlp(make_operator(s.a), s.b, opt), rtol, "minres_qlp");
      ++minres_runs;
    }
    const SolveResult e = eigen_solve(s.a, s.b);
    eigen_ok += check_property(s, e, 1e-10, "eigen_solve");
    EXPECT_TRUE(e.ok()) << s.describe << ": " << e.message;
  }
  std::printf("[property] minres_qlp ok on %d of %d solves, eigen_solve on %d of %d systems\n",
              minres_ok, minres_runs, eigen_ok, kTrials);
  // Not vacuous: most solves do return the minimum-length solution.
  EXPECT_GE(minres_ok, minres_runs / 2);
}

// The systems cover what the property claims: n from 2 to 300, null fractions from 1e-12 to 1.
TEST(SingularProperty, GeneratorCoversTheRange) {
  int smallest = 1000, largest = 0;
  double min_fraction = 1, max_fraction = 0;
  for (int t = 0; t < 400; t += 7) {
    const SingularSystem s = random_singular_system(t);
    smallest = std::min<int>(smallest, static_cast<int>(s.a.rows()));
    largest = std::max<int>(largest, static_cast<int>(s.a.rows()));
    min_fraction = std::min(min_fraction, s.fraction);
    max_fraction = std::max(max_fraction, s.fraction);
  }
  EXPECT_EQ(random_singular_system(0).a.rows(), 2);
  EXPECT_EQ(random_singular_system(1).a.rows(), 300);
  EXPECT_LE(smallest, 3);
  EXPECT_GE(largest, 150);
  EXPECT_LE(min_fraction, 1e-10);
  EXPECT_GE(max_fraction, 0.1);
}

}  // namespace
