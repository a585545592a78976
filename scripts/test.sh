#!/usr/bin/env bash
# Runs the whole test suite (after scripts/setup.sh has built the project): the C++ and Python
# tests of the Release build, then the sanitizer job (scripts/sanitizer-tests.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
ctest --test-dir build -j2 --output-on-failure
# The sanitizer job: AddressSanitizer + UndefinedBehaviorSanitizer over the C++ suite.
./scripts/sanitizer-tests.sh
