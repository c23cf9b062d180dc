#!/bin/sh
# The whole test suite: installs, builds (with -Werror), runs every CTest test.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
"$ROOT/deploy/install-deps.sh"
"$ROOT/deploy/build.sh"
cd "$ROOT/build"
exec ctest --output-on-failure --parallel "$(nproc)" --timeout 600
