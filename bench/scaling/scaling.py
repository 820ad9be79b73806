#!/usr/bin/env python3
"""Cost as the work grows: runs bench_fisher's BM_Scaling* benchmarks (8-w-w-4 networks, p from
484 to 152,836, batch 32/128/512) on one pinned core, fits the exponent b of time ≈ a·p^b per
method and batch by least squares on log time against log p, and writes a log-log figure
(gnuplot, PNG and SVG) and summary.md with the fitted exponents and the measured times.

  python3 bench/scaling/scaling.py --build build --out docs/results/scaling

Expect b ≈ 1 for the matrix-free methods (F v, the CG step, the Woodbury step at fixed n: their
cost is linear in p for a fixed batch) and b ≈ 3 for the dense Cholesky step (p³/3 flops).
"""
import argparse
import json
import math
import os
import subprocess
import sys
from pathlib import Path

LABELS = {
    "BM_ScalingFisherVector": "F·v",
    "BM_ScalingStep/cg": "CG step (rtol 1e-4)",
    "BM_ScalingStep/woodbury": "Woodbury step",
    "BM_ScalingStep/cholesky": "dense Cholesky step",
}


def fit(points):
    """Least-squares slope and intercept of log t against log p."""
    xs = [math.log(p) for p, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return b, math.exp(my - b * mx)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--core", type=int, default=1)
    ap.add_argument("--min-time", type=float, default=0.2)
    ap.add_argument("--filter", default="BM_Scaling", help="a --benchmark_filter (for a subset)")
    ap.add_argument("--json", help="read this bench_fisher JSON instead of running it")
    ap.add_argument("--out", required=True, help="folder for scaling.png/svg, summary.md, .json")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.json:
        report = json.loads(Path(args.json).read_text())
    else:
        binary = Path(args.build) / "bin" / "bench_fisher"
        if not binary.exists():
            sys.exit(f"scaling.py: {binary} not found (build first, or pass --build)")
        env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
        proc = subprocess.run(["taskset", "-c", str(args.core), str(binary),
                               f"--benchmark_filter={args.filter}",
                               f"--benchmark_min_time={args.min_time}",
                               "--benchmark_format=json"], capture_output=True, text=True, env=env)
        if proc.returncode != 0:
            sys.exit(f"scaling.py: bench_fisher failed ({proc.returncode}): {proc.stderr[-2000:]}")
        report = json.loads(proc.stdout)
        (out / "scaling.json").write_text(proc.stdout)
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    series = {}  # (method, n) -> [(p, seconds)]
    for b in report["benchmarks"]:
        if b.get("error_occurred"):
            sys.exit(f"scaling.py: {b['name']}: {b.get('error_message')}")
        name = b["name"]
        method = next((k for k in sorted(LABELS, key=len, reverse=True) if name.startswith(k + "/")),
                      None)
        if method is None:
            continue
        n = int(name.split("/n:")[1].split("/")[0])
        series.setdefault((method, n), []).append((b["p"], b["real_time"] * scale[b["time_unit"]]))
    if not series:
        sys.exit("scaling.py: no BM_Scaling results in the report")

    rows, plots = [], []
    for (method, n), pts in sorted(series.items()):
        pts.sort()
        b, a = fit(pts) if len(pts) >= 2 else (float("nan"), float("nan"))
        times = ", ".join(f"{t * 1e3:.3g}" for _, t in pts)
        rows.append(f"| {LABELS[method]} | {n} | {pts[0][0]:,.0f} – {pts[-1][0]:,.0f} | "
                    f"**{b:.2f}** | {times} |")
        dat = out / f"scaling_{method.replace('/', '_')}_n{n}.dat"
        dat.write_text("".join(f"{p} {t}\n" for p, t in pts))
        plots.append((dat.name, f"{LABELS[method]}, n = {n}"))

    gp = out / "scaling.gp"
    lines = ["set logscale xy", "set grid", "set key outside right",
             "set xlabel 'parameters p'", "set ylabel 'seconds'",
             "set title 'Cost against p (8-w-w-4 tanh networks, one core)'"]
    plot = "plot " + ", ".join(f"'{d}' using 1:2 with linespoints title '{t}'" for d, t in plots)
    for term, ext in (("pngcairo size 1300,700", "png"), ("svg size 1300,700", "svg")):
        lines += [f"set terminal {term}", f"set output 'scaling.{ext}'", plot]
    gp.write_text("\n".join(lines) + "\n")
    proc = subprocess.run(["gnuplot", gp.name], cwd=out, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"scaling.py: gnuplot failed: {proc.stderr}")

    context = report.get("context", {})
    text = "\n".join([
        "# Cost against p",
        "",
        f"`bench_fisher --benchmark_filter={args.filter}` on {context.get('host_name', '?')}, "
        f"pinned to core {args.core}; isa: {context.get('fisherkit_isa', context.get('isa', 'not recorded'))}. "
        "Fitted b in time ≈ a·p^b (least squares on log-log).",
        "",
        "| method | n | p | fitted exponent b | times (ms, by p) |",
        "|---|---|---|---|---|",
        *rows,
        "",
        "![time against p](scaling.png)",
        ""])
    (out / "summary.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
