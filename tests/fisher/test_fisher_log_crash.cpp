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

// One way of writing a log: `before` snapshots appended freely, then `during` more with the
// writes counted, the writer closing and reopening the file every `reopen_every` snapshots.
struct Plan {
  const char* name;
  std::int64_t before;
  std::int64_t during;
  int reopen_every;
  int reserved_snapshots;
};

struct ChildEnd {
  std::int64_t appends_returned = 0;  ///< appends after before that had returned
  long writes = 0;                    ///< pwrite calls made after before (no limit given)
  bool exited = false;
};

// Forks a writer that appends before snapshots freely, then during more with at most `limit`
// further writes (-1: no limit), reporting each returned append through a pipe.
ChildEnd run_writer(const Plan& plan, const std::string& path, long limit) {
  const std::int64_t before = plan.before, during = plan.during;
  int to_parent[2];
  if (::pipe(to_parent) != 0) return {};
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(to_parent[0]);
    try {
      const Mlp net(testing::test_header().spec);
      FisherLogWriterOptions options;
      options.reopen_every = plan.reopen_every;
      options.reserved_snapshots = plan.reserved_snapshots;
      FisherLogWriter w(path, testing::test_header(), options);
      for (std::int64_t i = 0; i < before; ++i) w.append(testing::make_snapshot(net, i));
      std::vector<Snapshot> next;
      for (std::int64_t i = before; i < before + during; ++i)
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
  while (end.appends_returned < during && ::read(to_parent[0], &byte, 1) == 1)
    ++end.appends_returned;
  if (end.appends_returned == during) {
    long made = 0;
    if (::read(to_parent[0], &made, sizeof made) == sizeof made) end.writes = made;
  }
  ::close(to_parent[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  end.exited = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return end;
}

class FisherLogCrash : public ::testing::TestWithParam<Plan> {};

TEST_P(FisherLogCrash, AWriterStoppedBeforeAnyOfItsWritesKeepsEveryReturnedAppend) {
  const Plan& plan = GetParam();
  const std::int64_t before = plan.before, during = plan.during;
  const fisherkit::test_support::ScratchFolder dir("fisher_crash");
  const Mlp net(testing::test_header().spec);
  const ChildEnd whole = run_writer(plan, (dir / "whole.h5").string(), -1);
  ASSERT_TRUE(whole.exited);
  ASSERT_EQ(whole.appends_returned, during);
  ASSERT_GT(whole.writes, during);  // several writes per append: the cases below are real
  std::printf("%ld writes in %lld appends\n", whole.writes, static_cast<long long>(during));
  for (long k = 0; k <= whole.writes; ++k) {
    SCOPED_TRACE("stopped before write " + std::to_string(k) + " of " +
                 std::to_string(whole.writes));
    const std::string p = (dir / ("stopped_" + std::to_string(k) + ".h5")).string();
    const ChildEnd end = run_writer(plan, p, k);
    ASSERT_TRUE(end.exited);
    const std::int64_t must_have = before + end.appends_returned;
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

// The first snapshots; past the 8 links HDF5 keeps in a header by default; across closes and
// reopens; and past the links /snapshots' header was sized for, where HDF5 chains header blocks.
INSTANTIATE_TEST_SUITE_P(Plans, FisherLogCrash,
                         ::testing::Values(Plan{"first_snapshots", 0, 12, 256, 1024},
                                           Plan{"after_sixty", 60, 10, 256, 1024},
                                           Plan{"reopening_every_4", 30, 10, 4, 1024},
                                           Plan{"past_the_reserved_header", 10, 14, 256, 16},
                                           Plan{"past_it_reopening", 10, 14, 3, 16}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace fisherkit::fisher
