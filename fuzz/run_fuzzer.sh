#!/usr/bin/env bash
# run_fuzzer.sh FUZZER SECONDS WORK_DIR [FLAGS...] -- CORPUS_DIR...: runs one libFuzzer target for
# SECONDS into WORK_DIR/corpus (new inputs) with the read-only corpus folders after it (seeds,
# regression inputs, golden files), crash artifacts into WORK_DIR/artifacts/. Exit status: the
# fuzzer's (0: nothing found).
set -euo pipefail
fuzzer="$1"
seconds="$2"
work="$3"
shift 3
flags=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  flags+=("$1")
  shift
done
[ $# -gt 0 ] && shift
dirs=()
for d in "$@"; do [ -d "$d" ] && dirs+=("$d"); done
mkdir -p "$work/corpus" "$work/artifacts"
here="$(cd "$(dirname "$0")" && pwd)"
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
exec "$fuzzer" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$work/artifacts/" "${flags[@]}" "$work/corpus" "${dirs[@]}"
