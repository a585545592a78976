#!/usr/bin/env bash
# The one instrumented build of the sanitizer job and the fuzzers (build-sanitize/): clang,
# AddressSanitizer + UndefinedBehaviorSanitizer over everything (NAUPLIUS_SANITIZE), and the
# libFuzzer coverage instrumentation with the fuzz programs (NAUPLIUS_FUZZ). One build serves
# both: scripts/sanitizer-tests.sh runs the tests from it, scripts/fuzz.sh the fuzzers (a
# second instrumented build of every library cost ~6 minutes of the CI budget).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=None \
      -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
      -DNAUPLIUS_SANITIZE=ON -DNAUPLIUS_FUZZ=ON \
      -DNAUPLIUS_BUILD_BENCHMARKS=OFF -DNAUPLIUS_BUILD_PYTHON=OFF > /dev/null
