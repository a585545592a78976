#!/usr/bin/env bash
# The main job on a built-in example (run by scripts/setup.sh once the build is done).
set -euo pipefail
cd "$(dirname "$0")/.."
./build/cli/nauplius brackets --at 0,0.5,2
