#!/usr/bin/env bash
# The test suite, after scripts/setup.sh has built the project.
#
#   ./scripts/test.sh         the fast suite (the README's test command, ≤ 3 minutes on 2
#                             cores): every C++, Python and CLI test except those labelled
#                             "long" (tests/long_tests.cmake)
#   ./scripts/test.sh --all   the fast suite, then the long tests, the sanitizer job
#                             (scripts/sanitizer-tests.sh: ASan+UBSan, ThreadSanitizer) and
#                             the fuzzers (scripts/fuzz.sh, 30 s per target) — what CI runs
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in
  "") ctest --test-dir build -j2 --output-on-failure -LE long ;;
  --all)
    ctest --test-dir build -j2 --output-on-failure -LE long
    ctest --test-dir build -j2 --output-on-failure -L long --timeout 900
    ./scripts/sanitizer-tests.sh
    ./scripts/fuzz.sh ;;
  *) echo "usage: scripts/test.sh [--all]" >&2; exit 2 ;;
esac
