#!/bin/sh
# The main job: installs, builds and runs the paper experiment, offline
# (deterministic simulator, literal and calibrated parameters) and then live
# (ffteleop-master, ffteleop-netem with 100 ms each way, ffteleop-slave as
# separate processes on localhost, the three controllers one after another,
# about 4 minutes), and prints where the reports are and their claim tables.
# Extra arguments go to `ffteleop run` (e.g. --netem-forward 'delay 100ms 5ms').
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
"$ROOT/deploy/install-deps.sh"
"$ROOT/deploy/build.sh"
OUT=${FFTELEOP_OUT:-"$ROOT/out/paper"}
BIN="$ROOT/build/bin"
mkdir -p "$OUT"
"$BIN/ffteleop" sim --controller all --report "$OUT/offline"
echo
exec "$BIN/ffteleop" run --controller all --rt --out "$OUT/live" "$@"
