// The README's numpy recomputation of F v from a Fisher log (section "Reading the Fisher log from
// Python"), run verbatim with /usr/bin/python3 against logs written here, must agree with the C++
// operator.

#include "fisherkit/fisher/fisher_log.hpp"

#include "fisherkit/test_support/readme.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"
#include "log_fixtures.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace fisherkit::fisher {
namespace {

namespace fs = std::filesystem;

struct PythonCase {
  MlpSpec spec;
  double beta;
};

class ReadmePythonSnippet : public ::testing::TestWithParam<PythonCase> {
 protected:
  fisherkit::test_support::ScratchFolder dir_{"fisher_python"};
};

TEST_P(ReadmePythonSnippet, RecomputesTheFisherVectorProduct) {
  const std::string code =
      fisherkit::test_support::readme_code_block("## Reading the Fisher log from Python", "python");
  ASSERT_FALSE(code.empty()) << "README.md has no python block in the Fisher log section";
  const fs::path script = dir_ / "fisher_vector_product.py";
  std::ofstream(script) << code;

  FisherLogHeader header = testing::test_header();
  header.spec = GetParam().spec;
  header.beta = GetParam().beta;
  const Mlp net(header.spec);
  const fs::path log = dir_ / "run.h5";
  {
    FisherLogWriter w(log.string(), header);
    for (int i = 0; i < 3; ++i) w.append(testing::make_snapshot(net, i, 10 + i));
  }
  const FisherLogReader reader(log.string());
  const Snapshot s = reader.read(2);
  const FisherOperator f = s.fisher(reader.network(), reader.header().beta);
  std::mt19937_64 rng(17);
  const Vector v = testing::random_vector(net.num_params(), rng);
  Vector fv(net.num_params());
  f.apply(v, fv);

  const fs::path v_txt = dir_ / "v.txt";
  const fs::path out_txt = dir_ / "fv.txt";
  {
    std::FILE* out = std::fopen(v_txt.c_str(), "w");
    ASSERT_NE(out, nullptr);
    for (Eigen::Index i = 0; i < v.size(); ++i) std::fprintf(out, "%.17g\n", v[i]);
    std::fclose(out);
  }
  const std::string cmd = "/usr/bin/python3 " + script.string() + " " + log.string() + " 2 " +
                          v_txt.string() + " " + out_txt.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;

  std::ifstream in(out_txt);
  Vector py(net.num_params());
  for (Eigen::Index i = 0; i < py.size(); ++i) ASSERT_TRUE(in >> py[i]) << "entry " << i;
  double extra;
  EXPECT_FALSE(in >> extra) << "more entries than parameters";
  EXPECT_LE((py - fv).norm(), 1e-12 * fv.norm());
}

INSTANTIATE_TEST_SUITE_P(Networks, ReadmePythonSnippet,
                         ::testing::Values(PythonCase{{{4, 16, 3}, Activation::tanh}, 1.0},
                                           PythonCase{{{3, 7, 5, 2}, Activation::relu}, 0.5},
                                           PythonCase{{{2, 4, 3, 5, 3}, Activation::tanh}, 2.0}),
                         [](const auto& info) {
                           return std::string(to_string(info.param.spec.activation)) + "_" +
                                  std::to_string(info.param.spec.layers.size() - 2) + "_hidden";
                         });

}  // namespace
}  // namespace fisherkit::fisher
