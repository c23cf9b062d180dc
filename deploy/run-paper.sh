#!/bin/sh
# The main job: installs, builds and runs the paper experiment, then prints
# where the report is and its claim table. Extra arguments go to `ffteleop sim`.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
"$ROOT/deploy/install-deps.sh"
"$ROOT/deploy/build.sh"
OUT=${FFTELEOP_OUT:-"$ROOT/out/paper"}
mkdir -p "$OUT"
exec "$ROOT/build/lab/ffteleop" sim --controller all --report "$OUT" "$@"
