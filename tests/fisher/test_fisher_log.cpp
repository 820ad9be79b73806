// The HDF5 Fisher log: round trip, survival of a SIGKILLed writer, and clear errors for missing,
// foreign, truncated, corrupt and wrong-version files.

#include "fisherkit/fisher/fisher_log.hpp"

#include "fisherkit/test_support/scratch_folder.hpp"
#include "log_fixtures.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <vector>

// HDF5 1.10 leaks some of its own bookkeeping when it gives up on a corrupt file (inside
// libhdf5, after our handles are closed); LeakSanitizer should not count that against us.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libhdf5_serial.so\n";
}

namespace fisherkit::fisher {
namespace {

using ::testing::AllOf;
using testing::expect_same_snapshot;
using ::testing::HasSubstr;
using testing::make_snapshot;
using testing::test_header;

namespace fs = std::filesystem;

class FisherLogTest : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // A complete log of `count` snapshots.
  std::string write_log(const std::string& name, int count) {
    const std::string p = path(name);
    FisherLogWriter w(p, test_header());
    for (int i = 0; i < count; ++i) w.append(make_snapshot(net_, i));
    return p;
  }

  // The message of the FisherLogError that opening and reading every snapshot raises.
  static std::string open_error(const std::string& p) {
    try {
      FisherLogReader r(p);
      for (std::int64_t i = 0; i < r.count(); ++i) r.read(i);
    } catch (const FisherLogError& e) {
      return e.what();
    }
    return "";
  }

  fisherkit::test_support::ScratchFolder dir_{"fisher_log"};
  Mlp net_{test_header().spec};
};

TEST_F(FisherLogTest, RoundTripRestoresHeaderSnapshotsAndSolveRecords) {
  const std::string p = path("run.h5");
  {
    FisherLogWriter w(p, test_header());
    for (int i = 0; i < 4; ++i) w.append(make_snapshot(net_, i, 8 + i));
    EXPECT_EQ(w.count(), 4);
  }
  const FisherLogReader r(p);
  const FisherLogHeader h = r.header();
  EXPECT_EQ(h.format_version, kFisherLogFormatVersion);
  EXPECT_EQ(h.spec.layers, test_header().spec.layers);
  EXPECT_EQ(h.spec.activation, Activation::tanh);
  EXPECT_EQ(h.beta, 1.0);
  EXPECT_EQ(h.env, "CartPole-v0");
  EXPECT_EQ(h.seed, test_header().seed);
  ASSERT_EQ(r.count(), 4);
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    expect_same_snapshot(r.read(i), make_snapshot(net_, i, 8 + i));
  }
  EXPECT_THROW(r.read(4), std::out_of_range);
  EXPECT_THROW(r.read(-1), std::out_of_range);
}

TEST_F(FisherLogTest, SnapshotRebuildsTheExactOperatorGradientAndDamping) {
  const std::string p = write_log("run.h5", 2);
  const FisherLogReader r(p);
  const Snapshot back = r.read(1);
  const Snapshot orig = make_snapshot(net_, 1);
  const FisherOperator f_back = back.fisher(r.network(), r.header().beta);
  const FisherOperator f_orig = orig.fisher(net_, 1.0);
  std::mt19937_64 rng(3);
  const Vector v = testing::random_vector(net_.num_params(), rng);
  Vector a(net_.num_params()), b(net_.num_params());
  f_back.apply(v, a);
  f_orig.apply(v, b);
  EXPECT_EQ(a, b);
  // The gradient is the TD gradient of the stored batch.
  TdLossWorkspace ws;
  Vector g(net_.num_params());
  td_loss_and_gradient(r.network(), back.theta, back.states, back.actions, back.targets, g, ws);
  EXPECT_EQ(g, back.grad);
  EXPECT_EQ(back.damping, orig.damping);
}

TEST_F(FisherLogTest, ReopeningEveryFewSnapshotsKeepsThemAll) {
  const std::string p = path("reopen.h5");
  {
    FisherLogWriterOptions options;
    options.reopen_every = 2;
    FisherLogWriter w(p, test_header(), options);
    for (int i = 0; i < 5; ++i) w.append(make_snapshot(net_, i));
  }
  const FisherLogReader r(p);
  ASSERT_EQ(r.count(), 5);
  for (int i = 0; i < 5; ++i) expect_same_snapshot(r.read(i), make_snapshot(net_, i));
}

TEST_F(FisherLogTest, WriterOptionsOutOfRangeAreRefused) {
  for (const auto& [reopen, reserved] :
       {std::pair{0, 1024}, std::pair{4, 0}, std::pair{4, 70000}}) {
    FisherLogWriterOptions options;
    options.reopen_every = reopen;
    options.reserved_snapshots = reserved;
    EXPECT_THROW(FisherLogWriter(path("options.h5"), test_header(), options), std::invalid_argument)
        << reopen << " " << reserved;
  }
}

TEST_F(FisherLogTest, InvalidSnapshotIsRejectedAndTheFileStaysReadable) {
  const std::string p = path("bad.h5");
  {
    FisherLogWriter w(p, test_header());
    w.append(make_snapshot(net_, 0));
    Snapshot s = make_snapshot(net_, 1);
    s.theta.conservativeResize(s.theta.size() - 1);
    EXPECT_THROW(w.append(s), std::invalid_argument);
    s = make_snapshot(net_, 1);
    s.actions[0] = 3;
    EXPECT_THROW(w.append(s), std::invalid_argument);
    s = make_snapshot(net_, 1);
    s.states.conservativeResize(Eigen::NoChange, 5);
    EXPECT_THROW(w.append(s), std::invalid_argument);
    w.append(make_snapshot(net_, 1));
  }
  const FisherLogReader r(p);
  ASSERT_EQ(r.count(), 2);
  expect_same_snapshot(r.read(1), make_snapshot(net_, 1));
}

TEST_F(FisherLogTest, HalfWrittenTrailingSnapshotIsIgnored) {
  const std::string p = write_log("half.h5", 3);
  {
    // What a writer killed inside append could leave: a group with some datasets, no attributes.
    const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t g = H5Gcreate2(f, "/snapshots/3", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(g, 0);
    const hsize_t dims[1] = {static_cast<hsize_t>(net_.num_params())};
    const hid_t space = H5Screate_simple(1, dims, nullptr);
    const hid_t d =
        H5Dcreate2(g, "theta", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(d, 0);
    H5Dclose(d);
    H5Sclose(space);
    H5Gclose(g);
    H5Fclose(f);
  }
  const FisherLogReader r(p);
  ASSERT_EQ(r.count(), 3);
  for (int i = 0; i < 3; ++i) expect_same_snapshot(r.read(i), make_snapshot(net_, i));
}

// Runs `write` in a forked child. The child calls its argument, `hold`, where it is to be
// killed: the parent hears of it, runs `while_held` (the child still alive, the file open),
// then SIGKILLs it. False, with the child's status, when the child ended without holding.
using Hold = std::function<void()>;
::testing::AssertionResult kill_where_held(const std::function<void(const Hold& hold)>& write,
                                           const std::function<void()>& while_held = {}) {
  int to_parent[2];
  if (::pipe(to_parent) != 0) return ::testing::AssertionFailure() << "pipe failed";
  const pid_t child = ::fork();
  if (child < 0) return ::testing::AssertionFailure() << "fork failed";
  if (child == 0) {
    ::close(to_parent[0]);
    const int fd = to_parent[1];
    try {
      write([fd] {
        const char held = 1;
        if (::write(fd, &held, 1) != 1) ::_exit(3);
        for (;;) ::pause();  // until the SIGKILL
      });
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(4);  // returned without holding
  }
  ::close(to_parent[1]);
  char byte = 0;
  const bool held = ::read(to_parent[0], &byte, 1) == 1;
  ::close(to_parent[0]);
  if (held && while_held) while_held();
  ::kill(child, SIGKILL);
  int status = 0;
  if (::waitpid(child, &status, 0) != child) return ::testing::AssertionFailure() << "waitpid";
  if (!held)
    return ::testing::AssertionFailure() << "the writer ended early (status " << status << ")";
  if (!(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL))
    return ::testing::AssertionFailure() << "the writer was not killed (status " << status << ")";
  return ::testing::AssertionSuccess();
}

// A child process writes snapshots; while it is inside append for snapshot `stop_at` (its data
// written, its commit not yet flushed) the parent SIGKILLs it. Every snapshot before `stop_at`
// must read back, and the half-written one must not appear.
TEST_F(FisherLogTest, SigkillInsideAppendKeepsEveryCompletedSnapshot) {
  for (std::int64_t stop_at : {0, 1, 3, 4, 9}) {  // reopen_every = 4: also right after a reopen
    SCOPED_TRACE(stop_at);
    const std::string p = path("killed_" + std::to_string(stop_at) + ".h5");
    ASSERT_TRUE(kill_where_held([&](const Hold& hold) {
      FisherLogWriterOptions options;
      options.reopen_every = 4;
      options.before_commit = [&](std::int64_t index) {
        if (index == stop_at) hold();
      };
      FisherLogWriter w(p, test_header(), options);
      for (std::int64_t i = 0;; ++i) w.append(make_snapshot(net_, i, 128));
    }));
    const FisherLogReader r(p);
    ASSERT_EQ(r.count(), stop_at);
    for (std::int64_t i = 0; i < r.count(); ++i) {
      SCOPED_TRACE(i);
      expect_same_snapshot(r.read(i), make_snapshot(net_, i, 128));
    }
  }
}

// Killed while idle between snapshots (the usual case: a training step, not a log write, is
// running), the file holds every snapshot appended.
TEST_F(FisherLogTest, SigkillBetweenAppendsKeepsEverySnapshot) {
  const std::int64_t written = 6;
  const std::string p = path("idle.h5");
  ASSERT_TRUE(kill_where_held(
      [&](const Hold& hold) {
        FisherLogWriter w(p, test_header());
        for (std::int64_t i = 0; i < written; ++i) w.append(make_snapshot(net_, i));
        hold();
      },
      [&] {  // the writer is alive with the file open: a reader may follow it
        const FisherLogReader live(p);
        EXPECT_EQ(live.count(), written);
        expect_same_snapshot(live.read(written - 1), make_snapshot(net_, written - 1));
      }));
  const FisherLogReader r(p);
  ASSERT_EQ(r.count(), written);
  for (std::int64_t i = 0; i < written; ++i)
    expect_same_snapshot(r.read(i), make_snapshot(net_, i));
}

TEST_F(FisherLogTest, MissingFileIsNamed) {
  const std::string p = path("nowhere.h5");
  EXPECT_THAT(open_error(p), AllOf(HasSubstr(p), HasSubstr("no such file")));
}

TEST_F(FisherLogTest, ForeignFileIsNotAnHdf5File) {
  const std::string p = path("text.h5");
  std::ofstream(p) << "theta,states\n1,2\n";
  EXPECT_THAT(open_error(p), AllOf(HasSubstr(p), HasSubstr("not an HDF5 file")));
}

TEST_F(FisherLogTest, TruncatedFilesGiveAClearError) {
  const std::string p = write_log("full.h5", 3);
  std::ifstream in(p, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  for (std::size_t keep : {std::size_t{0}, std::size_t{7}, std::size_t{100}, bytes.size() / 3,
                           bytes.size() / 2, bytes.size() - 100, bytes.size() - 1}) {
    SCOPED_TRACE(keep);
    const std::string t = path("truncated.h5");
    std::ofstream(t, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(keep));
    const std::string msg = open_error(t);
    EXPECT_THAT(msg, HasSubstr(t));
    EXPECT_FALSE(msg.empty());
  }
}

TEST_F(FisherLogTest, CorruptBytesNeverCrashTheReader) {
  const std::string p = write_log("full.h5", 3);
  std::ifstream in(p, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  int errors = 0;
  const std::size_t step = bytes.size() / 199;
  for (std::size_t at = 0; at + 16 < bytes.size(); at += step) {
    std::string bad = bytes;
    for (std::size_t i = 0; i < 16; ++i) bad[at + i] = static_cast<char>(0xA5 ^ (i * 37));
    const std::string t = path("corrupt.h5");
    std::ofstream(t, std::ios::binary).write(bad.data(), static_cast<std::streamsize>(bad.size()));
    const std::string msg = open_error(t);
    if (!msg.empty()) {
      ++errors;
      EXPECT_THAT(msg, HasSubstr(t));
    }
  }
  // Metadata is checksummed, so corruption outside raw data is caught (the superblock at least).
  EXPECT_GT(errors, 0);
  std::string bad = bytes;
  bad[0] = 'X';
  const std::string t = path("signature.h5");
  std::ofstream(t, std::ios::binary).write(bad.data(), static_cast<std::streamsize>(bad.size()));
  EXPECT_THAT(open_error(t), HasSubstr("not an HDF5 file"));
}

TEST_F(FisherLogTest, WrongFormatVersionIsRejected) {
  const std::string p = write_log("v2.h5", 1);
  {
    const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
    const int version = 2;
    ASSERT_GE(H5Awrite(a, H5T_NATIVE_INT, &version), 0);
    H5Aclose(a);
    H5Fclose(f);
  }
  EXPECT_THAT(open_error(p), AllOf(HasSubstr(p), HasSubstr("unsupported format_version 2")));
}

TEST_F(FisherLogTest, MissingHeaderAttributeIsNamed) {
  const std::string p = write_log("nolayers.h5", 1);
  {
    const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Adelete(f, "layers"), 0);
    H5Fclose(f);
  }
  EXPECT_THAT(open_error(p), HasSubstr("missing attribute 'layers'"));
}

TEST_F(FisherLogTest, DatasetOfTheWrongShapeIsNamed) {
  const std::string p = write_log("shape.h5", 2);
  {
    const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Ldelete(f, "/snapshots/1/grad", H5P_DEFAULT), 0);
    const hsize_t dims[1] = {5};
    const hid_t space = H5Screate_simple(1, dims, nullptr);
    const double zeros[5] = {};
    const hid_t d = H5Dcreate2(f, "/snapshots/1/grad", H5T_IEEE_F64LE, space, H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, zeros), 0);
    H5Dclose(d);
    H5Sclose(space);
    H5Fclose(f);
  }
  const FisherLogReader r(p);
  EXPECT_NO_THROW(r.read(0));
  try {
    r.read(1);
    ADD_FAILURE() << "no error";
  } catch (const FisherLogError& e) {
    EXPECT_THAT(std::string(e.what()),
                AllOf(HasSubstr("snapshot 1"), HasSubstr("'grad'"), HasSubstr("5 elements")));
  }
}

// A snapshot is a system to solve: a NaN or an infinity in what defines it is a corrupt file,
// named with the snapshot and dataset, not a Fisher operator that throws later (the fuzzer found
// one).
TEST_F(FisherLogTest, NonFiniteValuesInASnapshotAreNamed) {
  for (const char* dataset : {"theta", "states", "targets", "grad"}) {
    const std::string p = write_log(std::string("nan_") + dataset + ".h5", 2);
    {
      const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      ASSERT_GE(f, 0);
      const hid_t d = H5Dopen2(f, ("/snapshots/1/" + std::string(dataset)).c_str(), H5P_DEFAULT);
      ASSERT_GE(d, 0);
      const hid_t space = H5Dget_space(d);
      std::vector<double> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
      ASSERT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
      values[1] = std::numeric_limits<double>::quiet_NaN();
      ASSERT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
      H5Sclose(space);
      H5Dclose(d);
      H5Fclose(f);
    }
    const FisherLogReader r(p);
    EXPECT_NO_THROW(r.read(0));
    try {
      r.read(1);
      ADD_FAILURE() << dataset << ": no error";
    } catch (const FisherLogError& e) {
      EXPECT_THAT(std::string(e.what()), AllOf(HasSubstr(p), HasSubstr("snapshot 1"),
                                               HasSubstr("dataset '" + std::string(dataset) +
                                                         "' holds a non-finite value"),
                                               HasSubstr("at element 1")));
    }
  }
}

}  // namespace
}  // namespace fisherkit::fisher
