#!/bin/sh
# Fuzzes one built libFuzzer target for SECONDS. The seed corpus SEEDS
# (tests/fuzz/corpus/<target>) is only read: it is copied into WORK/corpus,
# where libFuzzer adds what it finds. Crash, leak, timeout and out-of-memory
# reproducers go to WORK/artifacts/, the fuzzer's output to WORK/fuzz.log.
# --fresh (the CTest tests fuzz_*) starts WORK from the seeds again; without
# it (tests/fuzz/run-fuzzers.sh) WORK/corpus keeps growing across runs.
# Exit 0 and one line of stats when nothing was found; otherwise exit 1,
# the sanitizer's summary and the reproducer's path (rerun: FUZZER FILE).
# Usage: tests/fuzz/fuzz-target.sh [--fresh] FUZZER SEEDS WORK SECONDS
set -u
fresh=0
if [ "${1:-}" = --fresh ]; then fresh=1; shift; fi
if [ $# -ne 4 ]; then
  echo "usage: $0 [--fresh] FUZZER SEEDS WORK SECONDS" >&2
  exit 2
fi
FUZZER=$1 SEEDS=$2 WORK=$3 SECS=$4
name=$(basename "$FUZZER")
[ "$fresh" = 1 ] && rm -rf "$WORK"
mkdir -p "$WORK/corpus" "$WORK/artifacts" || exit 1
cp -n "$SEEDS"/* "$WORK/corpus/" || exit 1
log="$WORK/fuzz.log"
echo "fuzzing $name for $SECS s (corpus $WORK/corpus)"
# -timeout: seconds per input; -rss_limit_mb: libFuzzer's default, kept
# explicit; -max_len: the seed recordings are 6 kB, configs a few hundred bytes.
if "$FUZZER" -max_total_time="$SECS" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$WORK/artifacts/" "$WORK/corpus" >"$log" 2>&1; then
  # stat::number_of_executed_units: 123 ... -> "executed_units=123 ..."
  stats=$(sed -n 's/^stat::\([a-z_]*\): *\([0-9]*\)$/\1=\2/p' "$log" | paste -sd ' ' -)
  echo "  $name: $stats"
  exit 0
fi
echo "FAIL $name: libFuzzer found a problem (log $log)"
grep -E "ERROR|SUMMARY|runtime error|Test unit written|ALARM|out-of-memory" "$log" | head -8
for f in "$WORK/artifacts/"*; do
  [ -f "$f" ] && echo "  reproducer: $f (rerun: $FUZZER $f)"
done
exit 1
