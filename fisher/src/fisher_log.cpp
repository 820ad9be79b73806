#include "fisherkit/fisher/fisher_log.hpp"

#include "hdf5_util.hpp"
#include "ordered_commit_driver.hpp"

#include <sys/stat.h>

#include <cmath>
#include <limits>

namespace fisherkit::fisher {

using detail::Context;
using detail::Handle;

namespace {

// The most links HDF5 keeps in a group's header before it moves them to dense storage.
constexpr unsigned kMaxCompactLinks = 65535;

constexpr const char* kSnapshotAttributes[] = {"damping", "learning_rate", "update", "episode"};

constexpr solvers::Status kAllStatuses[] = {solvers::Status::zero_rhs,
                                            solvers::Status::eigenvector,
                                            solvers::Status::solved_rtol,
                                            solvers::Status::solved_eps,
                                            solvers::Status::least_squares_rtol,
                                            solvers::Status::least_squares_eps,
                                            solvers::Status::approximate,
                                            solvers::Status::xnorm_limit,
                                            solvers::Status::acond_limit,
                                            solvers::Status::max_iterations,
                                            solvers::Status::singular,
                                            solvers::Status::not_positive_definite,
                                            solvers::Status::nonpositive_curvature,
                                            solvers::Status::breakdown,
                                            solvers::Status::user_stopped,
                                            solvers::Status::non_finite};

// File access for writing. Metadata reaches the file only at an explicit flush (no evictions),
// and the ordered-commit driver turns each flush into a commit a kill cannot tear: new blocks
// first, then the superblock, then the few blocks rewritten in place (ordered_commit_driver.hpp).
// Format 1.8 (checksummed metadata, superblock v2) rather than 1.10, whose superblock v3 marks a
// file left open by a killed writer as unopenable until `h5clear`.
Handle writer_access(const Context& c) {
  Handle fapl = c.check(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "cannot create file access list");
  c.check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18),
          "cannot set the file format version");
  H5AC_cache_config_t config;
  config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  c.check(H5Pget_mdc_config(fapl.get(), &config), "cannot read the metadata cache settings");
  config.evictions_enabled = false;
  config.incr_mode = H5C_incr__off;
  config.flash_incr_mode = H5C_flash_incr__off;
  config.decr_mode = H5C_decr__off;
  c.check(H5Pset_mdc_config(fapl.get(), &config), "cannot configure the metadata cache");
  const hid_t driver = detail::ordered_commit_driver();
  if (driver < 0) c.fail_hdf5("cannot register the ordered-commit file driver");
  c.check(H5Pset_driver(fapl.get(), driver, nullptr), "cannot select the file driver");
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

}  // namespace

solvers::Status status_from_string(const std::string& name) {
  for (solvers::Status s : kAllStatuses)
    if (solvers::to_string(s) == name) return s;
  throw FisherLogError("unknown solver status \"" + name + "\"");
}

// ---------------------------------------------------------------------------------------------
// Writer

struct FisherLogWriter::Impl {
  Handle fapl;
  Handle file;
  Handle snapshots;
};

FisherLogWriter::FisherLogWriter(const std::string& path, const FisherLogHeader& header,
                                 FisherLogWriterOptions options)
    : path_(path), header_(header), net_(network_of(header, path)), options_(options) {
  if (header.format_version != kFisherLogFormatVersion)
    throw std::invalid_argument("FisherLogWriter: this writer writes format_version " +
                                std::to_string(kFisherLogFormatVersion));
  if (options.reopen_every < 1)
    throw std::invalid_argument("FisherLogWriter: reopen_every must be at least 1");
  if (options.reserved_snapshots < 1 ||
      static_cast<unsigned>(options.reserved_snapshots) > kMaxCompactLinks)
    throw std::invalid_argument("FisherLogWriter: reserved_snapshots must be in [1, " +
                                std::to_string(kMaxCompactLinks) + "]");
  detail::silence_hdf5();
  const Context c{path, ""};
  impl_ = std::make_unique<Impl>();
  impl_->fapl = writer_access(c);
  impl_->file = c.check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, impl_->fapl.get()),
                        H5Fclose, "cannot create the file");
  const hid_t root = impl_->file.get();
  detail::write_attribute(c, root, "format_version", header.format_version);
  detail::write_attribute(c, root, "layers", header.spec.layers);
  detail::write_attribute(c, root, "activation", std::string(to_string(header.spec.activation)));
  detail::write_attribute(c, root, "beta", header.beta);
  detail::write_attribute(c, root, "env", header.env);
  detail::write_attribute(c, root, "seed", header.seed);
  // /snapshots keeps its links in its own object header ("compact" storage), sized up front for
  // `reserved_snapshots` of them: adding a snapshot then rewrites that one header, not the B-tree
  // and heap of "dense" storage, so each commit rewrites a single block in place.
  Handle gcpl =
      c.check(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, "cannot create a group property list");
  c.check(H5Pset_link_phase_change(gcpl.get(), kMaxCompactLinks, kMaxCompactLinks - 1),
          "cannot set the group's link storage");
  c.check(H5Pset_est_link_info(gcpl.get(), static_cast<unsigned>(options.reserved_snapshots), 6),
          "cannot size the group's header");
  c.check(H5Pset_obj_track_times(gcpl.get(), false), "cannot turn off the group's times");
  impl_->snapshots = c.check(H5Gcreate2(root, "snapshots", H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                             H5Gclose, "cannot create group /snapshots");
  c.check(H5Fflush(root, H5F_SCOPE_GLOBAL), "cannot flush the file");
}

FisherLogWriter::~FisherLogWriter() {
  try {
    close();
  } catch (const FisherLogError&) {
    // A destructor cannot report; every completed snapshot was already flushed.
  }
}

void FisherLogWriter::close() {
  if (!impl_) return;
  const Context c{path_, ""};
  impl_->snapshots.reset();
  const bool ok = impl_->file.reset();
  impl_.reset();
  if (!ok) c.fail_hdf5("cannot close the file");
}

void FisherLogWriter::append(const Snapshot& s) {
  if (!impl_) throw FisherLogError(path_ + ": append after close");
  check_snapshot(net_, s);
  detail::silence_hdf5();
  const std::string name = std::to_string(count_);
  const Context c{path_, "snapshot " + name};
  const Eigen::Index n = s.states.rows();
  const auto p = static_cast<hsize_t>(net_.num_params());
  Handle g = c.check(
      H5Gcreate2(impl_->snapshots.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Gclose, "cannot create the group");
  const hid_t gid = g.get();
  detail::write_dataset(c, gid, "theta", s.theta.data(), {p});
  const RowMatrix states = s.states;  // HDF5 is row-major
  detail::write_dataset(c, gid, "states", states.data(),
                        {static_cast<hsize_t>(n), static_cast<hsize_t>(net_.inputs())});
  detail::write_dataset(c, gid, "actions", s.actions.data(), {static_cast<hsize_t>(n)});
  detail::write_dataset(c, gid, "targets", s.targets.data(), {static_cast<hsize_t>(n)});
  detail::write_dataset(c, gid, "grad", s.grad.data(), {p});
  if (s.solve) {
    const SolveRecord& r = *s.solve;
    detail::write_dataset(c, gid, "x", r.x.data(), {p});
    Handle x = c.check(H5Dopen2(gid, "x", H5P_DEFAULT), H5Dclose, "cannot open dataset 'x'");
    const hid_t xid = x.get();
    detail::write_attribute(c, xid, "solver", r.solver);
    detail::write_attribute(c, xid, "status", std::string(solvers::to_string(r.status)));
    detail::write_attribute(c, xid, "message", r.message);
    detail::write_attribute(c, xid, "iterations", std::int64_t{r.stats.iterations});
    detail::write_attribute(c, xid, "minres_iterations", std::int64_t{r.stats.minres_iterations});
    detail::write_attribute(c, xid, "qlp_iterations", std::int64_t{r.stats.qlp_iterations});
    detail::write_attribute(c, xid, "operator_applications", r.stats.operator_applications);
    detail::write_attribute(c, xid, "rnorm", r.stats.rnorm);
    detail::write_attribute(c, xid, "arnorm", r.stats.arnorm);
    detail::write_attribute(c, xid, "xnorm", r.stats.xnorm);
    detail::write_attribute(c, xid, "anorm", r.stats.anorm);
    detail::write_attribute(c, xid, "acond", r.stats.acond);
    detail::write_attribute(c, xid, "true_residual_norm", r.stats.true_residual_norm);
    detail::write_attribute(c, xid, "seconds", r.stats.seconds);
  }
  // The attributes come last: their presence marks the snapshot complete.
  detail::write_attribute(c, gid, "damping", s.damping);
  detail::write_attribute(c, gid, "learning_rate", s.learning_rate);
  detail::write_attribute(c, gid, "update", s.update);
  detail::write_attribute(c, gid, "episode", s.episode);
  if (!g.reset()) c.fail_hdf5("cannot close the group");
  if (options_.before_commit) options_.before_commit(count_);
  c.check(H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL), "cannot flush the file");
  ++count_;
  if (count_ % options_.reopen_every == 0) {
    const Context fc{path_, ""};
    impl_->snapshots.reset();
    if (!impl_->file.reset()) fc.fail_hdf5("cannot close the file");
    impl_->file = fc.check(H5Fopen(path_.c_str(), H5F_ACC_RDWR, impl_->fapl.get()), H5Fclose,
                           "cannot reopen the file");
    impl_->snapshots = fc.check(H5Gopen2(impl_->file.get(), "snapshots", H5P_DEFAULT), H5Gclose,
                                "cannot reopen group /snapshots");
  }
}

// ---------------------------------------------------------------------------------------------
// Reader

struct FisherLogReader::Impl {
  Handle file;
  Handle snapshots;
  std::uintmax_t file_bytes = 0;  ///< bounds every read's allocation (Context::check_fits)
};

namespace {

std::unique_ptr<FisherLogReader::Impl> open_log(const std::string& path) {
  detail::silence_hdf5();
  const Context c{path, ""};
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) c.fail("no such file");
  if (!S_ISREG(st.st_mode)) c.fail("not a regular file");
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 < 0) c.fail_hdf5("cannot read the file");
  if (is_hdf5 == 0) c.fail("not an HDF5 file (no HDF5 signature)");
  auto impl = std::make_unique<FisherLogReader::Impl>();
  impl->file_bytes = static_cast<std::uintmax_t>(st.st_size);
  impl->file = c.check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                       "cannot open the HDF5 file (truncated or corrupt?)");
  return impl;
}

FisherLogHeader read_header(const std::string& path, hid_t root, std::uintmax_t file_bytes) {
  const Context c{path, "header", file_bytes};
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

bool snapshot_complete(const Context& c, hid_t snapshots, const std::string& name) {
  if (!detail::has_link(c, snapshots, name)) return false;
  const Handle g =
      c.check(H5Gopen2(snapshots, name.c_str(), H5P_DEFAULT), H5Gclose, "cannot open the group");
  for (const char* attr : kSnapshotAttributes)
    if (!detail::has_attribute(c, g.get(), attr)) return false;
  return true;
}

}  // namespace

FisherLogReader::FisherLogReader(const std::string& path)
    : path_(path),
      impl_(open_log(path)),
      header_(read_header(path, impl_->file.get(), impl_->file_bytes)),
      net_(network_of(header_, path)) {
  const Context c{path, "/snapshots", impl_->file_bytes};
  if (!detail::has_link(c, impl_->file.get(), "snapshots")) c.fail("missing group");
  impl_->snapshots = c.check(H5Gopen2(impl_->file.get(), "snapshots", H5P_DEFAULT), H5Gclose,
                             "cannot open the group");
  H5G_info_t info;
  c.check(H5Gget_info(impl_->snapshots.get(), &info), "cannot read the group");
  // Snapshots are complete in order; only the last one may be half-written by a killed writer.
  while (count_ < static_cast<std::int64_t>(info.nlinks) &&
         snapshot_complete(c, impl_->snapshots.get(), std::to_string(count_)))
    ++count_;
  if (count_ + 1 < static_cast<std::int64_t>(info.nlinks))
    c.fail("snapshot " + std::to_string(count_) + " is missing or incomplete but " +
           std::to_string(info.nlinks) + " entries exist");
}

FisherLogReader::~FisherLogReader() = default;

Snapshot FisherLogReader::read(std::int64_t i) const {
  if (i < 0 || i >= count_)
    throw std::out_of_range(path_ + ": snapshot " + std::to_string(i) + " out of range [0, " +
                            std::to_string(count_) + ")");
  detail::silence_hdf5();
  const std::string name = std::to_string(i);
  const Context c{path_, "snapshot " + name, impl_->file_bytes};
  const Handle g = c.check(H5Gopen2(impl_->snapshots.get(), name.c_str(), H5P_DEFAULT), H5Gclose,
                           "cannot open the group");
  const hid_t gid = g.get();
  const Eigen::Index p = net_.num_params();
  Snapshot s;
  const std::vector<hsize_t> sd = detail::dataset_dims(c, gid, "states", 2);
  if (sd[1] != static_cast<hsize_t>(net_.inputs()))
    c.fail("dataset 'states' has " + std::to_string(sd[1]) + " columns, the network has " +
           std::to_string(net_.inputs()) + " inputs");
  if (sd[0] == 0) c.fail("dataset 'states' is empty");
  if (sd[0] > static_cast<hsize_t>(std::numeric_limits<int>::max()))
    c.fail("dataset 'states' is implausibly large");
  const auto n = static_cast<Eigen::Index>(sd[0]);
  // What the header and the shapes announce must fit in the file before anything is allocated.
  c.check_fits("the network's parameter vector (dataset 'theta')", static_cast<std::uintmax_t>(p),
               sizeof(double));
  c.check_fits("dataset 'states'", static_cast<std::uintmax_t>(n) * sd[1], sizeof(double));
  s.theta.resize(p);
  detail::read_dataset(c, gid, "theta", s.theta.data(), static_cast<std::size_t>(p));
  RowMatrix states(n, net_.inputs());
  detail::read_dataset(c, gid, "states", states.data(), static_cast<std::size_t>(states.size()));
  s.states = states;
  s.actions.resize(n);
  detail::read_dataset(c, gid, "actions", s.actions.data(), static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j)
    if (s.actions[j] < 0 || s.actions[j] >= net_.outputs())
      c.fail("action " + std::to_string(s.actions[j]) + " of sample " + std::to_string(j) +
             " is outside [0, " + std::to_string(net_.outputs()) + ")");
  s.targets.resize(n);
  detail::read_dataset(c, gid, "targets", s.targets.data(), static_cast<std::size_t>(n));
  s.grad.resize(p);
  detail::read_dataset(c, gid, "grad", s.grad.data(), static_cast<std::size_t>(p));
  // A snapshot is a system to solve: a non-finite entry is a corrupt file, not a system.
  const auto finite = [&](const char* dataset, const double* v, Eigen::Index size) {
    for (Eigen::Index j = 0; j < size; ++j)
      if (!std::isfinite(v[j]))
        c.fail("dataset '" + std::string(dataset) + "' holds a non-finite value (" +
               std::to_string(v[j]) + ") at element " + std::to_string(j));
  };
  finite("theta", s.theta.data(), p);
  finite("states", states.data(), states.size());
  finite("targets", s.targets.data(), n);
  finite("grad", s.grad.data(), p);
  if (detail::has_link(c, gid, "x")) {
    SolveRecord r;
    r.x.resize(p);
    detail::read_dataset(c, gid, "x", r.x.data(), static_cast<std::size_t>(p));
    const Handle x = c.check(H5Dopen2(gid, "x", H5P_DEFAULT), H5Dclose, "cannot open 'x'");
    const Context xc{path_, "snapshot " + name + ", x", impl_->file_bytes};
    const hid_t xid = x.get();
    r.solver = detail::read_string_attribute(xc, xid, "solver");
    try {
      r.status = status_from_string(detail::read_string_attribute(xc, xid, "status"));
    } catch (const FisherLogError& e) {
      xc.fail(e.what());
    }
    r.message = detail::read_string_attribute(xc, xid, "message");
    r.stats.iterations = static_cast<int>(detail::read_int_attribute(xc, xid, "iterations"));
    r.stats.minres_iterations =
        static_cast<int>(detail::read_int_attribute(xc, xid, "minres_iterations"));
    r.stats.qlp_iterations =
        static_cast<int>(detail::read_int_attribute(xc, xid, "qlp_iterations"));
    r.stats.operator_applications = detail::read_int_attribute(xc, xid, "operator_applications");
    r.stats.rnorm = detail::read_double_attribute(xc, xid, "rnorm");
    r.stats.arnorm = detail::read_double_attribute(xc, xid, "arnorm");
    r.stats.xnorm = detail::read_double_attribute(xc, xid, "xnorm");
    r.stats.anorm = detail::read_double_attribute(xc, xid, "anorm");
    r.stats.acond = detail::read_double_attribute(xc, xid, "acond");
    r.stats.true_residual_norm = detail::read_double_attribute(xc, xid, "true_residual_norm");
    r.stats.seconds = detail::read_double_attribute(xc, xid, "seconds");
    s.solve = std::move(r);
  }
  s.damping = detail::read_double_attribute(c, gid, "damping");
  s.learning_rate = detail::read_double_attribute(c, gid, "learning_rate");
  s.update = detail::read_int_attribute(c, gid, "update");
  s.episode = detail::read_int_attribute(c, gid, "episode");
  // Counters of a run: never negative, and far from the int64 range (callers add to them).
  constexpr std::int64_t kMaxCounter = std::int64_t{1} << 62;
  if (s.update < 0 || s.update > kMaxCounter)
    c.fail("attribute 'update' is " + std::to_string(s.update) + ", not a run's update counter");
  if (s.episode < 0 || s.episode > kMaxCounter)
    c.fail("attribute 'episode' is " + std::to_string(s.episode) + ", not a run's episode counter");
  return s;
}

}  // namespace fisherkit::fisher
