#!/usr/bin/env bash
# The fuzzers (run by CI after the sanitizer job): libFuzzer with clang, the libraries under
# AddressSanitizer + UndefinedBehaviorSanitizer in build-fuzz/, each target of
# tests/fuzz/fuzz_entries.h started from its corpus (tests/fuzz/corpus/<target>) for a fixed
# time. A crash stops the job; its input is written to build-fuzz/crashes/ — copy it to
# tests/fuzz/regressions/<target>-<name> and the replay test runs it in every build.
#
#   ./scripts/fuzz.sh            30 s per target
#   ./scripts/fuzz.sh 600        longer (seconds per target)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=None -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
      -DNAUPLIUS_FUZZ=ON -DNAUPLIUS_BUILD_TESTS=OFF -DNAUPLIUS_BUILD_BENCHMARKS=OFF \
      -DNAUPLIUS_BUILD_PYTHON=OFF > /dev/null
targets=(bc_text value_expression guess_file csv_table)
cmake --build build-fuzz -j2 --target "${targets[@]/#/fuzz_}"
mkdir -p build-fuzz/crashes
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$(pwd)/scripts/lsan-suppressions.txt
for target in "${targets[@]}"; do
  work=build-fuzz/corpus-$target
  rm -rf "$work" && cp -r "tests/fuzz/corpus/$target" "$work"  # grown copy; the seeds stay
  log=build-fuzz/fuzz-$target.log
  if ! ./build-fuzz/tests/fuzz/fuzz_$target "$work" -max_total_time="$seconds" -max_len=4096 \
       -timeout=10 -rss_limit_mb=2048 -artifact_prefix="build-fuzz/crashes/$target-" > "$log" 2>&1; then
    tail -40 "$log"
    echo "fuzz: $target failed; the input is in build-fuzz/crashes/" >&2
    exit 1
  fi
  echo "fuzz: $target: $(grep -o 'Done [0-9]* runs in [0-9]* second(s)' "$log" | tail -1)"
done
