#!/bin/sh
# The passivity study of docs/passivity-study.md, offline, from the repository
# root after a build: the four sweeps of deploy/experiments/passivity-*.pbtxt
# (into out/sweeps/NAME, each with its own report), the paper scenario's traces
# at 0.2 s round trip for direct force and tuning functions with each layer,
# then the study's figures (FIGURES, default docs/figures) and its computed
# tables (OUT/study.md).
#   lab/scripts/passivity_study.sh [OUT [FIGURES]]     # OUT default out/passivity-study
set -eu
OUT=${1:-out/passivity-study}
FIGURES=${2:-docs/figures}
FF=${FF:-build/bin/ffteleop}
mkdir -p "$OUT/traces"
for g in delay jitter loss wave-b; do
  start=$(date +%s.%N)
  "$FF" sweep "deploy/experiments/passivity-$g.pbtxt" >"$OUT/sweep-$g.log" 2>&1 || {
    cat "$OUT/sweep-$g.log" >&2; exit 1; }
  end=$(date +%s.%N)
  echo "passivity-$g: $(grep -c . "out/sweeps/passivity-$g/results.csv") lines," \
    "$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s wall (with its report)" \
    | tee -a "$OUT/times.txt"
done
traces=""
for c in direct tuning; do
  for m in none tdpa wave; do
    "$FF" sim --controller "$c" --passivity "$m" --set link.forward_delay_s=0.1 \
      --set link.backward_delay_s=0.1 --trace "$OUT/traces/$c-$m.csv" --json >"$OUT/traces/$c-$m.json"
    traces="$traces --trace $m:$c:$OUT/traces/$c-$m.csv"
  done
done
# shellcheck disable=SC2086  # $traces is a list of words
/usr/bin/python3 lab/scripts/plot_passivity_study.py \
  --delay out/sweeps/passivity-delay/results.csv --jitter out/sweeps/passivity-jitter/results.csv \
  --loss out/sweeps/passivity-loss/results.csv --wave-b out/sweeps/passivity-wave-b/results.csv \
  $traces --out "$FIGURES" >"$OUT/study.md"
echo "tables: $OUT/study.md"
