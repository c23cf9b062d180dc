#!/bin/sh
# Runs each libFuzzer target for SECONDS (default 30, what CI gives them):
# configures and builds build-fuzz/ with clang and FFTELEOP_FUZZ=ON if needed,
# then fuzzes netem_spec, config and recording from their seed corpus
# (tests/fuzz/corpus/<target>, copied into build-fuzz/corpus/<target>, which
# keeps growing across runs). A crash, leak, sanitizer report or timeout
# fails the script; the reproducer is build-fuzz/artifacts/<target>/crash-*
# (rerun it: build-fuzz/bin/<target>_fuzz FILE).
# Usage: tests/fuzz/run-fuzzers.sh [SECONDS] [TARGET...]
set -u
SECS=${1:-30}
[ $# -gt 0 ] && shift
TARGETS=${*:-netem_spec config recording}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${FFTELEOP_FUZZ_BUILD:-"$ROOT/build-fuzz"}
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CXX=clang++ cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DFFTELEOP_FUZZ=ON -DFFTELEOP_BUILD_BENCHMARKS=OFF -DFFTELEOP_BUILD_LIVE_TESTS=OFF >/dev/null ||
    exit 1
fi
for t in $TARGETS; do
  cmake --build "$BUILD" --target "${t}_fuzz" >"$BUILD/build-$t.log" 2>&1 ||
    { tail -20 "$BUILD/build-$t.log"; exit 1; }
done
fail=0
for t in $TARGETS; do
  corpus="$BUILD/corpus/$t"
  artifacts="$BUILD/artifacts/$t/"
  mkdir -p "$corpus" "$artifacts"
  cp -n "$ROOT/tests/fuzz/corpus/$t/"* "$corpus/" 2>/dev/null
  echo "fuzzing $t for $SECS s ..."
  if "$BUILD/bin/${t}_fuzz" -max_total_time="$SECS" -timeout=10 -rss_limit_mb=2048 \
      -max_len=65536 -print_final_stats=1 -artifact_prefix="$artifacts" "$corpus" \
      >"$BUILD/fuzz-$t.log" 2>&1; then
    grep -E "^stat::number_of_executed_units|^stat::new_units_added" "$BUILD/fuzz-$t.log" |
      sed "s/^/  $t: /"
  else
    echo "FAIL $t: see $BUILD/fuzz-$t.log and $artifacts"
    grep -E "ERROR|SUMMARY|Test unit written" "$BUILD/fuzz-$t.log" | head -5
    fail=1
  fi
done
exit $fail
