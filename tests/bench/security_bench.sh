#!/bin/sh
# DDS Security overhead (issue #6), side by side in one run: master and slave
# --rt on CPU 0 (the other core loaded), without and with --secure (PKI-DH,
# Access-Permissions, AES-GCM-GMAC on every sample): round trip (transport
# legs, and the echo) and the slave loop's period jitter, as ratios on/off.
# Usage: tests/bench/security_bench.sh [BIN_DIR] [SECONDS]
set -u
BIN=${1:-build/bin}
SECS=${2:-20}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
DOMAIN=$(( ($$ % 90) + 110 ))
. "$(dirname "$0")/bench_lib.sh"
"$ROOT/deploy/security/make-pki.sh" --no-netem --master-domain "$DOMAIN" "$TMP/pki" >/dev/null 2>&1 || { echo "make-pki.sh failed"; exit 1; }
load_cpu1 $(( SECS * 3 + 120 ))

run() { # run LABEL [--secure DIR] -> recording_jitter's lines
  label=$1; shift
  "$BIN/ffteleop-slave" --rt --cpu 0 --controller tuning --domain "$DOMAIN" "$@" \
    --record "$TMP/$label-slave.rec" >"$TMP/$label-slave.log" 2>&1 &
  slave=$!
  PIDS="$PIDS $slave"
  "$BIN/ffteleop-master" --rt --cpu 0 --domain "$DOMAIN" "$@" --duration "$SECS" \
    --record "$TMP/$label-master.rec" >"$TMP/$label-master.log" 2>&1
  kill -TERM "$slave"
  wait "$slave" 2>/dev/null
  "$BIN/recording_jitter" "$TMP/$label-slave.rec" "$TMP/$label-master.rec"
}
echo "measuring without and with DDS Security ($SECS s each) ..." >&2
off=$(run off)
on=$(run on --secure "$TMP/pki")
echo "DDS Security on / off (--rt, CPU 0, other core loaded; us):"
for what in transport_rtt echo_rtt slave; do
  a=$(echo "$off" | grep "^$what ")
  b=$(echo "$on" | grep "^$what ")
  printf "  %-14s off p50 %7s p99 %7s | on p50 %7s p99 %7s | ratio p50 %s p99 %s\n" "$what" \
    "$(field "$a" p50_us)" "$(field "$a" p99_us)" "$(field "$b" p50_us)" "$(field "$b" p99_us)" \
    "$(ratio "$(field "$b" p50_us)" "$(field "$a" p50_us)")" \
    "$(ratio "$(field "$b" p99_us)" "$(field "$a" p99_us)")"
done
