#!/usr/bin/env bash
# The sanitizer job (run by scripts/test.sh): the whole C++ test suite built with clang,
# AddressSanitizer and UndefinedBehaviorSanitizer (NAUPLIUS_SANITIZE) in build-sanitize/ (the
# build scripts/fuzz.sh reuses, scripts/configure-sanitize.sh), then the threaded tests with
# ThreadSanitizer in build-tsan/.
# Leaks, invalid accesses and undefined behaviour fail the test that hit them.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/configure-sanitize.sh
cmake --build build-sanitize -j2
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$(pwd)/scripts/lsan-suppressions.txt
# The long tests (ctest label "long", tests/long_tests.cmake: sweeps and cold starts of 10 s to
# 2 min, 5-8x that under the sanitizers) are left out: every code path they take — continuation,
# probes, the global search, the box stage — also runs under the sanitizers in shorter tests.
# So are the few tests labelled "slow_under_sanitizers" (over a minute each here; the Release
# suite runs them), each listed in tests/long_tests.cmake with the shorter test that covers it.
ctest --test-dir build-sanitize -j2 --output-on-failure --timeout 900 -LE "long|slow_under_sanitizers"

# ThreadSanitizer over the thread pool's tests (core_tests: every parallel loop of the program
# goes through core::ParallelFor, whose tasks write caller-owned slots) and over the threaded
# code built on it in shooting/: the shooting system's segment loop (MultipleShootingTest, two
# threads by default), the global search's parallel starts and stages (GlobalSearch*, box
# search), the continuation's probes and the sweep (ContinuationTest, SweepTest), and the
# parallel loops inside one computation whose results must not depend on the thread count
# (the verification's and the second-order scan's segments, the interior-point method's
# intervals: the tests named *DoesNotDependOnTheThreadCount, *DoNotDependOnTheThreadCount).
# Not the atlas: its tests are long (minutes in Release). Measured 2026-12-23 on this 2-core
# machine: the TSan build of shooting_tests 8 min 43 s (with the Release build beside it),
# these 24 tests 115 s.
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=None -DNAUPLIUS_SANITIZE_THREAD=ON \
      -DNAUPLIUS_BUILD_BENCHMARKS=OFF -DNAUPLIUS_BUILD_PYTHON=OFF > /dev/null
cmake --build build-tsan -j2 --target core_tests shooting_tests
export TSAN_OPTIONS=halt_on_error=1
./build-tsan/tests/core_tests
ctest --test-dir build-tsan -j2 --output-on-failure --timeout 600 -LE "long|slow_under_sanitizers" \
      -R "^(ContinuationTest|SweepTest|GlobalSearchTest|MultipleShootingTest|BoxSearchTest|Families/GlobalSearchFamilyTest)\.|(DoesNot|DoNot)DependOnTheThreadCount$"
