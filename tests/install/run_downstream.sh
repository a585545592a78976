#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, builds tests/install/downstream against it
# with find_package(nauplius), and runs it. Usage: run_downstream.sh BUILD_DIR
set -euo pipefail
build=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > /dev/null
cmake -S "$(dirname "$0")/downstream" -B "$work/build" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$work/prefix" > /dev/null
cmake --build "$work/build" -j2 > /dev/null
"$work/build/row_a"
