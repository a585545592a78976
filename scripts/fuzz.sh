#!/usr/bin/env bash
# The fuzzers (run by CI after the sanitizer job): libFuzzer with clang, the libraries under
# AddressSanitizer + UndefinedBehaviorSanitizer in build-sanitize/ (the sanitizer job's build,
# scripts/configure-sanitize.sh), each target of tests/fuzz/fuzz_entries.h started from its
# corpus (tests/fuzz/corpus/<target>) for a fixed time. A crash stops the job; its input is
# written to build-sanitize/crashes/ — copy it to tests/fuzz/regressions/<target>-<name> and
# the replay test runs it in every build. A fixed seed makes a CI run repeatable here.
#
#   ./scripts/fuzz.sh            30 s per target
#   ./scripts/fuzz.sh 600        longer (seconds per target)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
./scripts/configure-sanitize.sh
targets=(bc_text value_expression guess_file csv_table case_file)
cmake --build build-sanitize -j2 --target "${targets[@]/#/fuzz_}"
mkdir -p build-sanitize/crashes
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$(pwd)/scripts/lsan-suppressions.txt
for target in "${targets[@]}"; do
  work=build-sanitize/corpus-$target
  rm -rf "$work" && cp -r "tests/fuzz/corpus/$target" "$work"  # grown copy; the seeds stay
  log=build-sanitize/fuzz-$target.log
  if ! ./build-sanitize/tests/fuzz/fuzz_$target "$work" -max_total_time="$seconds" -max_len=4096 \
       -seed=1 -timeout=10 -rss_limit_mb=2048 -artifact_prefix="build-sanitize/crashes/$target-" > "$log" 2>&1; then
    tail -40 "$log"
    echo "fuzz: $target failed; the input is in build-sanitize/crashes/" >&2
    exit 1
  fi
  echo "fuzz: $target: $(grep -o 'Done [0-9]* runs in [0-9]* second(s)' "$log" | tail -1)"
done
