#!/usr/bin/env bash
# Installs the Debian 12 packages nauplius builds against (as root, or through sudo); clang and
# its runtime for the fuzzers (scripts/fuzz.sh), clang-format for scripts/format.sh.
set -euo pipefail
packages=(
  build-essential cmake
  libeigen3-dev libsundials-dev libceres-dev coinor-libipopt-dev pkg-config
  libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libbenchmark-dev
  gnuplot-nox
  libopenmpi-dev openmpi-bin
  clang libclang-rt-14-dev clang-format
  python3-dev pybind11-dev python3-numpy python3-matplotlib python3-pytest
)
if [ "$(id -u)" -eq 0 ]; then as_root=(); else as_root=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${packages[@]}"
