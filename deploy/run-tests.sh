#!/bin/sh
# The whole test suite: installs, builds (with -Werror), runs every CTest test,
# then runs the unit and integration tests again under ASan + UBSan.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
JOBS=$(nproc)
"$ROOT/deploy/install-deps.sh"
"$ROOT/deploy/build.sh"
(cd "$ROOT/build" && ctest --output-on-failure --parallel "$JOBS" --timeout 600)

if [ "${FFTELEOP_SKIP_SANITIZERS:-0}" != 1 ]; then
  BUILD_DIR="$ROOT/build-asan" "$ROOT/deploy/build.sh" \
    -DFFTELEOP_SANITIZE=ON -DFFTELEOP_BUILD_BENCHMARKS=OFF -DFFTELEOP_BUILD_LIVE_TESTS=OFF
  (cd "$ROOT/build-asan" &&
    ctest --output-on-failure --parallel "$JOBS" --timeout 900 -L 'unit|integration')
fi
echo "run-tests: all passed"
