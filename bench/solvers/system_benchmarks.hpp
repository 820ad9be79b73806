#pragma once
// bench_solvers --system DIR [--system-rtol R]: every registered method that works from an
// explicit matrix, on a Matrix Market system (a golden case folder: A.mtx, b.mtx), as
// fisher_solve runs it — the cases the peer comparison (bench/peers/) times SciPy on.

namespace fisherkit::bench {

/// Removes --system DIR and --system-rtol R (or their =VALUE forms) from argv and, when a
/// system is given, registers one benchmark per method: "system/<folder>/<method>", with the
/// counters iterations, operator_applications and relative_residual (‖b − A x‖ / ‖b‖,
/// recomputed). The default rtol is 1e-6. Prints a message and returns false on a bad option or
/// an unreadable system (the caller exits with status 2).
bool register_system_benchmarks(int* argc, char** argv);

}  // namespace fisherkit::bench
