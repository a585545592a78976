#!/usr/bin/env bash
# The main job on a built-in example (run by scripts/setup.sh once the build is done): the
# cold-start global search on the paper's elastica problem, with its figure.
set -euo pipefail
cd "$(dirname "$0")/.."
./build/cli/nauplius shoot --case elastica --plot elastica.png
echo "figure written to $(pwd)/elastica.png"
