// The method registry: every method is registered once, named, described and buildable, and every
// method solves the same system from every source that provides what it needs.
#include "exact_problems.hpp"
#include "fisherkit/solvers/method_registry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

namespace fisherkit::solvers {
namespace {

using testing::fisher_matrix;
using ::testing::HasSubstr;
using testing::random_matrix;
using testing::random_vector;
using testing::relative_error;

TEST(MethodRegistry, ListsEveryMethodOnceWithWhatItNeeds) {
  std::set<std::string> names;
  for (const MethodInfo* m : methods()) {
    SCOPED_TRACE(std::string(m->name));
    EXPECT_TRUE(names.insert(std::string(m->name)).second) << "registered twice";
    EXPECT_FALSE(m->summary.empty());
    EXPECT_FALSE(m->inputs.empty());
    ASSERT_NE(m->make, nullptr);
    EXPECT_EQ(&m->make(MethodSettings{})->info(), m);
    EXPECT_EQ(find_method(m->name), m);
    EXPECT_EQ(&method(m->name), m);
  }
  // The names bench_inversion, per_update.csv and config.json have always used.
  for (const char* n : {"minres-qlp", "cg", "gauss-jordan", "cholesky", "cholmod", "woodbury"})
    EXPECT_TRUE(names.count(n)) << n;
  // And the methods added since, in the order tables list them.
  EXPECT_EQ(method_names(),
            (std::vector<std::string>{"minres-qlp", "cg", "minres-qlp-jacobi", "cg-jacobi", "kfac",
                                      "gauss-jordan", "lapack-inverse", "cholesky", "cholmod",
                                      "woodbury", "eigen"}));
  EXPECT_EQ(method_names().size(), methods().size());
}

TEST(MethodRegistry, OnlyTheKrylovMethodsAreIterativeAndOnlyKfacIsApproximate) {
  for (const MethodInfo* m : methods()) {
    const bool plain = m->name == "minres-qlp" || m->name == "cg";
    const bool jacobi = m->name == "minres-qlp-jacobi" || m->name == "cg-jacobi";
    const bool kfac = m->name == "kfac";
    EXPECT_EQ(m->iterative(), plain || jacobi) << m->name;
    EXPECT_EQ(m->approximate, kfac) << m->name;
    EXPECT_EQ(!m->exact, plain || jacobi || kfac) << m->name;
    // The preconditioned methods need A's diagonal besides the products.
    EXPECT_EQ(m->matrix_free(), plain) << m->name;
    EXPECT_EQ(m->accepts(Input::diagonal), jacobi) << m->name;
  }
}

TEST(MethodRegistry, AnUnknownNameIsRefusedNamingTheKnownOnes) {
  EXPECT_EQ(find_method("lu"), nullptr);
  try {
    method("lu");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("'lu'"));
    EXPECT_THAT(e.what(), HasSubstr(method_list()));
  }
}

TEST(MethodRegistry, AMethodIsRefusedASystemThatLacksWhatItNeeds) {
  const Matrix a = fisher_matrix(random_matrix(8, 5, 1), 0.125, 1.0);
  MatrixSystem system(a);
  const Vector b = random_vector(5, 2);
  SolveResult r;
  try {
    make_method("woodbury", {})->solve(system, b, 1.0, r);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("woodbury"));
    EXPECT_THAT(e.what(), HasSubstr(std::string(to_string(Input::gram))));
  }
}

// Every method on (s JᵀJ + d I) x = b, with J of 12 × 9, from an explicit J and from the explicit
// matrix where that gives one of the method's inputs, against the dense solution.
struct Case {
  const MethodInfo* method;
  bool from_factor;
};

// Whether a case's source gives one of the method's inputs: an explicit J gives every input, an
// explicit matrix products and itself (woodbury, which needs J, cannot work from it).
bool source_gives_an_input(const MethodInfo& m, bool from_factor) {
  static const Matrix one = Matrix::Identity(1, 1);
  const FactorSystem factor(one);
  const MatrixSystem matrix(one);
  const SystemSource& source = from_factor ? static_cast<const SystemSource&>(factor) : matrix;
  for (Input i : m.inputs)
    if (source.provides(i)) return true;
  return false;
}

class EveryMethod : public ::testing::TestWithParam<Case> {};

TEST_P(EveryMethod, SolvesTheDampedSystemFromEachSourceItAccepts) {
  const Case c = GetParam();
  const Matrix j = random_matrix(12, 9, 3);
  const double d = 0.5;
  const Matrix a = fisher_matrix(j, 1.0 / 12.0, 0);
  const Vector b = random_vector(9, 4);
  Matrix shifted = a;
  shifted.diagonal().array() += d;
  const Vector reference = shifted.ldlt().solve(b);

  FactorSystem factor(j);
  MatrixSystem matrix(a);
  SystemSource& source = c.from_factor ? static_cast<SystemSource&>(factor) : matrix;

  MethodSettings settings;
  settings.rtol = 1e-12;
  auto solver = c.method->make(settings);
  SolveResult first, again;
  solver->solve(source, b, d, first);
  ASSERT_TRUE(first.ok()) << to_string(first.status) << ": " << first.message;
  EXPECT_LT(relative_error(first.x, reference), c.method->exact ? 1e-12 : 1e-8);
  EXPECT_GE(first.stats.seconds, 0);
  // A reused object (workspaces, CHOLMOD's analysis) gives the same bits as its first solve.
  solver->solve(source, b, d, again);
  EXPECT_EQ(again.status, first.status);
  EXPECT_TRUE(again.x == first.x);
}

// The combinations whose source gives none of the method's inputs are left out: they are not
// solves (the method refuses them, as the test below checks).
std::vector<Case> every_case() {
  std::vector<Case> cases;
  for (const MethodInfo* m : methods())
    for (bool f : {true, false})
      if (source_gives_an_input(*m, f)) cases.push_back({m, f});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryMethod, ::testing::ValuesIn(every_case()),
                         [](const auto& info) {
                           std::string name(info.param.method->name);
                           for (char& ch : name)
                             if (ch == '-') ch = '_';
                           return name + (info.param.from_factor ? "_from_factor" : "_from_matrix");
                         });

// Every method is solved from an explicit J; one that an explicit matrix cannot serve refuses it
// with std::invalid_argument naming the method, before it solves anything.
TEST(MethodRegistry, ASourceGivingNoneOfAMethodsInputsIsRefused) {
  const Matrix j = random_matrix(12, 9, 3);
  const Matrix a = fisher_matrix(j, 1.0 / 12.0, 0);
  const Vector b = random_vector(9, 4);
  ASSERT_NE(find_method("woodbury"), nullptr);
  EXPECT_FALSE(source_gives_an_input(*find_method("woodbury"), false));
  for (const MethodInfo* m : methods()) {
    SCOPED_TRACE(std::string(m->name));
    // An explicit J serves every method but those that need a network's layer factors (kfac).
    if (!m->accepts(Input::kronecker)) {
      EXPECT_TRUE(source_gives_an_input(*m, true));
    }
    if (source_gives_an_input(*m, false)) continue;
    MatrixSystem matrix(a);
    SolveResult r;
    try {
      m->make(MethodSettings{})->solve(matrix, b, 0.5, r);
      ADD_FAILURE() << "solved from a source that gives none of its inputs";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("the " + std::string(m->name) + " method needs"));
    }
  }
}

TEST(KrylovSettings, RangesComeFromTheTable) {
  EXPECT_NO_THROW(validate(KrylovSettings{}));
  try {
    validate(KrylovSettings{1.5, 0});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("rtol must be in (0, 1)"));
    EXPECT_THAT(e.what(), HasSubstr("maxit must be >= 1"));
  }
  EXPECT_THROW(validate(KrylovSettings{std::nan(""), 3}), std::invalid_argument);
  const MethodSettings s = MethodSettings::from({1e-3, 7});
  EXPECT_EQ(s.rtol, 1e-3);
  EXPECT_EQ(s.maxit, 7);
  EXPECT_FALSE(s.verify_at_exit);
}

}  // namespace
}  // namespace fisherkit::solvers
