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
(cd "$ROOT/build" && ctest --output-on-failure --parallel "$JOBS" --timeout 600)

if [ "${FFTELEOP_SKIP_SANITIZERS:-0}" != 1 ]; then
  # FFTELEOP_FUZZ=ON implies FFTELEOP_SANITIZE: one build serves both.
  BUILD_DIR="$ROOT/build-asan-clang" CC=clang CXX=clang++ "$ROOT/deploy/build.sh" \
    -DFFTELEOP_FUZZ=ON -DFFTELEOP_BUILD_BENCHMARKS=OFF -DFFTELEOP_BUILD_LIVE_TESTS=OFF
  (cd "$ROOT/build-asan-clang" &&
    ctest --output-on-failure --parallel "$JOBS" --timeout 900 -L 'unit|integration|fuzz')
fi
echo "run-tests: all passed"
