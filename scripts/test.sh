#!/usr/bin/env bash
# Runs the whole test suite (after scripts/setup.sh has built the project).
set -euo pipefail
cd "$(dirname "$0")/.."
ctest --test-dir build -j2 --output-on-failure
