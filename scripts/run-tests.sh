#!/usr/bin/env bash
# Quick start, second command: installs the dependencies, builds, and runs every test:
# the GoogleTest suites and the README embedding example (an outside project
# built against the installed package), all through CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
build="${FISHERKIT_BUILD_DIR:-build}"
ctest --test-dir "$build" -j "$(nproc)" --output-on-failure

