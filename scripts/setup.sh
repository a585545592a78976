#!/usr/bin/env bash
# From a fresh clone on Debian 12: install the packages, build (Release, 2 jobs), and run the
# main job on a built-in example. Installs into /usr/local (the program, the C++ package and
# the Python module for Debian's python3).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-dependencies.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
./scripts/install.sh
./scripts/main-job.sh
