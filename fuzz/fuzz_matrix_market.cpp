// Fuzz target: the Matrix Market reader (solvers/src/matrix_market.cpp), as fisher_solve reads A,
// J, b and x0. Bad input must be a std::runtime_error naming the file; what is read must survive
// a write and a second read unchanged.
#include "fisherkit/solvers/matrix_market.hpp"
#include "fuzz_support.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace {

// A 64 MiB cap on the dense result keeps every input within libFuzzer's memory limit; the
// default (half the machine's memory) takes the same code path.
constexpr fisherkit::solvers::MatrixMarketLimits kLimits{std::size_t{64} << 20};

bool same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    const double x = a.data()[k], y = b.data()[k];
    if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = fisherkit::solvers;
  const std::string path = fisherkit::fuzz::write_input(
      "input.mtx", std::string_view(reinterpret_cast<const char*>(data), size));
  Eigen::MatrixXd a;
  try {
    a = fs::read_matrix_market(path, kLimits);
  } catch (const std::runtime_error& e) {
    fisherkit::fuzz::refused(e.what());
  }
  try {
    const Eigen::VectorXd v = fs::read_matrix_market_vector(path, kLimits);
    if (!same(v, a)) std::abort();  // the vector reader reads what the matrix reader reads
  } catch (const std::runtime_error&) {
    // a refusal of the matrix reader, or a matrix of more than one column
  }
  if (a.size() > 0 && a.size() <= 4096) {
    const std::string copy = (fisherkit::fuzz::scratch() / "copy.mtx").string();
    fs::write_matrix_market(copy, a, false);
    if (!same(fs::read_matrix_market(copy, kLimits), a)) std::abort();
  }
  return 0;
}
