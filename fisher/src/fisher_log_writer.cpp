#include "fisher_log_layout.hpp"
#include "fisherkit/fisher/fisher_log.hpp"
#include "hdf5_columns.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace fisherkit::fisher {

using detail::ColumnWriter;
using detail::Context;
using detail::Handle;

namespace {

// Format 1.10 with SWMR writing: HDF5 then orders every metadata write so that the file on disk
// is consistent after each one (readers may open it at any moment). A writer killed between any
// two writes therefore leaves a readable file, and the commit column written last says which
// snapshots are whole.
Handle writer_access(const Context& c) {
  Handle fapl = c.check(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "cannot create file access list");
  c.check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST),
          "cannot set the file format version");
  return fapl;
}

void check_snapshot(const Mlp& net, const Snapshot& s) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("FisherLogWriter::append: " + what);
  };
  const Eigen::Index p = net.num_params();
  const Eigen::Index n = s.states.rows();
  if (s.theta.size() != p)
    fail("theta has size " + std::to_string(s.theta.size()) + ", the network has " +
         std::to_string(p) + " parameters");
  if (n == 0) fail("empty batch of states");
  if (s.states.cols() != net.inputs())
    fail("states have " + std::to_string(s.states.cols()) + " columns, the network has " +
         std::to_string(net.inputs()) + " inputs");
  if (s.actions.size() != n)
    fail(std::to_string(s.actions.size()) + " actions for " + std::to_string(n) + " states");
  if (s.targets.size() != n)
    fail(std::to_string(s.targets.size()) + " targets for " + std::to_string(n) + " states");
  if (s.grad.size() != p)
    fail("grad has size " + std::to_string(s.grad.size()) + ", expected " + std::to_string(p));
  for (Eigen::Index j = 0; j < n; ++j)
    if (s.actions[j] < 0 || s.actions[j] >= net.outputs())
      fail("action " + std::to_string(s.actions[j]) + " of sample " + std::to_string(j) +
           " is outside [0, " + std::to_string(net.outputs()) + ")");
  if (s.solve && s.solve->x.size() != p)
    fail("x has size " + std::to_string(s.solve->x.size()) + ", expected " + std::to_string(p));
}

Mlp network_of(const FisherLogHeader& h, const std::string& path) {
  try {
    return Mlp(h.spec);
  } catch (const std::invalid_argument& e) {
    throw FisherLogError(path + ": invalid network in the header: " + e.what());
  }
}

// `text` in a NUL-padded field of `bytes` bytes, cut (marked "...") when it does not fit.
std::vector<char> fixed(const std::string& text, std::size_t bytes) {
  std::vector<char> field(bytes, '\0');
  std::string t = text;
  if (t.size() > bytes) t = t.substr(0, bytes - 3) + "...";
  std::copy(t.begin(), t.end(), field.begin());
  return field;
}

}  // namespace

// The columns, one row per snapshot (states, actions and targets: one row per sample).
struct FisherLogWriter::Impl {
  Impl(const Context& c, hid_t snapshots, hid_t solve, hsize_t p, hsize_t inputs)
      : name_type(detail::fixed_string_type(c, detail::kNameBytes)),
        message_type(detail::fixed_string_type(c, detail::kMessageBytes)),
        wide_rows(std::max<hsize_t>(1, detail::kWideChunkBytes / (8 * p))),
        theta(c, snapshots, "theta", H5T_IEEE_F64LE, p, wide_rows),
        grad(c, snapshots, "grad", H5T_IEEE_F64LE, p, wide_rows),
        batch_start(c, snapshots, "batch_start", H5T_STD_I64LE, 0, detail::kScalarChunkRows),
        batch_size(c, snapshots, "batch_size", H5T_STD_I64LE, 0, detail::kScalarChunkRows),
        states(c, snapshots, "states", H5T_IEEE_F64LE, inputs, detail::kSampleChunkRows),
        actions(c, snapshots, "actions", H5T_STD_I32LE, 0, detail::kSampleChunkRows),
        targets(c, snapshots, "targets", H5T_IEEE_F64LE, 0, detail::kSampleChunkRows),
        damping(c, snapshots, "damping", H5T_IEEE_F64LE, 0, detail::kScalarChunkRows),
        learning_rate(c, snapshots, "learning_rate", H5T_IEEE_F64LE, 0, detail::kScalarChunkRows),
        update(c, snapshots, "update", H5T_STD_I64LE, 0, detail::kScalarChunkRows),
        episode(c, snapshots, "episode", H5T_STD_I64LE, 0, detail::kScalarChunkRows),
        present(c, solve, "present", H5T_STD_I8LE, 0, detail::kScalarChunkRows),
        x(c, solve, "x", H5T_IEEE_F64LE, p, wide_rows),
        solver(c, solve, "solver", name_type.get(), 0, detail::kScalarChunkRows),
        status(c, solve, "status", name_type.get(), 0, detail::kScalarChunkRows),
        message(c, solve, "message", message_type.get(), 0, detail::kScalarChunkRows),
        iterations(c, solve, "iterations", H5T_STD_I64LE, 0, detail::kScalarChunkRows),
        minres_iterations(c, solve, "minres_iterations", H5T_STD_I64LE, 0,
                          detail::kScalarChunkRows),
        qlp_iterations(c, solve, "qlp_iterations", H5T_STD_I64LE, 0, detail::kScalarChunkRows),
        operator_applications(c, solve, "operator_applications", H5T_STD_I64LE, 0,
                              detail::kScalarChunkRows),
        rnorm(c, solve, "rnorm", H5T_IEEE_F64LE, 0, detail::kScalarChunkRows),
        arnorm(c, solve, "arnorm", H5T_IEEE_F64LE, 0, detail::kScalarChunkRows),
        xnorm(c, solve, "xnorm", H5T_IEEE_F64LE, 0, detail::kScalarChunkRows),
        anorm(c, solve, "anorm", H5T_IEEE_F64LE, 0, detail::kScalarChunkRows),
        acond(c, solve, "acond", H5T_IEEE_F64LE, 0, detail::kScalarChunkRows),
        true_residual_norm(c, solve, "true_residual_norm", H5T_IEEE_F64LE, 0,
                           detail::kScalarChunkRows),
        seconds(c, solve, "seconds", H5T_IEEE_F64LE, 0, detail::kScalarChunkRows),
        committed(c, snapshots, "committed", H5T_STD_I64LE, 0, detail::kScalarChunkRows) {}

  Handle fapl, file, snapshots_group, solve_group;
  Handle name_type, message_type;
  hsize_t wide_rows;
  ColumnWriter theta, grad, batch_start, batch_size, states, actions, targets;
  ColumnWriter damping, learning_rate, update, episode;
  ColumnWriter present, x, solver, status, message;
  ColumnWriter iterations, minres_iterations, qlp_iterations, operator_applications;
  ColumnWriter rnorm, arnorm, xnorm, anorm, acond, true_residual_norm, seconds;
  ColumnWriter committed;  // appended last: its length is the number of whole snapshots
  std::int64_t samples = 0;
  bool failed = false;
};

FisherLogWriter::FisherLogWriter(const std::string& path, const FisherLogHeader& header,
                                 FisherLogWriterOptions options)
    : path_(path), header_(header), net_(network_of(header, path)), options_(std::move(options)) {
  if (header.format_version != kFisherLogFormatVersion)
    throw std::invalid_argument("FisherLogWriter: this writer writes format_version " +
                                std::to_string(kFisherLogFormatVersion));
  detail::silence_hdf5();
  const Context c{path, ""};
  Handle fapl = writer_access(c);
  Handle file = c.check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose,
                        "cannot create the file");
  const hid_t root = file.get();
  detail::write_attribute(c, root, "format_version", header.format_version);
  detail::write_attribute(c, root, "layers", header.spec.layers);
  detail::write_attribute(c, root, "activation", std::string(to_string(header.spec.activation)));
  detail::write_attribute(c, root, "beta", header.beta);
  detail::write_attribute(c, root, "env", header.env);
  detail::write_attribute(c, root, "seed", header.seed);
  Handle snapshots =
      c.check(H5Gcreate2(root, detail::kSnapshotsGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
              H5Gclose, "cannot create group /snapshots");
  Handle solve = c.check(
      H5Gcreate2(snapshots.get(), detail::kSolveGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Gclose, "cannot create group /snapshots/solve");
  impl_ = std::make_unique<Impl>(c, snapshots.get(), solve.get(),
                                 static_cast<hsize_t>(net_.num_params()),
                                 static_cast<hsize_t>(net_.inputs()));
  impl_->fapl = std::move(fapl);
  impl_->file = std::move(file);
  impl_->snapshots_group = std::move(snapshots);
  impl_->solve_group = std::move(solve);
  // From here on the file only grows by appended rows, each flush leaving it consistent.
  c.check(H5Fstart_swmr_write(impl_->file.get()), "cannot start SWMR writing");
}

FisherLogWriter::~FisherLogWriter() {
  try {
    close();
  } catch (const FisherLogError&) {
    // A destructor cannot report; every completed snapshot was already committed.
  }
}

void FisherLogWriter::close() {
  if (!impl_) return;
  const Context c{path_, ""};
  auto impl = std::move(impl_);
  impl->solve_group.reset();
  impl->snapshots_group.reset();
  const bool ok = impl->file.reset();
  impl.reset();  // the columns' datasets close here, before the library closes the file
  if (!ok) c.fail_hdf5("cannot close the file");
}

void FisherLogWriter::append(const Snapshot& s) {
  if (!impl_) throw FisherLogError(path_ + ": append after close");
  if (impl_->failed)
    throw FisherLogError(path_ + ": an earlier append failed; the log ends at snapshot " +
                         std::to_string(count_ - 1));
  check_snapshot(net_, s);
  detail::silence_hdf5();
  try {
    write_rows(s);
  } catch (const FisherLogError&) {
    impl_->failed = true;  // some columns may hold a row more than the others
    throw;
  }
}

void FisherLogWriter::write_rows(const Snapshot& s) {
  Impl& w = *impl_;
  const Context c{path_, "snapshot " + std::to_string(count_)};
  const auto n = static_cast<hsize_t>(s.states.rows());
  w.theta.append(c, H5T_NATIVE_DOUBLE, s.theta.data());
  w.grad.append(c, H5T_NATIVE_DOUBLE, s.grad.data());
  const std::int64_t start = w.samples, size = static_cast<std::int64_t>(n);
  w.batch_start.append(c, H5T_NATIVE_INT64, &start);
  w.batch_size.append(c, H5T_NATIVE_INT64, &size);
  const RowMatrix states = s.states;  // HDF5 is row-major
  w.states.append(c, H5T_NATIVE_DOUBLE, states.data(), n);
  w.actions.append(c, H5T_NATIVE_INT, s.actions.data(), n);
  w.targets.append(c, H5T_NATIVE_DOUBLE, s.targets.data(), n);
  w.damping.append(c, H5T_NATIVE_DOUBLE, &s.damping);
  w.learning_rate.append(c, H5T_NATIVE_DOUBLE, &s.learning_rate);
  w.update.append(c, H5T_NATIVE_INT64, &s.update);
  w.episode.append(c, H5T_NATIVE_INT64, &s.episode);

  const SolveRecord none{Vector::Constant(net_.num_params(), std::nan("")), "", {}, "", {}};
  const SolveRecord& r = s.solve ? *s.solve : none;
  const signed char present = s.solve ? 1 : 0;
  w.present.append(c, H5T_NATIVE_SCHAR, &present);
  w.x.append(c, H5T_NATIVE_DOUBLE, r.x.data());
  w.solver.append(c, w.name_type.get(), fixed(r.solver, detail::kNameBytes).data());
  const std::string status = s.solve ? std::string(solvers::to_string(r.status)) : "";
  w.status.append(c, w.name_type.get(), fixed(status, detail::kNameBytes).data());
  w.message.append(c, w.message_type.get(), fixed(r.message, detail::kMessageBytes).data());
  const std::int64_t counts[] = {r.stats.iterations, r.stats.minres_iterations,
                                 r.stats.qlp_iterations, r.stats.operator_applications};
  w.iterations.append(c, H5T_NATIVE_INT64, &counts[0]);
  w.minres_iterations.append(c, H5T_NATIVE_INT64, &counts[1]);
  w.qlp_iterations.append(c, H5T_NATIVE_INT64, &counts[2]);
  w.operator_applications.append(c, H5T_NATIVE_INT64, &counts[3]);
  w.rnorm.append(c, H5T_NATIVE_DOUBLE, &r.stats.rnorm);
  w.arnorm.append(c, H5T_NATIVE_DOUBLE, &r.stats.arnorm);
  w.xnorm.append(c, H5T_NATIVE_DOUBLE, &r.stats.xnorm);
  w.anorm.append(c, H5T_NATIVE_DOUBLE, &r.stats.anorm);
  w.acond.append(c, H5T_NATIVE_DOUBLE, &r.stats.acond);
  w.true_residual_norm.append(c, H5T_NATIVE_DOUBLE, &r.stats.true_residual_norm);
  w.seconds.append(c, H5T_NATIVE_DOUBLE, &r.stats.seconds);
  // Everything of this snapshot reaches the file before its commit row does.
  c.check(H5Fflush(w.file.get(), H5F_SCOPE_LOCAL), "cannot flush the file");
  w.samples += size;
  if (options_.before_commit) options_.before_commit(count_);
  w.committed.append(c, H5T_NATIVE_INT64, &count_);
  w.committed.flush(c);
  ++count_;
}

}  // namespace fisherkit::fisher
