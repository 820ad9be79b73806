#!/usr/bin/env bash
# Configures and builds fisherkit (Release) into ./build, or into $FISHERKIT_BUILD_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${FISHERKIT_BUILD_DIR:-build}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}" "$@"
cmake --build "$build" -j "$(nproc)"
