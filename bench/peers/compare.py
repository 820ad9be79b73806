#!/usr/bin/env python3
"""Runs fisherkit's benchmarks beside PyTorch's and SciPy's on one pinned core, interleaved,
and writes a Markdown table of ratios (peer time ÷ fisherkit time: above 1, fisherkit is faster).

  python3 bench/peers/compare.py --build build --out docs/results/peers.md

Each round runs, in turn, bench_fisher, torch_fisher.py, bench_solvers --system and
scipy_solvers.py, each under `taskset -c CORE` with one thread (OMP/OpenBLAS/MKL variables set
to 1, torch.set_num_threads(1)); the table reports the median over rounds of each side's time.
Interleaving the rounds spreads whatever else the machine does over both sides alike.
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
NETWORKS = ["4-64-2", "6-64-64-3", "8-256-128-4"]


def run(cmd, core, env):
    full = ["taskset", "-c", str(core)] + cmd
    proc = subprocess.run(full, capture_output=True, text=True, env=env)
    if proc.returncode != 0:
        sys.exit(f"compare.py: {' '.join(full)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    return proc.stdout


COUNTERS = {}  # a benchmark's counters (iterations, relative_residual), from its last run


def gbench(binary, args, core, env):
    out = run([str(binary), "--benchmark_format=json"] + args, core, env)
    times = {}
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    for b in json.loads(out)["benchmarks"]:
        if b.get("error_occurred"):
            sys.exit(f"compare.py: {b['name']}: {b.get('error_message')}")
        times[b["name"]] = b["real_time"] * scale[b["time_unit"]]
        COUNTERS[b["name"]] = b
    return times


def json_lines(text):
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build", help="fisherkit's build folder (bin/ inside)")
    ap.add_argument("--shared", default=str(HERE.parents[2] / "shared"),
                    help="the shared folder holding golden/solvers/c02_fisher_damped")
    ap.add_argument("--core", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--min-time", type=float, default=0.2, help="seconds per measurement")
    ap.add_argument("--python", default="/usr/bin/python3",
                    help="the Python with Debian's python3-torch and python3-scipy")
    ap.add_argument("--out", help="write the Markdown table here (default: standard output)")
    args = ap.parse_args()
    bin_dir = Path(args.build) / "bin"
    for tool in ("bench_fisher", "bench_solvers"):
        if not (bin_dir / tool).exists():
            sys.exit(f"compare.py: {bin_dir / tool} not found (build first, or pass --build)")
    system = Path(args.shared) / "golden" / "solvers" / "c02_fisher_damped"
    if not (system / "A.mtx").exists():
        sys.exit(f"compare.py: {system} has no A.mtx (pass --shared)")
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    min_time = f"--benchmark_min_time={args.min_time}"

    ours, torch, scipy, scipy_info = {}, {}, {}, {}
    for r in range(args.rounds):
        print(f"compare.py: round {r + 1} of {args.rounds}", file=sys.stderr)
        t = gbench(bin_dir / "bench_fisher",
                   ["--benchmark_filter=^(BM_FisherVector|BM_ForwardBackward|BM_Step/cholesky)/",
                    min_time], args.core, env)
        for k, v in t.items():
            ours.setdefault(k, []).append(v)
        for rec in json_lines(run([args.python, str(HERE / "torch_fisher.py"),
                                   "--repetitions", "3", "--min-time", str(args.min_time)],
                                  args.core, env)):
            key = (rec["case"], rec["network"], rec["n"], rec["dtype"])
            torch.setdefault(key, {}).setdefault(rec["method"], []).append(rec["seconds"])
        t = gbench(bin_dir / "bench_solvers", ["--system", str(system), "--system-rtol", "1e-6",
                                               "--benchmark_filter=^system/", min_time],
                   args.core, env)
        for k, v in t.items():
            ours.setdefault(k, []).append(v)
        for rec in json_lines(run([args.python, str(HERE / "scipy_solvers.py"), "--system",
                                   str(system), "--rtol", "1e-6", "--repetitions", "3",
                                   "--min-time", str(args.min_time)], args.core, env)):
            scipy.setdefault((rec["case"], rec["method"]), []).append(rec["seconds"])
            scipy_info[(rec["case"], rec["method"])] = rec

    med = statistics.median

    def best(key):  # the fastest PyTorch method, by its median over rounds
        methods = torch[key]
        name = min(methods, key=lambda m: med(methods[m]))
        return med(methods[name]), name

    def fmt(seconds):
        return f"{seconds * 1e6:.0f} µs" if seconds < 1e-3 else f"{seconds * 1e3:.2f} ms"

    rows = []

    def row(case, ours_s, peer_s, peer_name):
        rows.append(f"| {case} | {fmt(ours_s)} | {peer_name} {fmt(peer_s)} | "
                    f"**{peer_s / ours_s:.2f}** |")

    for i, net in enumerate(NETWORKS):
        for n in (32, 128):
            o = med(ours[f"BM_FisherVector/net:{i}/n:{n}"])
            for dtype in ("float64", "float32"):
                s, name = best(("fisher_vector", net, n, dtype))
                row(f"F·v, {net}, n = {n}, PyTorch {dtype}", o, s, name)
    for i, net in enumerate(NETWORKS):
        for n in (32, 128):
            o = med(ours[f"BM_ForwardBackward/net:{i}/n:{n}"])
            for dtype in ("float64", "float32"):
                s, name = best(("forward_backward", net, n, dtype))
                row(f"forward + backward, {net}, n = {n}, PyTorch {dtype}", o, s, name)
    for n in (32, 128):
        s, name = best(("exact_step", "4-64-2", n, "float64"))
        row(f"exact step (explicit J, F, Cholesky), 4-64-2, n = {n}",
            med(ours[f"BM_Step/cholesky/net:0/n:{n}"]), s, name)
    # Each side stops on its own test at the same rtol, so the rows say where each stopped:
    # iterations and the true relative residual ‖b − A x‖ / ‖b‖ reached.
    for ours_name, peer in (("minres-qlp", "minres"), ("cg", "cg")):
        key = f"system/c02_fisher_damped/{ours_name}"
        o, p = COUNTERS[key], scipy_info[("solve", peer)]
        row(f"{ours_name} on golden c02 (p = 450), rtol 1e-6 (fisherkit {o['iterations']:.0f} "
            f"iterations to ‖r‖/‖b‖ = {o['relative_residual']:.1e}, SciPy {p['iterations']} to "
            f"{p['relative_residual']:.1e})",
            med(ours[key]), med(scipy[("solve", peer)]), f"SciPy {peer}")

    versions = run([args.python, "-c",
                    "import torch, scipy, numpy; print(torch.__version__, scipy.__version__, "
                    "numpy.__version__)"], args.core, env).split()
    text = "\n".join([
        f"Machine: {cpu_model()}, {os.cpu_count()} cores; every side pinned to core {args.core}, "
        f"one thread, {args.rounds} interleaved rounds, medians. fisherkit float64 "
        f"(`{args.build}`); PyTorch {versions[0]}, SciPy {versions[1]}, numpy {versions[2]}.",
        "PyTorch's column is the fastest of its methods (`bench/peers/torch_fisher.py`).",
        "",
        "| case | fisherkit | peer | peer ÷ fisherkit |",
        "|---|---|---|---|",
        *rows, ""])
    if args.out:
        Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
