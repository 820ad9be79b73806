#!/usr/bin/env python3
"""The cost of one training update, natural-gradient against Adam, as `ngdqn train` reports it.

  python3 bench/agent/update_cost.py --build build --out update_cost.md

Runs `ngdqn train` for each (environment, preset) — by default CartPole-v0 and LunarLander-v2,
each with ngdqn-cg, ngdqn-cg with the woodbury solver, and dqn-target (Adam) — pinned to one
core with one BLAS thread, in interleaved rounds, and reads `mean_update_seconds` (the whole
update: sampling, targets, gradient, solve or Adam, step) from each run's summary.json. Writes a
Markdown table of the medians over rounds and the ratio of each natural-gradient update to the
Adam update of the same environment. The runs are short (a few thousand updates): the cost of an
update depends on the network and the batch, not on how far training has gone.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

# (label, preset, extra --set) per environment; episodes and learning_starts keep runs short.
CASES = [("NG, CG", "ngdqn-cg", []), ("NG, Woodbury", "ngdqn-cg", ["solver=woodbury"]),
         ("Adam (dqn-target)", "dqn-target", [])]
ENVS = {"CartPole-v0": (60, 200), "LunarLander-v2": (12, 200)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--core", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--envs", default=",".join(ENVS), help="comma-separated")
    ap.add_argument("--out", help="write the Markdown table here (default: standard output)")
    args = ap.parse_args()
    ngdqn = Path(args.build) / "bin" / "ngdqn"
    if not ngdqn.is_file():
        sys.exit(f"update_cost.py: no {ngdqn} (build first, or pass --build)")
    envs = args.envs.split(",")
    for e in envs:
        if e not in ENVS:
            sys.exit(f"update_cost.py: unknown environment {e!r} (known: {', '.join(ENVS)})")
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    seconds = {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            for e in envs:
                episodes, starts = ENVS[e]
                for label, preset, sets in CASES:
                    print(f"update_cost.py: round {r + 1}/{args.rounds} {e} {label}", file=sys.stderr)
                    out = Path(tmp) / f"{e}-{label}-{r}".replace(" ", "_").replace(",", "")
                    cmd = ["taskset", "-c", str(args.core), str(ngdqn), "train", "--env", e,
                           "--preset", preset, "--episodes", str(episodes), "--seed", "1",
                           "--set", f"learning_starts={starts}", "--progress", "none",
                           "--out", str(out)]
                    for s in sets:
                        cmd += ["--set", s]
                    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
                    if proc.returncode != 0:
                        sys.exit(f"update_cost.py: {' '.join(cmd)} failed:\n{proc.stderr[-2000:]}")
                    summary = json.loads((out / "summary.json").read_text())
                    seconds.setdefault((e, label), []).append(
                        (summary["mean_update_seconds"], summary["updates"]))
    med = statistics.median
    lines = ["| environment | update | updates per run | mean update time (median of rounds) "
             "| ÷ Adam |", "|---|---|---|---|---|"]
    for e in envs:
        adam = med(s for s, _ in seconds[(e, CASES[-1][0])])
        for label, _, _ in CASES:
            vals = seconds[(e, label)]
            t = med(s for s, _ in vals)
            lines.append(f"| {e} | {label} | {vals[0][1]} | {t * 1e3:.3f} ms | {t / adam:.2f} |")
    text = "\n".join([f"`ngdqn train` pinned to core {args.core}, one BLAS thread, {args.rounds} "
                      f"interleaved rounds (`{ngdqn}`).", "", *lines, ""])
    if args.out:
        Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
