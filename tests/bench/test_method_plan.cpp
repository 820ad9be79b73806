// The budget of the methods that need a p × p matrix: decided from the registry's MethodInfo
// (the input a method works from, its exact flag), never from its name, with a reason for every
// method that does not run at every compared update.
#include "fisherkit/bench/method_plan.hpp"

#include <gtest/gtest.h>

#include <string>

namespace fisherkit::bench {
namespace {

constexpr double kGib = 1024.0 * 1024.0 * 1024.0;

const MethodPlan& plan_of(const std::vector<MethodPlan>& plans, std::string_view name) {
  for (const MethodPlan& p : plans)
    if (p.method->name == name) return p;
  throw std::logic_error("no plan for " + std::string(name));
}

DenseBudget budget(double gib) {
  DenseBudget b;
  b.memory_bytes = gib * kGib;
  return b;
}

TEST(MethodPlan, EveryMethodRunsAtEveryUpdateOfTheCartPoleNet) {
  const auto plans = plan_methods(study_methods(), 450, 256, budget(1));
  ASSERT_EQ(plans.size(), study_methods().size());
  for (const MethodPlan& p : plans) {
    EXPECT_EQ(p.every, 1) << p.method->name;
    EXPECT_EQ(p.reason, "") << p.method->name;
    EXPECT_EQ(p.schedule(), "every compared update");
  }
}

TEST(MethodPlan, TheRegistrysInputsDecideWhichMethodsNeedAPxPMatrix) {
  for (Method m : study_methods()) {
    const bool dense =
        m->inputs.front() == solvers::Input::matrix || m->inputs.front() == solvers::Input::factor;
    EXPECT_EQ(needs_dense_matrix(*m), dense) << m->name;
    EXPECT_EQ(dense_bytes(*m, 1000, 100) > 0, dense) << m->name;
  }
  EXPECT_TRUE(needs_dense_matrix(solvers::method("gauss-jordan")));
  EXPECT_TRUE(needs_dense_matrix(solvers::method("cholmod")));
  EXPECT_FALSE(needs_dense_matrix(solvers::method("woodbury")));
  EXPECT_FALSE(needs_dense_matrix(solvers::method("cg")));
  // From the explicit matrix: F, its damped copy, the factor or inverse.
  EXPECT_DOUBLE_EQ(dense_bytes(solvers::method("cholesky"), 1000, 100), 3 * 1000.0 * 1000 * 8);
}

TEST(MethodPlan, AboveTheEveryUpdateSizeExactPxPMethodsRunOnEveryKthUpdate) {
  DenseBudget b = budget(8);
  b.every_update_max_params = 4000;
  b.every = 7;
  const auto plans = plan_methods(study_methods(), 4803, 384, b);
  for (const MethodPlan& p : plans) {
    if (needs_dense_matrix(*p.method)) {
      EXPECT_EQ(p.every, 7) << p.method->name;
      EXPECT_EQ(p.schedule(), "every 7th compared update");
      EXPECT_NE(p.reason.find("4,803"), std::string::npos) << p.reason;
      EXPECT_NE(p.reason.find("4,000"), std::string::npos) << p.reason;
      EXPECT_TRUE(p.runs_at(0));
      EXPECT_FALSE(p.runs_at(6));
      EXPECT_TRUE(p.runs_at(14));
    } else {
      EXPECT_EQ(p.every, 1) << p.method->name;
    }
  }
}

TEST(MethodPlan, LunarLandersNetSkipsThePxPMethodsWithTheirReasons) {
  const auto plans = plan_methods(study_methods(), 35716, 512, budget(16));
  // 3 p² doubles are 28.5 GiB: over the memory budget.
  EXPECT_TRUE(plan_of(plans, "gauss-jordan").skipped());
  EXPECT_NE(plan_of(plans, "gauss-jordan").reason.find("memory budget of 16 GiB"),
            std::string::npos)
      << plan_of(plans, "gauss-jordan").reason;
  EXPECT_NE(plan_of(plans, "cholesky").reason.find("28.5 GiB"), std::string::npos)
      << plan_of(plans, "cholesky").reason;
  // CHOLMOD's factor (9.6 GiB) fits, but one O(p³) factorisation outlasts the study.
  const MethodPlan& cholmod = plan_of(plans, "cholmod");
  EXPECT_TRUE(cholmod.skipped());
  EXPECT_EQ(cholmod.schedule(), "skipped");
  EXPECT_NE(cholmod.reason.find("35,716"), std::string::npos) << cholmod.reason;
  EXPECT_NE(cholmod.reason.find("20,000"), std::string::npos) << cholmod.reason;
  for (const char* runs : {"cg", "minres-qlp", "woodbury"}) {
    EXPECT_EQ(plan_of(plans, runs).every, 1) << runs;
    EXPECT_EQ(plan_of(plans, runs).reason, "") << runs;
  }
}

// A method the registry does not have yet: the rules follow its inputs and exact flag.
TEST(MethodPlan, AnInexactMethodOnTheExplicitMatrixIsBoundByMemoryOnly) {
  const solvers::MethodInfo info{.name = "dense-iterative",
                                 .summary = "test",
                                 .inputs = {solvers::Input::matrix},
                                 .exact = false};
  const std::vector<Method> methods{&info};
  DenseBudget b = budget(1);
  b.max_params = 100;
  b.every_update_max_params = 10;
  EXPECT_EQ(plan_methods(methods, 5000, 100, b).front().every, 1);      // 0.56 GiB fits
  const MethodPlan over = plan_methods(methods, 8000, 100, b).front();  // 1.43 GiB does not
  EXPECT_TRUE(over.skipped());
  EXPECT_NE(over.reason.find("8000 x 8000"), std::string::npos) << over.reason;
  const solvers::MethodInfo exact{
      .name = "dense-exact", .summary = "test", .inputs = {solvers::Input::factor}, .exact = true};
  EXPECT_TRUE(plan_methods({&exact}, 5000, 100, b).front().skipped());
}

TEST(MethodPlan, DenseEveryOfOneNeverThins) {
  DenseBudget b = budget(8);
  b.every_update_max_params = 100;
  b.every = 1;
  for (const MethodPlan& p : plan_methods(study_methods(), 450, 256, b)) EXPECT_EQ(p.every, 1);
}

TEST(CrossCheckPlan, RunsUpToItsSizeWithinTheMemoryBudgetAndWithTheExactPxPMethods) {
  EXPECT_EQ(plan_cross_check(450, 5000, budget(1)).every, 1);
  // Above the every-update size it keeps the exact p x p methods' updates.
  const Schedule acrobot = plan_cross_check(4803, 5000, budget(1));
  EXPECT_EQ(acrobot.every, DenseBudget{}.every);
  EXPECT_NE(acrobot.reason.find("4,803"), std::string::npos) << acrobot.reason;
  DenseBudget roomy = budget(1);
  roomy.every_update_max_params = 5000;
  EXPECT_EQ(plan_cross_check(4803, 5000, roomy).every, 1);
  const Schedule big = plan_cross_check(35716, 5000, budget(16));
  EXPECT_TRUE(big.skipped());
  EXPECT_NE(big.reason.find("35,716"), std::string::npos) << big.reason;
  EXPECT_NE(big.reason.find("5,000"), std::string::npos) << big.reason;
  const Schedule tight = plan_cross_check(4803, 5000, budget(0.25));
  EXPECT_TRUE(tight.skipped());
  EXPECT_NE(tight.reason.find("memory budget"), std::string::npos) << tight.reason;
}

TEST(DenseBudget, ZeroMemoryMeansHalfOfPhysicalMemory) {
  EXPECT_GT(physical_memory_bytes(), 0);
  EXPECT_DOUBLE_EQ(memory_budget_bytes(DenseBudget{}), physical_memory_bytes() / 2);
  DenseBudget bad;
  bad.every = 0;
  EXPECT_THROW(validate(bad), std::invalid_argument);
  bad = {};
  bad.memory_bytes = -1;
  EXPECT_THROW(validate(bad), std::invalid_argument);
}

TEST(WithCommas, GroupsThousands) {
  EXPECT_EQ(with_commas(0), "0");
  EXPECT_EQ(with_commas(450), "450");
  EXPECT_EQ(with_commas(4803), "4,803");
  EXPECT_EQ(with_commas(35716), "35,716");
  EXPECT_EQ(with_commas(1234567), "1,234,567");
  EXPECT_EQ(with_commas(-1000), "-1,000");
}

}  // namespace
}  // namespace fisherkit::bench
