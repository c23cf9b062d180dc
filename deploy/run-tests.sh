#!/bin/sh
# The whole test suite: installs, builds (with -Werror), runs every CTest test,
# then builds again with clang, ASan + UBSan and the libFuzzer targets
# (build-asan-clang/) and runs the unit and integration tests under the
# sanitizers plus each fuzzer for 30 s (label fuzz).
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
JOBS=$(nproc)
"$ROOT/deploy/install-deps.sh"
"$ROOT/deploy/build.sh"
# Live gtest cases run through tests/support/rerun_on_stall.sh: one that fails
# while its recordings show a stall of a 1 kHz loop is run once more and logged
# to build/Testing/reruns.log (docs/testing.md), printed at the end, pass or fail.
RERUNS="$ROOT/build/Testing/reruns.log"
mkdir -p "$ROOT/build/Testing"
rm -rf "$ROOT/build/Testing/live-tmp"
: >"$RERUNS"
print_reruns() {
  if [ -s "$RERUNS" ]; then
    echo "run-tests: live tests run once more because their recordings show a stall ($RERUNS):"
    cat "$RERUNS"
  fi
}
trap print_reruns EXIT
(cd "$ROOT/build" && ctest --output-on-failure --parallel "$JOBS" --timeout 600)

if [ "${FFTELEOP_SKIP_SANITIZERS:-0}" != 1 ]; then
  # FFTELEOP_FUZZ=ON implies FFTELEOP_SANITIZE: one build serves both.
  BUILD_DIR="$ROOT/build-asan-clang" CC=clang CXX=clang++ "$ROOT/deploy/build.sh" \
    -DFFTELEOP_FUZZ=ON -DFFTELEOP_BUILD_BENCHMARKS=OFF -DFFTELEOP_BUILD_LIVE_TESTS=OFF
  (cd "$ROOT/build-asan-clang" &&
    ctest --output-on-failure --parallel "$JOBS" --timeout 900 -L 'unit|integration|fuzz')
fi
echo "run-tests: all passed"
