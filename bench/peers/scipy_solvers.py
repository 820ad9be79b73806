#!/usr/bin/env python3
"""SciPy's side of the peer comparison: scipy.sparse.linalg.minres and cg on a golden system
(default c02, the damped Fisher system with p = 450) at the same rtol as fisherkit, and numpy's
dense product A @ b, on one thread.

A is read with scipy.io.mmread and densified (fisherkit's fisher_solve applies the same dense
symmetric matrix). SciPy 1.10 calls the tolerance `tol`; later versions `rtol`. Each solve
starts from x0 = 0. Prints one JSON object per line: {"case", "method", "seconds",
"iterations", "relative_residual"}; seconds is the median over --repetitions of the mean of a
timed loop.
"""
import argparse
import inspect
import json
import os
import statistics
import sys
import time

import numpy as np
import scipy.io
import scipy.sparse.linalg as sla


def median_seconds(fn, repetitions, min_time):
    fn()
    loops = 1
    while True:
        t = time.perf_counter()
        for _ in range(loops):
            fn()
        if time.perf_counter() - t >= min_time or loops >= 1 << 20:
            break
        loops *= 2
    samples = []
    for _ in range(repetitions):
        t = time.perf_counter()
        for _ in range(loops):
            fn()
        samples.append((time.perf_counter() - t) / loops)
    return statistics.median(samples)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--system", required=True, help="a golden system folder (A.mtx, b.mtx)")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--min-time", type=float, default=0.2)
    args = ap.parse_args()
    for f in ("A.mtx", "b.mtx"):
        if not os.path.isfile(os.path.join(args.system, f)):
            sys.exit(f"scipy_solvers.py: {args.system} has no {f}")
    a = scipy.io.mmread(os.path.join(args.system, "A.mtx"))
    a = np.ascontiguousarray(a.toarray() if hasattr(a, "toarray") else a, dtype=np.float64)
    b = np.asarray(scipy.io.mmread(os.path.join(args.system, "b.mtx")), dtype=np.float64).ravel()
    name = os.path.basename(os.path.normpath(args.system))
    emit = lambda r: print(json.dumps({"system": name, **r}), flush=True)

    emit({"case": "dense_product", "method": "numpy A @ b",
          "seconds": median_seconds(lambda: a @ b, args.repetitions, args.min_time)})
    for method, solver in (("minres", sla.minres), ("cg", sla.cg)):
        key = "rtol" if "rtol" in inspect.signature(solver).parameters else "tol"
        iterations = [0]

        def count(_):
            iterations[0] += 1

        x, info = solver(a, b, x0=np.zeros_like(b), callback=count, **{key: args.rtol})
        if info != 0:
            sys.exit(f"scipy_solvers.py: scipy {method} did not converge on {name} (info {info})")
        emit({"case": "solve", "method": method, "rtol": args.rtol, "iterations": iterations[0],
              "relative_residual": float(np.linalg.norm(b - a @ x) / np.linalg.norm(b)),
              "seconds": median_seconds(
                  lambda: solver(a, b, x0=np.zeros_like(b), **{key: args.rtol}),
                  args.repetitions, args.min_time)})


if __name__ == "__main__":
    main()
