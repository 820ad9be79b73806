#!/usr/bin/env bash
# Quick start, second command: installs the dependencies, builds, and runs every test:
# the GoogleTest suites and the README embedding example (an outside project
# built against the installed package), all through CTest. Then the fuzz build (clang, ASan and
# UBSan, libFuzzer; fuzz/README.md) runs each fuzz target briefly: the CTest label `fuzz`.
# FISHERKIT_SKIP_FUZZ=1 skips that part.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
build="${FISHERKIT_BUILD_DIR:-build}"

# --- Slurm: the tests labelled `slurm` run against a single-node cluster on localhost -----------
# (scripts/slurm-local.sh, as root), stopped when this script ends, whatever happens. They fail
# when no cluster answers; FISHERKIT_SKIP_SLURM=1 starts none and skips them.
if [ "${FISHERKIT_SKIP_SLURM:-0}" != 1 ]; then
  bash scripts/slurm-local.sh up
  trap 'bash scripts/slurm-local.sh down' EXIT
  export SLURM_CONF="${FISHERKIT_SLURM_DIR:-/tmp/fisherkit-slurm}/slurm.conf"
fi
# --- end of Slurm --------------------------------------------------------------------------------

ctest --test-dir "$build" -j "$(nproc)" --output-on-failure

if [ "${FISHERKIT_SKIP_FUZZ:-0}" != 1 ]; then
  fuzz_build="${FISHERKIT_FUZZ_BUILD_DIR:-build-fuzz}"
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$fuzz_build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DFISHERKIT_FUZZ=ON -DFISHERKIT_BUILD_TESTS=OFF -DFISHERKIT_BUILD_BENCHMARKS=OFF
  cmake --build "$fuzz_build" -j "$(nproc)" --target fuzzers
  ctest --test-dir "$fuzz_build" -L fuzz -j "$(nproc)" --output-on-failure
fi
