#pragma once
// The Fisher log: one HDF5 file per run recording, at chosen updates, everything needed to
// rebuild the Fisher system (F + d I) x = g exactly (the layout is documented in the README,
// "Reading the Fisher log from Python"):
//
//   /                  attributes format_version (int), layers (int array), activation ("tanh" or
//                      "relu"), beta (double), env (string), seed (uint64)
//   /snapshots/<i>     i = 0, 1, 2, … in order; datasets
//                        theta   (p)            float64, θ in the layout of mlp.hpp
//                        states  (n × inputs)   float64, one state per row
//                        actions (n)            int32
//                        targets (n)            float64, the TD targets y
//                        grad    (p)            float64, g = ∂L/∂θ of td_loss.hpp
//                        x       (p, optional)  float64, the step the live solver returned, with
//                                               attributes solver, status, message, iterations,
//                                               minres_iterations, qlp_iterations,
//                                               operator_applications, rnorm, arnorm, xnorm,
//                                               anorm, acond, true_residual_norm, seconds
//                      attributes damping, learning_rate (double), update, episode (int64)
//
// Crash safety. HDF5 writes nothing between two flushes (no cache evictions), and the writer's
// file driver turns each flush into an ordered commit: the blocks the file has never held first,
// then its length and the superblock, then the one block rewritten in place, /snapshots' header,
// where the group keeps its links (ordered_commit_driver.hpp in the sources). A writer killed at
// any moment, even inside that flush, therefore leaves a file in which every snapshot whose
// append had returned reads back; the one in progress may or may not. A snapshot is complete when
// its attributes (written last) are present; the reader ignores a trailing incomplete group.
// tests/fisher/test_fisher_log_crash.cpp stops a writer before each of its writes in turn.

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

inline constexpr int kFisherLogFormatVersion = 1;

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
  /// Close and reopen the file after this many snapshots, so HDF5's metadata cache (kept from
  /// writing between flushes) does not grow without bound.
  int reopen_every = 256;
  /// Snapshots whose links /snapshots' header holds from the start. Adding a snapshot rewrites
  /// that header (about 21 bytes a link); past this many, HDF5 chains further header blocks.
  int reserved_snapshots = 1024;
  /// Called inside append with the snapshot's index once its data is written and before the
  /// flush that commits it; empty by default. For fault-injection tests (the SIGKILL test stops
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

  /// Appends /snapshots/<count()> and flushes the file. Throws std::invalid_argument when the
  /// snapshot does not fit the header's network, FisherLogError when HDF5 fails.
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
  /// The number of complete snapshots (a trailing half-written group is not counted).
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
