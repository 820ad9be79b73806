#!/usr/bin/env bash
# Quick start, second command: installs the dependencies, builds, and runs every test:
# the GoogleTest suites and the README embedding example (an outside project
# built against the installed package), all through CTest.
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

