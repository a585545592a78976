#!/usr/bin/env bash
# clang-format (Debian's clang-format 14, .clang-format: Google style, 100 columns) over every
# tracked C++ source and header.
#
#   ./scripts/format.sh           rewrite the files that differ in place
#   ./scripts/format.sh --check   change nothing; list the files that differ, exit 1 if any (CI)
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cc' '*.h')
case "${1:-}" in
  "")  # only the files that differ, so that the others keep their times (no rebuild)
    for f in "${files[@]}"; do
      clang-format --dry-run -Werror "$f" > /dev/null 2>&1 || clang-format -i "$f"
    done ;;
  --check)
    bad=()
    for f in "${files[@]}"; do
      clang-format --dry-run -Werror "$f" > /dev/null 2>&1 || bad+=("$f")
    done
    if ((${#bad[@]})); then
      printf 'not clang-formatted: %s\n' "${bad[@]}" >&2
      echo "format: ${#bad[@]} of ${#files[@]} files differ; run ./scripts/format.sh" >&2
      exit 1
    fi
    echo "format: all ${#files[@]} files clang-formatted" ;;
  *) echo "usage: scripts/format.sh [--check]" >&2; exit 2 ;;
esac
