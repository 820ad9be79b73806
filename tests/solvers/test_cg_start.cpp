// CG's test before the first iteration names what met it (issue 10): the warm start x0, or x = 0
// when rtol ≥ 1 and no x0 is given (b itself meets ‖r‖ ≤ rtol ‖b‖).
#include "fisherkit/solvers/cg.hpp"

#include "krylov_test_problems.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

TEST(CgStart, RtolAtLeastOneWithoutX0IsMetByXZero) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(20, 1.0, 4.0), 7);
  const Vector b = random_vector(20, 8);
  for (double rtol : {1.0, 2.5}) {
    CgOptions opt;
    opt.rtol = rtol;
    const SolveResult r = cg(make_operator(a), b, opt);
    EXPECT_EQ(r.status, Status::solved_rtol);
    EXPECT_EQ(r.stats.iterations, 0);
    EXPECT_TRUE(r.x.isZero(0.0));
    EXPECT_EQ(r.message,
              "x = 0 already satisfies ||b - (A + dI) x|| <= rtol ||b|| (rtol >= 1: b itself meets "
              "the test)");
    EXPECT_EQ(r.message.find("warm start"), std::string::npos);
    EXPECT_DOUBLE_EQ(r.stats.true_residual_norm, b.norm());
  }
}

TEST(CgStart, AWarmStartThatMeetsTheTestSaysSo) {
  const Matrix a = symmetric_with_spectrum(Vector::LinSpaced(20, 1.0, 4.0), 7);
  const Vector b = random_vector(20, 8);
  CgOptions opt;
  opt.rtol = 1.5;
  opt.x0 = Vector::Constant(20, 1e-3);
  const SolveResult r = cg(make_operator(a), b, opt);
  EXPECT_EQ(r.status, Status::solved_rtol);
  EXPECT_EQ(r.message, "the warm start x0 already satisfies ||b - (A + dI) x0|| <= rtol ||b||");
  // Below 1 without x0 the iterations run.
  opt.x0.resize(0);
  opt.rtol = 0.999;
  EXPECT_GT(cg(make_operator(a), b, opt).stats.iterations, 0);
}

}  // namespace
