#include "fisher_log_layout.hpp"
#include "fisherkit/fisher/fisher_log.hpp"
#include "hdf5_columns.hpp"

#include <sys/stat.h>

#include <cmath>
#include <limits>

namespace fisherkit::fisher {

using detail::ColumnReader;
using detail::Context;
using detail::Handle;

namespace {

constexpr solvers::Status kAllStatuses[] = {solvers::Status::zero_rhs,
                                            solvers::Status::eigenvector,
                                            solvers::Status::solved_rtol,
                                            solvers::Status::solved_eps,
                                            solvers::Status::least_squares_rtol,
                                            solvers::Status::least_squares_eps,
                                            solvers::Status::xnorm_limit,
                                            solvers::Status::acond_limit,
                                            solvers::Status::max_iterations,
                                            solvers::Status::singular,
                                            solvers::Status::not_positive_definite,
                                            solvers::Status::nonpositive_curvature,
                                            solvers::Status::breakdown,
                                            solvers::Status::user_stopped,
                                            solvers::Status::non_finite};

Mlp network_of(const FisherLogHeader& h, const std::string& path) {
  try {
    return Mlp(h.spec);
  } catch (const std::invalid_argument& e) {
    throw FisherLogError(path + ": invalid network in the header: " + e.what());
  }
}

// A log left by a killed SWMR writer is still marked as open for writing, and only a SWMR reader
// may open it. Files of another format (an older Fisher log, say) open the ordinary way, so that
// the header check can say what they are.
Handle open_file(const Context& c, const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) c.fail("no such file");
  if (!S_ISREG(st.st_mode)) c.fail("not a regular file");
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 < 0) c.fail_hdf5("cannot read the file");
  if (is_hdf5 == 0) c.fail("not an HDF5 file (no HDF5 signature)");
  // A SWMR reader retries a metadata read whose checksum fails (the writer may be mid-write);
  // a few tries cover that, and a corrupt file is reported in milliseconds rather than after
  // HDF5's default hundred.
  const Handle fapl =
      c.check(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "cannot create file access list");
  c.check(H5Pset_metadata_read_attempts(fapl.get(), 4), "cannot set the read attempts");
  const hid_t swmr = H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl.get());
  if (swmr >= 0) return Handle(swmr, H5Fclose);
  const std::string reason = detail::hdf5_reason();
  const hid_t plain = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (plain >= 0) return Handle(plain, H5Fclose);
  detail::hdf5_reason();
  c.fail("cannot open the HDF5 file (truncated or corrupt?) (HDF5: " + reason + ")");
}

FisherLogHeader read_header(const std::string& path, hid_t root) {
  const Context c{path, "header"};
  FisherLogHeader h;
  if (!detail::has_attribute(c, root, "format_version"))
    c.fail("missing attribute 'format_version' (not a Fisher log?)");
  const std::int64_t version = detail::read_int_attribute(c, root, "format_version");
  if (version != kFisherLogFormatVersion)
    c.fail("unsupported format_version " + std::to_string(version) + " (this reader reads " +
           std::to_string(kFisherLogFormatVersion) + ")");
  h.format_version = static_cast<int>(version);
  h.spec.layers = detail::read_int_array_attribute(c, root, "layers");
  try {
    h.spec.activation =
        activation_from_string(detail::read_string_attribute(c, root, "activation"));
  } catch (const std::invalid_argument& e) {
    c.fail(e.what());
  }
  h.beta = detail::read_double_attribute(c, root, "beta");
  if (!(h.beta > 0.0) || !std::isfinite(h.beta)) c.fail("beta must be positive and finite");
  h.env = detail::read_string_attribute(c, root, "env");
  h.seed = detail::read_uint_attribute(c, root, "seed");
  return h;
}

}  // namespace

solvers::Status status_from_string(const std::string& name) {
  for (solvers::Status s : kAllStatuses)
    if (solvers::to_string(s) == name) return s;
  throw FisherLogError("unknown solver status \"" + name + "\"");
}

struct FisherLogReader::Impl {
  Handle file, snapshots_group, solve_group;
  ColumnReader theta, grad, batch_start, batch_size, states, actions, targets;
  ColumnReader damping, learning_rate, update, episode, committed;
  ColumnReader present, x, solver, status, message;
  ColumnReader iterations, minres_iterations, qlp_iterations, operator_applications;
  ColumnReader rnorm, arnorm, xnorm, anorm, acond, true_residual_norm, seconds;
};

namespace {

std::unique_ptr<FisherLogReader::Impl> open_log(const std::string& path) {
  detail::silence_hdf5();
  auto impl = std::make_unique<FisherLogReader::Impl>();
  impl->file = open_file(Context{path, ""}, path);
  return impl;
}

}  // namespace

FisherLogReader::FisherLogReader(const std::string& path)
    : path_(path),
      impl_(open_log(path)),
      header_(read_header(path, impl_->file.get())),
      net_(network_of(header_, path)) {
  Impl& r = *impl_;
  const Context c{path, "/snapshots"};
  if (!detail::has_link(c, r.file.get(), detail::kSnapshotsGroup)) c.fail("missing group");
  r.snapshots_group = c.check(H5Gopen2(r.file.get(), detail::kSnapshotsGroup, H5P_DEFAULT),
                              H5Gclose, "cannot open the group");
  const hid_t g = r.snapshots_group.get();
  const Context sc{path, "/snapshots/solve"};
  if (!detail::has_link(sc, g, detail::kSolveGroup)) sc.fail("missing group");
  r.solve_group =
      sc.check(H5Gopen2(g, detail::kSolveGroup, H5P_DEFAULT), H5Gclose, "cannot open the group");
  const hid_t sg = r.solve_group.get();
  const auto p = static_cast<hsize_t>(net_.num_params());
  const auto inputs = static_cast<hsize_t>(net_.inputs());
  r.committed = ColumnReader(c, g, "committed", H5T_INTEGER, 0);
  r.theta = ColumnReader(c, g, "theta", H5T_FLOAT, p);
  r.grad = ColumnReader(c, g, "grad", H5T_FLOAT, p);
  r.batch_start = ColumnReader(c, g, "batch_start", H5T_INTEGER, 0);
  r.batch_size = ColumnReader(c, g, "batch_size", H5T_INTEGER, 0);
  r.states = ColumnReader(c, g, "states", H5T_FLOAT, inputs);
  r.actions = ColumnReader(c, g, "actions", H5T_INTEGER, 0);
  r.targets = ColumnReader(c, g, "targets", H5T_FLOAT, 0);
  r.damping = ColumnReader(c, g, "damping", H5T_FLOAT, 0);
  r.learning_rate = ColumnReader(c, g, "learning_rate", H5T_FLOAT, 0);
  r.update = ColumnReader(c, g, "update", H5T_INTEGER, 0);
  r.episode = ColumnReader(c, g, "episode", H5T_INTEGER, 0);
  r.present = ColumnReader(sc, sg, "present", H5T_INTEGER, 0);
  r.x = ColumnReader(sc, sg, "x", H5T_FLOAT, p);
  r.solver = ColumnReader(sc, sg, "solver", H5T_STRING, 0);
  r.status = ColumnReader(sc, sg, "status", H5T_STRING, 0);
  r.message = ColumnReader(sc, sg, "message", H5T_STRING, 0);
  r.iterations = ColumnReader(sc, sg, "iterations", H5T_INTEGER, 0);
  r.minres_iterations = ColumnReader(sc, sg, "minres_iterations", H5T_INTEGER, 0);
  r.qlp_iterations = ColumnReader(sc, sg, "qlp_iterations", H5T_INTEGER, 0);
  r.operator_applications = ColumnReader(sc, sg, "operator_applications", H5T_INTEGER, 0);
  r.rnorm = ColumnReader(sc, sg, "rnorm", H5T_FLOAT, 0);
  r.arnorm = ColumnReader(sc, sg, "arnorm", H5T_FLOAT, 0);
  r.xnorm = ColumnReader(sc, sg, "xnorm", H5T_FLOAT, 0);
  r.anorm = ColumnReader(sc, sg, "anorm", H5T_FLOAT, 0);
  r.acond = ColumnReader(sc, sg, "acond", H5T_FLOAT, 0);
  r.true_residual_norm = ColumnReader(sc, sg, "true_residual_norm", H5T_FLOAT, 0);
  r.seconds = ColumnReader(sc, sg, "seconds", H5T_FLOAT, 0);
  // A snapshot is whole once its commit row is in the file: the writer adds that row after
  // every other row of the snapshot has reached the file.
  count_ = static_cast<std::int64_t>(r.committed.rows());
  const ColumnReader* per_snapshot[] = {&r.theta,
                                        &r.grad,
                                        &r.batch_start,
                                        &r.batch_size,
                                        &r.damping,
                                        &r.learning_rate,
                                        &r.update,
                                        &r.episode,
                                        &r.present,
                                        &r.x,
                                        &r.solver,
                                        &r.status,
                                        &r.message,
                                        &r.iterations,
                                        &r.minres_iterations,
                                        &r.qlp_iterations,
                                        &r.operator_applications,
                                        &r.rnorm,
                                        &r.arnorm,
                                        &r.xnorm,
                                        &r.anorm,
                                        &r.acond,
                                        &r.true_residual_norm,
                                        &r.seconds};
  for (const ColumnReader* column : per_snapshot)
    if (column->rows() < r.committed.rows())
      c.fail("dataset '" + column->name() + "' has " + std::to_string(column->rows()) +
             " rows, but " + std::to_string(count_) + " snapshots are committed");
}

FisherLogReader::~FisherLogReader() = default;

Snapshot FisherLogReader::read(std::int64_t i) const {
  if (i < 0 || i >= count_)
    throw std::out_of_range(path_ + ": snapshot " + std::to_string(i) + " out of range [0, " +
                            std::to_string(count_) + ")");
  detail::silence_hdf5();
  const Impl& r = *impl_;
  const std::string name = std::to_string(i);
  const Context c{path_, "snapshot " + name};
  const auto row = static_cast<hsize_t>(i);
  std::int64_t index = -1, start = -1, size = -1;
  r.committed.read(c, H5T_NATIVE_INT64, &index, row);
  if (index != i) c.fail("the commit record says " + std::to_string(index));
  r.batch_start.read(c, H5T_NATIVE_INT64, &start, row);
  r.batch_size.read(c, H5T_NATIVE_INT64, &size, row);
  if (size <= 0 || size > std::numeric_limits<int>::max())
    c.fail("implausible batch size " + std::to_string(size));
  const auto samples = std::min({r.states.rows(), r.actions.rows(), r.targets.rows()});
  if (start < 0 || static_cast<hsize_t>(start) + static_cast<hsize_t>(size) > samples)
    c.fail("samples [" + std::to_string(start) + ", " + std::to_string(start + size) +
           ") lie outside the " + std::to_string(samples) + " stored");
  const auto first = static_cast<hsize_t>(start), n = static_cast<hsize_t>(size);
  const Eigen::Index p = net_.num_params();

  Snapshot s;
  s.theta.resize(p);
  r.theta.read(c, H5T_NATIVE_DOUBLE, s.theta.data(), row);
  s.grad.resize(p);
  r.grad.read(c, H5T_NATIVE_DOUBLE, s.grad.data(), row);
  RowMatrix states(static_cast<Eigen::Index>(n), net_.inputs());
  r.states.read(c, H5T_NATIVE_DOUBLE, states.data(), first, n);
  s.states = states;
  s.actions.resize(static_cast<Eigen::Index>(n));
  r.actions.read(c, H5T_NATIVE_INT, s.actions.data(), first, n);
  for (Eigen::Index j = 0; j < s.actions.size(); ++j)
    if (s.actions[j] < 0 || s.actions[j] >= net_.outputs())
      c.fail("action " + std::to_string(s.actions[j]) + " of sample " + std::to_string(j) +
             " is outside [0, " + std::to_string(net_.outputs()) + ")");
  s.targets.resize(static_cast<Eigen::Index>(n));
  r.targets.read(c, H5T_NATIVE_DOUBLE, s.targets.data(), first, n);
  r.damping.read(c, H5T_NATIVE_DOUBLE, &s.damping, row);
  r.learning_rate.read(c, H5T_NATIVE_DOUBLE, &s.learning_rate, row);
  r.update.read(c, H5T_NATIVE_INT64, &s.update, row);
  r.episode.read(c, H5T_NATIVE_INT64, &s.episode, row);

  signed char present = 0;
  r.present.read(c, H5T_NATIVE_SCHAR, &present, row);
  if (present != 0) {
    const Context xc{path_, "snapshot " + name + ", solve"};
    SolveRecord sr;
    sr.x.resize(p);
    r.x.read(xc, H5T_NATIVE_DOUBLE, sr.x.data(), row);
    sr.solver = r.solver.read_string(xc, row);
    try {
      sr.status = status_from_string(r.status.read_string(xc, row));
    } catch (const FisherLogError& e) {
      xc.fail(e.what());
    }
    sr.message = r.message.read_string(xc, row);
    std::int64_t counts[4] = {};
    r.iterations.read(xc, H5T_NATIVE_INT64, &counts[0], row);
    r.minres_iterations.read(xc, H5T_NATIVE_INT64, &counts[1], row);
    r.qlp_iterations.read(xc, H5T_NATIVE_INT64, &counts[2], row);
    r.operator_applications.read(xc, H5T_NATIVE_INT64, &counts[3], row);
    sr.stats.iterations = static_cast<int>(counts[0]);
    sr.stats.minres_iterations = static_cast<int>(counts[1]);
    sr.stats.qlp_iterations = static_cast<int>(counts[2]);
    sr.stats.operator_applications = counts[3];
    r.rnorm.read(xc, H5T_NATIVE_DOUBLE, &sr.stats.rnorm, row);
    r.arnorm.read(xc, H5T_NATIVE_DOUBLE, &sr.stats.arnorm, row);
    r.xnorm.read(xc, H5T_NATIVE_DOUBLE, &sr.stats.xnorm, row);
    r.anorm.read(xc, H5T_NATIVE_DOUBLE, &sr.stats.anorm, row);
    r.acond.read(xc, H5T_NATIVE_DOUBLE, &sr.stats.acond, row);
    r.true_residual_norm.read(xc, H5T_NATIVE_DOUBLE, &sr.stats.true_residual_norm, row);
    r.seconds.read(xc, H5T_NATIVE_DOUBLE, &sr.stats.seconds, row);
    s.solve = std::move(sr);
  }
  return s;
}

}  // namespace fisherkit::fisher
