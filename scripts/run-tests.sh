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
ctest --test-dir "$build" -j "$(nproc)" --output-on-failure

if [ "${FISHERKIT_SKIP_FUZZ:-0}" != 1 ]; then
  fuzz_build="${FISHERKIT_FUZZ_BUILD_DIR:-build-fuzz}"
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$fuzz_build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DFISHERKIT_FUZZ=ON -DFISHERKIT_BUILD_TESTS=OFF -DFISHERKIT_BUILD_BENCHMARKS=OFF
  cmake --build "$fuzz_build" -j "$(nproc)" --target fuzzers
  ctest --test-dir "$fuzz_build" -L fuzz -j "$(nproc)" --output-on-failure
fi
