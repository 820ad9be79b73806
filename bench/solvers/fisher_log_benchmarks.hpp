#pragma once
// bench_solvers --fisher-log FILE.h5 [--snapshots 0,5,9]: every solver on operators recorded from
// live training (the fisher library's log), beside the synthetic Fisher-like suite.

namespace fisherkit::bench {

/// Removes --fisher-log FILE (or --fisher-log=FILE) and --snapshots LIST from argv and, when a
/// log is given, registers one benchmark per (method, snapshot):
/// "fisher_log/<method>/snapshot:<i>". The default snapshots are the first, the middle and the
/// last. Prints a message and returns false on a bad option or an unreadable log (the caller exits
/// with status 2).
bool register_fisher_log_benchmarks(int* argc, char** argv);

}  // namespace fisherkit::bench
