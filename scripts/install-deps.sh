#!/usr/bin/env bash
# Installs the Debian 12 packages fisherkit builds, tests and plots with.
# Idempotent; run as root (or through sudo). Each package and why it is here: README "Dependencies".
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev          # dense/sparse linear algebra everywhere
  libsuitesparse-dev     # CHOLMOD sparse Cholesky
  libopenblas-dev        # BLAS/LAPACK behind CHOLMOD
  libgtest-dev libgmock-dev  # unit tests
  libbenchmark-dev       # Google Benchmark suites
  libbenchmark-tools python3-scipy  # Google Benchmark's compare.py, which must read our JSON
  libhdf5-dev            # the Fisher log
  libsleef-dev           # vectorised double tanh for the networks (Eigen 3.4 has none)
  libbox2d-dev           # LunarLander physics (Box2D 2.4.1)
  libcli11-dev           # command-line parsing
  nlohmann-json3-dev     # JSON summaries and configs
  gnuplot-nox            # figures (PNG, SVG)
  python3 python3-numpy python3-h5py python3-pandas  # tests that read our files as a Python user does
  python3-torch          # the peer comparison (bench/peers/): PyTorch on the same networks
  slurmctld slurmd slurm-client munge  # sweep's Slurm backend and its tests (scripts/slurm-local.sh)
  clang-14 libclang-rt-14-dev libfuzzer-14-dev  # the fuzz build: libFuzzer targets with ASan/UBSan
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
