#!/usr/bin/env bash
# Configures and builds fisherkit (Release) into ./build, or into $FISHERKIT_BUILD_DIR, for this
# machine's processor (-march=native): the study and the benchmarks run where they are built.
# FISHERKIT_NATIVE=OFF (or -DFISHERKIT_NATIVE=OFF as an argument) builds for any x86-64.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${FISHERKIT_BUILD_DIR:-build}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}" \
  -DFISHERKIT_NATIVE="${FISHERKIT_NATIVE:-ON}" "$@"
cmake --build "$build" -j "$(nproc)"
