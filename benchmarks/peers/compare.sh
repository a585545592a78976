#!/usr/bin/env bash
# nauplius side by side with the tools a user would pick instead, on this machine: a user's
# direct transcription with Ipopt (ipopt_peer.cc, built with the benchmarks by scripts/setup.sh)
# and scipy's solve_bvp on the Pontryagin boundary-value problem (bvp_peer.py; scipy comes from
# benchmarks/peers/install.sh, never from the main set-up). Prints markdown tables (see
# compare.py for what each column measures). Takes ~10 minutes on 2 cores; options go to
# compare.py (e.g. --runs 7, --only cold, --intervals 200).
set -euo pipefail
cd "$(dirname "$0")/../.."
python3 -c "import scipy" 2>/dev/null || { echo "compare: scipy missing: run benchmarks/peers/install.sh" >&2; exit 2; }
python3 benchmarks/peers/bvp_peer.py check
exec python3 benchmarks/peers/compare.py "$@"
