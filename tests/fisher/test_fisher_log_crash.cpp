// The Fisher log survives its writer dying between any two of its writes. A process killed by
// SIGKILL completes the write(2) it is in and makes no further one, so every state a killed writer
// can leave on disk is "the first k writes of the run, for some k". This test makes each of those
// states in turn: the child process counts HDF5's pwrite calls (interposed below) and exits at the
// k-th instead of making it. Every snapshot whose append had returned must read back, whole.

#include "fisherkit/fisher/fisher_log.hpp"

#include "fisherkit/test_support/scratch_folder.hpp"
#include "log_fixtures.hpp"

#include <dlfcn.h>
#include <gtest/gtest.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace {

// -1: writes pass through. Otherwise the number of writes still allowed; at 0 the process exits
// in place of the write, as a SIGKILL landing just before it would leave the file.
long g_writes_left = -1;
long g_writes_made = 0;

using PwriteFn = ssize_t (*)(int, const void*, size_t, off_t);

PwriteFn real_pwrite() {
  static const auto fn = reinterpret_cast<PwriteFn>(::dlsym(RTLD_NEXT, "pwrite"));
  return fn;
}

}  // namespace

// HDF5's sec2 driver writes with pwrite; the test executable's definition interposes libc's.
extern "C" ssize_t pwrite(int fd, const void* buf, size_t count, off_t offset) {
  if (g_writes_left == 0) ::_exit(0);
  if (g_writes_left > 0) --g_writes_left;
  ++g_writes_made;
  return real_pwrite()(fd, buf, count, offset);
}

namespace fisherkit::fisher {
namespace {

namespace fs = std::filesystem;

// Snapshots written before the writes are counted, and while they are: together they take the
// columns' chunk indexes through several of their growth steps (at 64 and 128 rows, among others).
constexpr std::int64_t kBefore = 60;
constexpr std::int64_t kDuring = 10;

struct ChildEnd {
  std::int64_t appends_returned = 0;  ///< appends after kBefore that had returned
  long writes = 0;                    ///< pwrite calls made after kBefore (no limit given)
  bool exited = false;
};

// Forks a writer that appends kBefore snapshots freely, then kDuring more with at most `limit`
// further writes (-1: no limit), reporting each returned append through a pipe.
ChildEnd run_writer(const std::string& path, long limit) {
  int to_parent[2];
  if (::pipe(to_parent) != 0) return {};
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(to_parent[0]);
    try {
      const Mlp net(testing::test_header().spec);
      FisherLogWriter w(path, testing::test_header());
      for (std::int64_t i = 0; i < kBefore; ++i) w.append(testing::make_snapshot(net, i));
      std::vector<Snapshot> next;
      for (std::int64_t i = kBefore; i < kBefore + kDuring; ++i)
        next.push_back(testing::make_snapshot(net, i));
      g_writes_made = 0;
      g_writes_left = limit;
      for (const Snapshot& s : next) {
        w.append(s);
        const char done = 1;
        if (::write(to_parent[1], &done, 1) != 1) ::_exit(3);
      }
      const long made = g_writes_made;
      g_writes_left = -1;
      if (::write(to_parent[1], &made, sizeof made) != sizeof made) ::_exit(3);
      w.close();
      ::_exit(0);
    } catch (...) {
      ::_exit(2);
    }
  }
  ::close(to_parent[1]);
  ChildEnd end;
  char byte = 0;
  while (end.appends_returned < kDuring && ::read(to_parent[0], &byte, 1) == 1)
    ++end.appends_returned;
  if (end.appends_returned == kDuring) {
    long made = 0;
    if (::read(to_parent[0], &made, sizeof made) == sizeof made) end.writes = made;
  }
  ::close(to_parent[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  end.exited = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return end;
}

TEST(FisherLogCrash, AWriterStoppedBetweenAnyTwoWritesKeepsEveryReturnedAppend) {
  const fisherkit::test_support::ScratchFolder dir("fisher_crash");
  const Mlp net(testing::test_header().spec);
  const ChildEnd whole = run_writer((dir / "whole.h5").string(), -1);
  ASSERT_TRUE(whole.exited);
  ASSERT_EQ(whole.appends_returned, kDuring);
  ASSERT_GT(whole.writes, kDuring);  // several writes per append: the cases below are real
  std::printf("%ld writes in %lld appends\n", whole.writes, static_cast<long long>(kDuring));
  for (long k = 0; k <= whole.writes; ++k) {
    SCOPED_TRACE("stopped before write " + std::to_string(k) + " of " +
                 std::to_string(whole.writes));
    const std::string p = (dir / ("stopped_" + std::to_string(k) + ".h5")).string();
    const ChildEnd end = run_writer(p, k);
    ASSERT_TRUE(end.exited);
    const std::int64_t must_have = kBefore + end.appends_returned;
    try {
      const FisherLogReader r(p);
      ASSERT_GE(r.count(), must_have);
      ASSERT_LE(r.count(), must_have + 1);  // at most the append in progress besides
      for (std::int64_t i = 0; i < r.count(); ++i) {
        SCOPED_TRACE("snapshot " + std::to_string(i));
        testing::expect_same_snapshot(r.read(i), testing::make_snapshot(net, i));
      }
    } catch (const FisherLogError& e) {
      ADD_FAILURE() << e.what();
    }
    fs::remove(p);
  }
}

}  // namespace
}  // namespace fisherkit::fisher
