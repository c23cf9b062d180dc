#!/bin/sh
# Long fuzzing runs: each libFuzzer target for SECONDS (default 30, what the
# CTest tests fuzz_* give them in CI). Uses the clang ASan + UBSan + fuzz
# build of deploy/run-tests.sh (build-asan-clang/, or FFTELEOP_FUZZ_BUILD),
# configuring it if needed and building only the fuzz targets, then fuzzes
# netem_spec, config and recording with tests/fuzz/fuzz-target.sh. Each
# target's corpus starts from its seeds (tests/fuzz/corpus/<target>, never
# written) and keeps growing across runs in <build>/fuzz/<target>/corpus. A
# crash, leak, sanitizer report or timeout fails the script; the reproducer
# is <build>/fuzz/<target>/artifacts/crash-* (or leak-, timeout-, oom-).
# Usage: tests/fuzz/run-fuzzers.sh [SECONDS] [TARGET...]
set -u
SECS=${1:-30}
[ $# -gt 0 ] && shift
TARGETS=${*:-netem_spec config recording}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${FFTELEOP_FUZZ_BUILD:-"$ROOT/build-asan-clang"}
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DFFTELEOP_FUZZ=ON -DFFTELEOP_BUILD_BENCHMARKS=OFF -DFFTELEOP_BUILD_LIVE_TESTS=OFF >/dev/null ||
    exit 1
fi
for t in $TARGETS; do
  cmake --build "$BUILD" --target "${t}_fuzz" >"$BUILD/build-$t.log" 2>&1 ||
    { tail -20 "$BUILD/build-$t.log"; exit 1; }
done
fail=0
for t in $TARGETS; do
  "$ROOT/tests/fuzz/fuzz-target.sh" "$BUILD/bin/${t}_fuzz" "$ROOT/tests/fuzz/corpus/$t" \
    "$BUILD/fuzz/$t" "$SECS" || fail=1
done
exit $fail
