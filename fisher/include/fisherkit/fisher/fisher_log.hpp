#pragma once
// The Fisher log: one HDF5 file per run recording, at chosen updates, everything needed to
// rebuild the Fisher system (F + d I) x = g exactly. Format 2 stores the snapshots as columns,
// one row per snapshot (the layout is documented in the README, "Reading the Fisher log from
// Python"):
//
//   /                    attributes format_version (2), layers (int array), activation ("tanh"
//                        or "relu"), beta (double), env (string), seed (uint64)
//   /snapshots/          theta, grad (k × p); damping, learning_rate, update, episode (k);
//                        batch_start, batch_size (k) locating each batch in states
//                        (N × inputs), actions and targets (N); committed (k)
//   /snapshots/solve/    present (k, 0 or 1), x (k × p), solver, status, message (k strings),
//                        iterations, minres_iterations, qlp_iterations, operator_applications,
//                        rnorm, arnorm, xnorm, anorm, acond, true_residual_norm, seconds (k)
//
// Crash safety. The writer uses HDF5's single-writer / multiple-reader (SWMR) mode, in which the
// library orders its metadata writes so that the file is consistent after every one of them.
// A snapshot's rows are flushed first and its row of `committed` last, so a writer killed at any
// moment (SIGKILL, power aside) leaves a file in which every snapshot whose append returned, and
// perhaps the one in progress, reads back whole; the reader counts the rows of `committed`. Such a
// file stays marked as open for writing: FisherLogReader opens it regardless, h5py needs
// `h5py.File(path, "r", swmr=True)`. Readers may also follow a log while it is being written.

#include "fisherkit/fisher/fisher_operator.hpp"
#include "fisherkit/fisher/mlp.hpp"
#include "fisherkit/solvers/solve_result.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace fisherkit::fisher {

inline constexpr int kFisherLogFormatVersion = 2;

/// Any problem reading or writing a Fisher log; the message names the file and the problem.
class FisherLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FisherLogHeader {
  int format_version = kFisherLogFormatVersion;
  MlpSpec spec;
  double beta = 1.0;
  std::string env;
  std::uint64_t seed = 0;
};

/// The live solve a snapshot came from.
struct SolveRecord {
  Vector x;            ///< the step the solver returned
  std::string solver;  ///< e.g. "minres_qlp", "cg", "woodbury"
  solvers::Status status = solvers::Status::solved_rtol;
  std::string message;
  solvers::SolveStats stats;  ///< residual_history is not stored
};

struct Snapshot {
  Vector theta;
  Matrix states;            ///< n × inputs
  Eigen::VectorXi actions;  ///< n
  Vector targets;           ///< n
  Vector grad;              ///< p
  std::optional<SolveRecord> solve;
  double damping = 0.0;
  double learning_rate = 0.0;
  std::int64_t update = 0;
  std::int64_t episode = 0;

  /// The Fisher operator of this snapshot (views this snapshot: it must outlive the operator).
  FisherOperator fisher(const Mlp& net, double beta) const {
    return FisherOperator(net, theta, states, beta);
  }
};

/// Parses a status name written by to_string(solvers::Status); throws FisherLogError otherwise.
solvers::Status status_from_string(const std::string& name);

struct FisherLogWriterOptions {
  /// Called inside append with the snapshot's index once its rows are in the file and before its
  /// commit row is written; empty by default. For fault-injection tests (the SIGKILL test stops
  /// a writer here) and progress reporting.
  std::function<void(std::int64_t)> before_commit = {};
};

class FisherLogWriter {
 public:
  /// Creates (truncates) the file and writes the header. Throws FisherLogError.
  FisherLogWriter(const std::string& path, const FisherLogHeader& header,
                  FisherLogWriterOptions options = {});
  ~FisherLogWriter();
  FisherLogWriter(const FisherLogWriter&) = delete;
  FisherLogWriter& operator=(const FisherLogWriter&) = delete;

  /// Appends snapshot count() and commits it. Throws std::invalid_argument when the snapshot does
  /// not fit the header's network (nothing is written), FisherLogError when HDF5 fails (the log
  /// then ends at the last committed snapshot and further appends throw).
  void append(const Snapshot& snapshot);
  std::int64_t count() const { return count_; }
  const std::string& path() const { return path_; }
  /// Flushes and closes; append afterwards throws. The destructor closes too.
  void close();

  struct Impl;  ///< the open HDF5 handles (opaque)

 private:
  std::string path_;
  FisherLogHeader header_;
  Mlp net_;
  FisherLogWriterOptions options_;
  std::unique_ptr<Impl> impl_;
  std::int64_t count_ = 0;

  void write_rows(const Snapshot& snapshot);
};

class FisherLogReader {
 public:
  /// Opens the file and validates its header. Throws FisherLogError naming the file and problem
  /// (missing, not HDF5, truncated, wrong format_version, missing or malformed attributes).
  explicit FisherLogReader(const std::string& path);
  ~FisherLogReader();
  FisherLogReader(const FisherLogReader&) = delete;
  FisherLogReader& operator=(const FisherLogReader&) = delete;

  const FisherLogHeader& header() const { return header_; }
  const Mlp& network() const { return net_; }
  /// The number of committed snapshots (one a writer was killed inside is not counted).
  std::int64_t count() const { return count_; }
  /// Snapshot i, validated against the header. Throws std::out_of_range for i ∉ [0, count()),
  /// FisherLogError for a malformed snapshot.
  Snapshot read(std::int64_t i) const;
  const std::string& path() const { return path_; }

  struct Impl;  ///< the open HDF5 handles (opaque)

 private:
  std::string path_;
  std::unique_ptr<Impl> impl_;
  FisherLogHeader header_;
  Mlp net_;
  std::int64_t count_ = 0;
};

}  // namespace fisherkit::fisher
