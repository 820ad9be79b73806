#!/usr/bin/env bash
# make_seeds.sh BIN_DIR OUT_DIR: the fuzzers' seed corpora from small real outputs, into
# OUT_DIR/<target>/ (regenerated at test time, never committed): the library's own small outputs
# (fuzz_seed_writer: tiny Fisher logs, checkpoints, every preset's config, small matrices) and
# those of the tools: a 3-episode `ngdqn train` folder per preset kind and a short bench_inversion
# run (its CSV files and run.json), each folder as one input with its files separated by NUL
# bytes (fuzz_support.hpp). The golden files are read in place by the tests.
set -euo pipefail
bin="$1"
out="$2"
rm -rf "$out"
# The tools run instrumented (ASan, UBSan) here; leak checks belong to the fuzz runs themselves.
export ASAN_OPTIONS="detect_leaks=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
mkdir -p "$out"/{analysis_runs,analysis_inversion}
"$bin/fuzz_seed_writer" "$out"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
join() {  # join OUT FILE... : the files' bytes, NUL between them (a missing file stays empty)
  local dest="$1"
  shift
  : >"$dest"
  local first=1
  for f in "$@"; do
    [ $first -eq 1 ] || printf '\0' >>"$dest"
    first=0
    if [ -f "$f" ]; then cat "$f" >>"$dest"; fi
  done
}
for preset in ngdqn-cg dqn; do
  "$bin/ngdqn" train --preset "$preset" --env CartPole-v0 --episodes 3 --progress none \
    --out "$work/$preset" 2>/dev/null
  d="$work/$preset"
  join "$out/analysis_runs/$preset" "$d/config.json" "$d/episodes.csv" "$d/summary.json"
done
"$bin/bench_inversion" --episodes 10 --seed 3 --every 25 --no-figures --out "$work/inversion" \
  >/dev/null 2>&1
d="$work/inversion"
join "$out/analysis_inversion/bench_inversion" "$d/per_update.csv" "$d/eigen.csv" "$d/run.json"
join "$out/analysis_inversion/no_run_json" "$d/per_update.csv" "$d/eigen.csv"
echo "make_seeds: $(find "$out" -type f | wc -l) seeds in $out"
