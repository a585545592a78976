#!/usr/bin/env bash
# What the peer comparison (benchmarks/peers/compare.sh) needs beyond the main set-up:
# Debian's scipy for solve_bvp. Ipopt is part of the main set-up (the box's direct stage).
set -euo pipefail
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
$SUDO apt-get install -y --no-install-recommends python3-scipy
