#!/bin/sh
# Offline sweep throughput (issue #5): the 0-500 ms delay sweep
# (deploy/experiments/delay-sweep.pbtxt, 51 delays x 3 controllers, each a
# 60 s scenario at 1 kHz), with 1 thread and with all cores, side by side in
# one run. Goal: >= 3000 60-second runs per minute on 2 cores (0.9.0; it was
# >= 1000). tests/bench/speed_compare.sh puts two builds side by side.
# Usage: tests/bench/sweep_bench.sh [BIN_DIR] [REPEATS]
set -eu
BIN=${1:-build/bin}
REPEATS=${2:-3}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT INT TERM
FILE="$ROOT/deploy/experiments/delay-sweep.pbtxt"
points=$("$BIN/ffteleop" sweep "$FILE" --list | wc -l)
cores=$(nproc)

run() { # run JOBS -> best wall time in seconds over REPEATS (each from scratch)
  best=""
  i=0
  while [ "$i" -lt "$REPEATS" ]; do
    start=$(date +%s.%N)
    "$BIN/ffteleop" sweep "$FILE" --out "$TMP/j$1" --jobs "$1" --restart --no-plot >/dev/null 2>&1
    end=$(date +%s.%N)
    t=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }')
    best=$(awk -v a="$best" -v b="$t" 'BEGIN { print (a == "" || b < a) ? b : a }')
    i=$((i + 1))
  done
  echo "$best"
}

one=$(run 1)
all=$(run "$cores")
awk -v n="$points" -v one="$one" -v all="$all" -v cores="$cores" 'BEGIN {
  printf "delay sweep: %d points (60 s scenarios), best of runs, wall time incl. start-up and CSV\n", n
  printf "  --jobs 1      %6.2f s  %6.0f runs/min\n", one, n / one * 60
  printf "  --jobs %-5d  %6.2f s  %6.0f runs/min  (goal >= 3000: %s)\n", cores, all, n / all * 60, (n / all * 60 >= 3000 ? "met" : "NOT met")
  printf "  speed-up %d threads / 1 thread: %.2f\n", cores, one / all
}'
