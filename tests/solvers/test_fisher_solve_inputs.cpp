// fisher_solve on files whose headers announce more than they hold (issue 10, "No input crashes a
// reader"): a clean exit 2 naming the file and the line, never std::bad_alloc, and an --out that
// existed before is left byte for byte as it was.
#include "exact_problems.hpp"
#include "fisherkit/test_support/run_tool.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

using namespace fisherkit::solvers::testing;
using ::testing::HasSubstr;

namespace {

using fisherkit::test_support::read_file;
using fisherkit::test_support::write_file;

class FisherSolveInputs : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fisherkit::test_support::ScratchFolder dir_{"fisher_solve_inputs"};
};

TEST_F(FisherSolveInputs, HugeHeadersAreBadInputNamingFileAndLineAndLeaveTheOutputAlone) {
  const std::string a = kGoldenSolvers + "c01_spd_well_n50/A.mtx";
  const std::string b = kGoldenSolvers + "c01_spd_well_n50/b.mtx";
  write_file(path("huge_A.mtx"), "%%MatrixMarket matrix array real general\n99999999999 1\n");
  write_file(path("huge_b.mtx"), "%%MatrixMarket matrix array real general\n4000000 4000000\n");
  write_file(path("huge_column.mtx"), "%%MatrixMarket matrix array real general\n4000000 1\n1\n");
  write_file(path("huge_coordinate.mtx"),
             "%%MatrixMarket matrix coordinate real symmetric\n3000000 3000000 1\n1 1 1\n");
  const std::string before = "an x that was here before\n";
  write_file(path("x.mtx"), before);
  struct Case {
    std::string arguments, message;
  };
  const Case cases[] = {
      {"--matrix " + path("huge_A.mtx") + " --rhs " + b, "huge_A.mtx:2: the size line announces"},
      {"--factor " + path("huge_A.mtx") + " --rhs " + b, "huge_A.mtx:2: the size line announces"},
      {"--matrix " + a + " --rhs " + path("huge_b.mtx"), "huge_b.mtx:2: expected an n x 1"},
      {"--matrix " + a + " --rhs " + path("huge_column.mtx"), "huge_column.mtx:2: the size line"},
      {"--matrix " + a + " --rhs " + b + " --x0 " + path("huge_column.mtx"),
       "huge_column.mtx:2: the size line"},
      {"--matrix " + path("huge_coordinate.mtx") + " --rhs " + b, "huge_coordinate.mtx:2: a "},
  };
  for (const auto& c : cases) {
    for (const char* solver : {"minres-qlp", "cholesky"}) {
      if (c.arguments.find("--x0") != std::string::npos && std::string(solver) != "minres-qlp")
        continue;
      SCOPED_TRACE(c.arguments + " --solver " + solver);
      const auto r = fisherkit::test_support::run_tool(
          "fisher_solve", fisherkit::test_support::words(c.arguments + " --solver " + solver +
                                                         " --out " + path("x.mtx")));
      EXPECT_EQ(r.signal, 0);
      EXPECT_EQ(r.exit_code, 2) << r.err;
      EXPECT_THAT(r.err, HasSubstr("bad input"));
      EXPECT_THAT(r.err, HasSubstr(c.message));
      EXPECT_EQ(read_file(path("x.mtx")), before);
    }
  }
}

}  // namespace
