// fisher_solve end to end: exit codes 0 / 1 / 2, outputs that round-trip, the summary's keys, and a
// message on stderr for every kind of bad input.
#include "fisherkit/solvers/matrix_market.hpp"

#include "exact_problems.hpp"
#include "fisherkit/test_support/run_tool.hpp"

#include "fisherkit/solvers/method_registry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using namespace fisherkit::solvers;
using namespace fisherkit::solvers::testing;
using ::testing::HasSubstr;

namespace {

using fisherkit::test_support::read_file;
using fisherkit::test_support::ToolRun;

class FisherSolve : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string golden(const std::string& c, const std::string& file) {
    return kGoldenSolvers + c + "/" + file;
  }

  static ToolRun run(const std::string& arguments) {
    return fisherkit::test_support::run_tool("fisher_solve",
                                             fisherkit::test_support::words(arguments));
  }

  fisherkit::test_support::ScratchFolder dir_{"fisher_solve"};
};

TEST_F(FisherSolve, SolvesAGoldenSystemWithEverySolverAndWritesARoundTrippingX) {
  const std::string c = "c01_spd_well_n50";
  const Vector xstar = read_matrix_market_vector(golden(c, "x.mtx"));
  for (const char* solver : {"minres-qlp", "cg", "minres-qlp-jacobi", "cg-jacobi", "cholesky",
                             "gauss-jordan", "lapack-inverse", "cholmod", "eigen"}) {
    SCOPED_TRACE(solver);
    const auto r =
        run("--matrix " + golden(c, "A.mtx") + " --rhs " + golden(c, "b.mtx") + " --solver " +
            solver + " --rtol 1e-12 --out " + path("x.mtx") + " --summary " + path("s.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.err, HasSubstr("solved_rtol"));
    const Vector x = read_matrix_market_vector(path("x.mtx"));
    EXPECT_LE(relative_error(x, xstar), 1e-9);
    const std::string summary = read_file(path("s.json"));
    for (const char* key :
         {"\"solver\"", "\"status\"", "\"iterations\"", "\"operator_applications\"",
          "\"residual_norm\"", "\"seconds\"", "\"message\""}) {
      EXPECT_THAT(summary, HasSubstr(key));
    }
    EXPECT_THAT(summary, HasSubstr(std::string("\"solver\": \"") + solver + "\""));
  }
}

TEST_F(FisherSolve, WritesTheSolutionWithRoundTripPrecision) {
  const std::string c = "c01_spd_well_n50";
  ASSERT_EQ(run("--matrix " + golden(c, "A.mtx") + " --rhs " + golden(c, "b.mtx") +
                " --solver cholesky --out " + path("x.mtx"))
                .exit_code,
            0);
  const Vector x = read_matrix_market_vector(path("x.mtx"));
  write_matrix_market_vector(path("y.mtx"), x);
  EXPECT_EQ(read_matrix_market_vector(path("y.mtx")), x);
  EXPECT_THAT(read_file(path("x.mtx")), HasSubstr("%%MatrixMarket matrix array real general"));
}

TEST_F(FisherSolve, WoodburyFromTheFactorWithDamping) {
  const std::string c = "c02_fisher_damped";
  const auto r = run("--factor " + golden(c, "J.mtx") + " --rhs " + golden(c, "b.mtx") +
                     " --solver woodbury --damping 1e-4 --out " + path("x.mtx") + " --summary " +
                     path("s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LE(relative_error(read_matrix_market_vector(path("x.mtx")),
                           read_matrix_market_vector(golden(c, "x.mtx"))),
            1e-8);
  EXPECT_THAT(read_file(path("s.json")), HasSubstr("\"status\": \"solved_rtol\""));
}

TEST_F(FisherSolve, EveryRegisteredMethodIsASolverChoice) {
  // A method added to the registry is a --solver choice with no change to the tool.
  const auto help = run("--help");
  for (const std::string& name : method_names()) EXPECT_THAT(help.out, HasSubstr(name));
}

TEST_F(FisherSolve, MinresQlpLimitsAreOptionsRecordedInTheSummary) {
  const std::string c = "c01_spd_well_n50";
  const std::string args = "--matrix " + golden(c, "A.mtx") + " --rhs " + golden(c, "b.mtx") +
                           " --out " + path("x.mtx") + " --summary " + path("s.json");
  const auto r = run(args + " --solver minres-qlp --maxxnorm 1e20 --acondlim 1e18 --trancond 1e6");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string summary = read_file(path("s.json"));
  EXPECT_THAT(summary, HasSubstr("\"maxxnorm\": 1e+20"));
  EXPECT_THAT(summary, HasSubstr("\"acondlim\": 1e+18"));
  EXPECT_THAT(summary, HasSubstr("\"trancond\": 1000000.0"));
  // A limit small enough to bind is honoured: this system's condition estimate passes 2.
  const auto limited = run(args + " --solver minres-qlp --acondlim 2");
  EXPECT_EQ(limited.exit_code, 1) << limited.err;
  EXPECT_THAT(limited.err, HasSubstr("acond_limit"));
  fs::remove(path("x.mtx"));
  const auto cg = run(args + " --solver cg --maxxnorm 1e20");
  EXPECT_EQ(cg.exit_code, 2) << cg.err;
  EXPECT_THAT(cg.err, HasSubstr("minres-qlp and minres-qlp-jacobi only"));
  EXPECT_FALSE(fs::exists(path("x.mtx")));
}

TEST_F(FisherSolve, ASingularMatrixGivesExitOneAndNoX) {
  const std::string c = "c03_fisher_singular_consistent";
  for (const char* solver : {"cholesky", "gauss-jordan", "lapack-inverse", "cholmod"}) {
    SCOPED_TRACE(solver);
    const auto r =
        run("--matrix " + golden(c, "A.mtx") + " --rhs " + golden(c, "b.mtx") + " --solver " +
            solver + " --out " + path("x.mtx") + " --summary " + path("s.json"));
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr("no solution"));
    EXPECT_FALSE(fs::exists(path("x.mtx")));
    EXPECT_THAT(read_file(path("s.json")), HasSubstr("\"found_solution\": false"));
  }
}

TEST_F(FisherSolve, TheMinimumLengthSolutionOfASingularSystemIsASolution) {
  const std::string c = "c06_neumann_laplacian_n500";
  const auto r = run("--matrix " + golden(c, "A.mtx") + " --rhs " + golden(c, "b.mtx") +
                     " --solver eigen --out " + path("x.mtx"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LE(relative_error(read_matrix_market_vector(path("x.mtx")),
                           read_matrix_market_vector(golden(c, "x.mtx"))),
            1e-6);
}

TEST_F(FisherSolve, AnIterationCapGivesExitOne) {
  const std::string c = "c06_neumann_laplacian_n500";
  const auto r = run("--matrix " + golden(c, "A.mtx") + " --rhs " + golden(c, "b.mtx") +
                     " --solver cg --maxit 3 --out " + path("x.mtx"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("max_iterations"));
}

TEST_F(FisherSolve, AWarmStartWithTheExactSolutionNeedsNoIterations) {
  const std::string c = "c01_spd_well_n50";
  const auto r = run("--matrix " + golden(c, "A.mtx") + " --rhs " + golden(c, "b.mtx") +
                     " --solver minres-qlp --rtol 1e-8 --x0 " + golden(c, "x.mtx") + " --out " +
                     path("x.mtx") + " --summary " + path("s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(read_file(path("s.json")), HasSubstr("\"iterations\": 0"));
}

TEST_F(FisherSolve, NanInTheMatrixIsBadInputWithExitTwo) {
  const std::string c = "c10a_nan_in_A";
  for (const char* solver : {"minres-qlp", "cg", "minres-qlp-jacobi", "cg-jacobi", "cholesky",
                             "gauss-jordan", "lapack-inverse", "cholmod", "eigen"}) {
    SCOPED_TRACE(solver);
    const auto r = run("--matrix " + golden(c, "A.mtx") + " --rhs " + golden(c, "b.mtx") +
                       " --solver " + solver + " --out " + path("x.mtx"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_THAT(r.err, HasSubstr("bad input"));
    EXPECT_FALSE(fs::exists(path("x.mtx")));
  }
}

TEST_F(FisherSolve, BadOptionsAndFilesGiveExitTwoWithAMessage) {
  const std::string a = golden("c01_spd_well_n50", "A.mtx");
  const std::string b = golden("c01_spd_well_n50", "b.mtx");
  const std::string out = " --out " + path("x.mtx");
  {
    std::ofstream(path("corrupt.mtx")) << "%%MatrixMarket matrix array real general\n50 1\n1.0\n";
    std::ofstream(path("short.mtx")) << "%%MatrixMarket matrix array real general\n3 1\n1\n2\n3\n";
  }
  struct BadCase {
    std::string arguments, message;
  };
  const BadCase cases[] = {
      {"--matrix " + a + " --rhs " + b + " --solver lu" + out, "--solver"},
      {"--matrix " + a + " --rhs " + b + out, "--solver"},
      {"--matrix " + a + " --solver cg" + out, "--rhs"},
      {"--matrix " + a + " --rhs " + b + " --solver cg", "--out"},
      {"--matrix " + a + " --rhs " + b + " --solver cg --bogus 1" + out, "bogus"},
      {"--matrix " + a + " --rhs " + b + " --solver cg --rtol -1" + out,
       "--rtol: must be a finite number > 0, not '-1'"},
      {"--matrix " + a + " --rhs " + b + " --solver cg --maxit 0" + out,
       "--maxit: must be an integer >= 1, not '0'"},
      {"--matrix " + a + " --rhs " + b + " --solver cg --maxit 2.5" + out,
       "--maxit: must be an integer >= 1, not '2.5'"},
      {"--matrix " + a + " --rhs " + b + " --solver minres-qlp --trancond nan" + out,
       "--trancond: must be a finite number > 0, not 'nan'"},
      {"--matrix " + a + " --rhs " + b + " --solver cg --damping -1" + out, "--damping"},
      {"--matrix " + a + " --rhs " + b + " --solver cg --damping abc" + out, "damping"},
      {"--matrix " + path("missing.mtx") + " --rhs " + b + " --solver cg" + out, "missing.mtx"},
      {"--matrix " + a + " --rhs " + path("corrupt.mtx") + " --solver cholesky" + out,
       "corrupt.mtx"},
      {"--matrix " + a + " --rhs " + path("short.mtx") + " --solver cholesky" + out, "expected 50"},
      {"--rhs " + b + " --solver cholesky" + out, "exactly one of --matrix"},
      {"--matrix " + a + " --rhs " + b + " --solver woodbury --damping 1" + out, "--factor"},
      {"--factor " + golden("c02_fisher_damped", "J.mtx") + " --rhs " +
           golden("c02_fisher_damped", "b.mtx") + " --solver woodbury" + out,
       "--damping > 0"},
      // K-FAC needs a network's layer blocks: neither file holds them.
      {"--matrix " + a + " --rhs " + b + " --solver kfac --damping 1" + out, "Kronecker factors"},
      {"--factor " + golden("c02_fisher_damped", "J.mtx") + " --rhs " +
           golden("c02_fisher_damped", "b.mtx") + " --solver kfac --damping 1" + out,
       "Kronecker factors"},
      {"--matrix " + a + " --rhs " + b + " --solver cholesky --x0 " + b + out, "--x0"},
      {"--matrix " + a + " --rhs " + b + " --solver cg --x0 " + path("short.mtx") + out,
       "x0 has size"},
      {"--matrix " + a + " --rhs " + b + " --solver cholesky --threads 0" + out, "--threads"},
      {"--matrix " + a + " --rhs " + b + " --solver cholesky --threads two" + out, "--threads"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.arguments);
    const auto r = run(c.arguments);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message));
    EXPECT_FALSE(fs::exists(path("x.mtx")));
  }
}

// One BLAS thread by default: the dense methods give the same bits run to run (x is written with
// %.17g, so equal files are equal doubles), and the summary says how many threads ran.
TEST_F(FisherSolve, DenseSolvesAreTheSameRunToRunAndRecordTheirBlasThreads) {
  const std::string c = "c06_neumann_laplacian_n500";
  for (const char* solver : {"cholesky", "lapack-inverse", "eigen"}) {
    SCOPED_TRACE(solver);
    std::string first;
    for (int run_index = 0; run_index < 2; ++run_index) {
      const auto r =
          run("--matrix " + golden(c, "A.mtx") + " --rhs " + golden(c, "b.mtx") + " --solver " +
              solver + " --damping 1e-3 --out " + path("x.mtx") + " --summary " + path("s.json"));
      ASSERT_EQ(r.exit_code, 0) << r.err;
      if (run_index == 0)
        first = read_file(path("x.mtx"));
      else
        EXPECT_EQ(read_file(path("x.mtx")), first);
    }
    const std::string summary = read_file(path("s.json"));
    if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr) {
      EXPECT_THAT(summary, HasSubstr("\"blas_threads\": 1"));
    }
    EXPECT_THAT(summary, HasSubstr("OpenBLAS"));
  }
  // --threads sets it (and the answer stays a solution).
  const auto two = run("--matrix " + golden(c, "A.mtx") + " --rhs " + golden(c, "b.mtx") +
                       " --solver cholesky --damping 1e-3 --threads 2 --out " + path("x.mtx") +
                       " --summary " + path("s.json"));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_THAT(read_file(path("s.json")), HasSubstr("\"blas_threads\": 2"));
}

TEST_F(FisherSolve, HelpExitsZero) {
  EXPECT_EQ(run("--help").exit_code, 0);
}

}  // namespace
