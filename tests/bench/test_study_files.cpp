// per_update.csv and eigen.csv: the contract with the analysis library.
#include "fisherkit/bench/study_files.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fisherkit::bench {
namespace {

std::vector<std::string> lines_of(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(StudyFiles, HeadersAreTheContractColumns) {
  const fisherkit::test_support::ScratchFolder scratch("bench");
  const auto dir = scratch / "nested";
  { StudyFiles files(dir); }
  EXPECT_EQ(lines_of(dir / "per_update.csv"),
            std::vector<std::string>{"update,episode,method,step_norm,angle_to_exact,"
                                     "relative_residual,iterations,operator_applications,seconds,"
                                     "angle_to_cross_check,setting,rtol,maxit,damping"});
  EXPECT_EQ(lines_of(dir / "eigen.csv"),
            std::vector<std::string>{
                "update,damping,lambda_max_exact,lambda_max_power,lambda_max_lanczos,"
                "lambda_max_paper,power_operator_applications,lanczos_operator_applications,"
                "paper_operator_applications,exact_step_norm,lambda_max_cross_check,"
                "cross_check_step_difference"});
}

TEST(StudyFiles, RowsRoundTripAndAreFlushedAsWritten) {
  const fisherkit::test_support::ScratchFolder scratch("bench");
  const auto dir = scratch / "nested";
  StudyFiles files(dir);
  UpdateReport r;
  r.update = 41;
  r.episode = 3;
  r.methods.push_back({find("cg"), solvers::Status::solved_rtol, 0.1, 1.0 / 3.0, 2e-5, 7, 8,
                       1.25e-4, 0.25, 3, solvers::KrylovSettings{1e-2, 5}, 6.0});
  r.methods.push_back({find("woodbury"), solvers::Status::solved_rtol, 0.2, 0, 1e-16, 1, 1, 3e-4,
                       std::nan(""), 2, std::nullopt, 6.0});
  r.eigen = {{6.0, 81.5, 81.49, 81.5, 80.0, 120, 40, 900, 0.175, 81.5, 3e-15},
             {60.0, 81.5, 81.49, 81.5, 80.0, 120, 40, 900, 0.0175, 81.5, 3e-15}};
  files.write(r);
  EXPECT_EQ(files.rows_written(), 1);
  // Read while the writer is still open: every finished update is already on disk.
  const auto per_update = lines_of(dir / "per_update.csv");
  ASSERT_EQ(per_update.size(), 3u);
  EXPECT_EQ(per_update[1],
            "41,3,cg,0.10000000000000001,0.33333333333333331,2.0000000000000002e-05,7,8,0.000125,"
            "0.25,s3,0.01,5,6");
  EXPECT_EQ(per_update[2].substr(0, 14), "41,3,woodbury,");
  // Without the cross-check its column reads nan (pandas reads it as NaN); a method that does not
  // read rtol and maxit has nan in both.
  EXPECT_EQ(per_update[2].substr(per_update[2].size() - 17), ",nan,s2,nan,nan,6");
  const auto eigen = lines_of(dir / "eigen.csv");
  ASSERT_EQ(eigen.size(), 3u);  // one row per damping
  EXPECT_EQ(eigen[1],
            "41,6,81.5,81.489999999999995,81.5,80,120,40,900,0.17499999999999999,81.5,"
            "2.9999999999999998e-15");
  EXPECT_EQ(eigen[2].substr(0, 8), "41,60,81");
  std::stringstream cell(per_update[1]);
  std::string field;
  std::vector<std::string> fields;
  while (std::getline(cell, field, ',')) fields.push_back(field);
  EXPECT_EQ(std::stod(fields[4]), 1.0 / 3.0);
}

TEST(StudyFiles, UnwritableFolderThrowsNamingIt) {
  EXPECT_THROW(StudyFiles("/proc/no_such_place/x"), std::exception);
}

}  // namespace
}  // namespace fisherkit::bench
