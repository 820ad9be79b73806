// Fuzz target: the HDF5 Fisher log reader (fisher/src/fisher_log.cpp, FisherLogReader), as
// bench_inversion --replay and a resumed ngdqn run read it. Bad input must be a FisherLogError
// naming the file; a snapshot that is read must be usable: its Fisher operator is applied.
#include "fisherkit/fisher/fisher_log.hpp"
#include "fuzz_support.hpp"

#include <cstdlib>
#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace ff = fisherkit::fisher;
  const std::string path = fisherkit::fuzz::write_input(
      "log.h5", std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    const ff::FisherLogReader reader(path);
    const std::int64_t count = reader.count();
    for (std::int64_t i = 0; i < count && i < 16; ++i) {
      const ff::Snapshot s = reader.read(i);
      const Eigen::Index p = reader.network().num_params();
      if (s.theta.size() != p || s.grad.size() != p || s.states.rows() != s.actions.size() ||
          s.targets.size() != s.actions.size() || s.states.cols() != reader.network().inputs())
        std::abort();  // read() promises shapes that match the header's network
      if (s.states.rows() * p <= (1 << 20)) {
        const auto op = s.fisher(reader.network(), reader.header().beta);
        ff::Vector y(p);
        op.apply(ff::Vector::Ones(p), y);
      }
    }
    try {
      reader.read(count);
      std::abort();  // out of range must throw
    } catch (const std::out_of_range&) {
    }
  } catch (const ff::FisherLogError& e) {
    fisherkit::fuzz::refused(e.what());
  }
  return 0;
}
