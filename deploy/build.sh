#!/bin/sh
# Configures and builds ffteleop into BUILD_DIR (default: build/). Extra
# arguments go to cmake's configure step, e.g. -DFFTELEOP_SANITIZE=ON.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-"$ROOT/build"}
cmake -S "$ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
cmake --build "$BUILD_DIR" --parallel "$(nproc)"
