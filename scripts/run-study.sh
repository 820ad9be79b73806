#!/usr/bin/env bash
# Quick start, first command: installs the dependencies, builds, and runs the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
build="${FISHERKIT_BUILD_DIR:-build}"
"$build/bin/bench_inversion" "$@"
