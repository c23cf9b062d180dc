#!/bin/sh
# The offline simulator's speed, two builds side by side in one run
# (docs/performance.md, "Offline simulation"): the old and the new binaries
# run alternately, ROUNDS times, so that both see the same (shared, noisy)
# machine. Each figure: fastest and median over the rounds, and new/old.
#   one step, tuning functions   sim_bench BM_TuningStep           goal <= 0.8 us
#   the paper's three runs       sim_bench BM_PaperRunAllThree
#   `ffteleop sim --controller all --json`, the whole process (wall)  goal <= 100 ms
#   the delay sweep, --jobs 2 (153 60-s runs), runs per minute        goal >= 3000
# It also checks that both print the same `sim --controller all --json`.
# Usage: tests/bench/speed_compare.sh OLD_BIN_DIR NEW_BIN_DIR [ROUNDS]
#   each BIN_DIR holds ffteleop and sim_bench (e.g. build/bin)
set -eu
OLD=$1
NEW=$2
ROUNDS=${3:-5}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SWEEP="$ROOT/deploy/experiments/delay-sweep.pbtxt"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT INT TERM

for side in old new; do
  dir=$OLD
  [ "$side" = new ] && dir=$NEW
  for f in ffteleop sim_bench; do
    [ -x "$dir/$f" ] || { echo "speed_compare: $dir/$f missing" >&2; exit 2; }
  done
done

"$OLD/ffteleop" sim --controller all --json >"$TMP/old.json"
"$NEW/ffteleop" sim --controller all --json >"$TMP/new.json"
if cmp -s "$TMP/old.json" "$TMP/new.json"; then
  echo "sim --controller all --json: identical output"
else
  echo "sim --controller all --json: OUTPUTS DIFFER"
fi
points=$("$NEW/ffteleop" sweep "$SWEEP" --list | wc -l)

now_ms() { date +%s%N | awk '{ printf "%.3f", $1 / 1e6 }'; }

measure() { # SIDE DIR: one round of every figure, appended to $TMP/SIDE.*
  side=$1
  dir=$2
  "$dir/sim_bench" --benchmark_filter='BM_TuningStep|BM_PaperRunAllThree' \
    --benchmark_repetitions=3 2>/dev/null |
    awk -v out="$TMP/$side" '
      $1 == "BM_TuningStep" { print ($3 == "us" ? $2 * 1000 : $2) >> (out ".step") }
      $1 == "BM_PaperRunAllThree" { print $2 >> (out ".three") }'
  i=0
  while [ "$i" -lt 5 ]; do
    start=$(now_ms)
    "$dir/ffteleop" sim --controller all --json >/dev/null
    end=$(now_ms)
    awk -v a="$start" -v b="$end" 'BEGIN { print b - a }' >>"$TMP/$side.process"
    i=$((i + 1))
  done
  start=$(now_ms)
  "$dir/ffteleop" sweep "$SWEEP" --out "$TMP/sweep-$side" --jobs 2 --restart --no-plot \
    >/dev/null 2>&1
  end=$(now_ms)
  awk -v a="$start" -v b="$end" -v n="$points" 'BEGIN { print n / ((b - a) / 1000) * 60 }' \
    >>"$TMP/$side.sweep"
}

r=0
while [ "$r" -lt "$ROUNDS" ]; do
  measure old "$OLD"
  measure new "$NEW"
  r=$((r + 1))
done

stats() { # FILE -> "fastest median" (fastest: min, or max with "max")
  sort -g "$1" | awk -v dir="${2:-min}" '
    { v[NR] = $1 }
    END {
      m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
      print (dir == "max" ? v[NR] : v[1]), m
    }'
}

row() { # LABEL UNIT FILE [max]
  o=$(stats "$TMP/old.$3" "${4:-min}")
  n=$(stats "$TMP/new.$3" "${4:-min}")
  echo "$o $n" | awk -v label="$1" -v unit="$2" '{
    printf "%-36s old %8.2f / %8.2f   new %8.2f / %8.2f %-8s new/old %.2f / %.2f\n",
      label, $1, $2, $3, $4, unit, $3 / $1, $4 / $2 }'
}

echo "$ROUNDS rounds, old and new alternately; each figure: fastest / median"
row "one step, tuning (BM_TuningStep)" ns step
row "three paper runs (BM_PaperRunAllThree)" ms three
row "sim --controller all --json (wall)" ms process
row "delay sweep --jobs 2 ($points runs)" runs/min sweep max
