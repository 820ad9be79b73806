// Repeated Krylov solves with a reused workspace and result allocate nothing: global operator new
// is replaced in this executable and counted around the second and later solves, and Eigen's own
// heap allocations (malloc, not new) are caught with EIGEN_RUNTIME_NO_MALLOC.
#include "fisherkit/test_support/allocation_counter.hpp"

#include <atomic>

namespace {
std::atomic<long> g_eigen_assert_failures{0};
}  // namespace

// Every Eigen assertion (malloc while forbidden included) is counted rather than aborting.
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)                  \
  do {                                   \
    if (!(x)) ++g_eigen_assert_failures; \
  } while (false)

#include "fisherkit/solvers/cg.hpp"
#include "fisherkit/solvers/minres_qlp.hpp"

#include "krylov_test_problems.hpp"

#include <gtest/gtest.h>

using fisherkit::test_support::AllocationWatch;
using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;

namespace {

struct Fixture {
  Matrix a = symmetric_with_spectrum(Vector::LinSpaced(80, 0.2, 6.0), 1);
  Vector b = random_vector(80, 2);
  Vector inv_diag = a.diagonal().cwiseInverse();
};

TEST(KrylovAllocations, MinresQlpReusingWorkspaceAndResultAllocatesNothing) {
  const Fixture f;
  const auto op = make_operator(f.a);
  MinresQlpOptions opt;
  opt.record_history = true;
  opt.callback = [](const IterationInfo& info) { return info.iteration > 1000; };
  opt.preconditioner = [&](ConstVectorRef r, VectorRef z) { z = f.inv_diag.cwiseProduct(r); };
  MinresQlpWorkspace ws;
  SolveResult result;
  minres_qlp(op, f.b, opt, ws, result);  // warm-up: sizes the workspace and the result
  const AllocationWatch watch;
  const long eigen_before = g_eigen_assert_failures.load();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i < 3; ++i) minres_qlp(op, f.b, opt, ws, result);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(watch.news(), 0);
  EXPECT_EQ(g_eigen_assert_failures.load() - eigen_before, 0);
  EXPECT_TRUE(result.ok());
}

TEST(KrylovAllocations, CgReusingWorkspaceAndResultAllocatesNothing) {
  const Fixture f;
  const auto op = make_operator(f.a);
  CgOptions opt;
  opt.record_history = true;
  opt.x0 = Vector::Zero(80);
  CgWorkspace ws;
  SolveResult result;
  cg(op, f.b, opt, ws, result);
  const AllocationWatch watch;
  const long eigen_before = g_eigen_assert_failures.load();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i < 3; ++i) cg(op, f.b, opt, ws, result);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(watch.news(), 0);
  EXPECT_EQ(g_eigen_assert_failures.load() - eigen_before, 0);
  EXPECT_EQ(result.status, Status::solved_rtol);
}

}  // namespace

// The counters themselves work: a fresh solve (new workspace, new result) does allocate.
TEST(KrylovAllocations, TheCountersSeeAFreshSolveAllocate) {
  const Fixture f;
  const AllocationWatch watch;
  const long eigen_before = g_eigen_assert_failures.load();
  Eigen::internal::set_is_malloc_allowed(false);
  const SolveResult r = minres_qlp(make_operator(f.a), f.b);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(watch.news() + g_eigen_assert_failures.load() - eigen_before, 0);
  EXPECT_TRUE(r.ok());
}
