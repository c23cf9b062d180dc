#!/bin/sh
# ffteleop-netem benchmarks, measured side by side in one run (issue #4):
#   1. latency netem adds at "delay 0ms": one-way and transport round trip of
#      master -> slave -> master direct vs through netem, same run;
#   2. release error (actual - scheduled instant) at 1 kHz in both directions
#      at "delay 100ms", the other core loaded.
# All processes --rt on CPU 0 (netem at priority 90, above master and slave),
# a busy loop on CPU 1. Usage: tests/bench/netem_bench.sh [BIN_DIR] [SECONDS]
set -u
BIN=${1:-build/bin}
SECS=${2:-20}
M=$(( ($$ % 80) + 110 ))
S=$(( M + 1 ))
. "$(dirname "$0")/bench_lib.sh"

load_cpu1 $(( SECS * 4 + 120 ))

diff_us() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%+.1f", a - b }'; }
json_field() { # json_field FILE DIRECTION OBJECT KEY
  /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]][sys.argv[3]][sys.argv[4]])" "$@"
}

# run LABEL FORWARD BACKWARD: master + slave (+ netem when FORWARD is not "-").
run() {
  label=$1
  slave_domain=$M
  if [ "$2" != "-" ]; then slave_domain=$S; fi
  "$BIN/ffteleop-slave" --rt --cpu 0 --controller tuning --domain "$slave_domain" \
    --record "$TMP/$label-slave.rec" >"$TMP/$label-slave.log" 2>&1 &
  slave=$!
  PIDS="$PIDS $slave"
  netem=""
  if [ "$2" != "-" ]; then
    "$BIN/ffteleop-netem" --rt --rt-priority 90 --cpu 0 --master-domain "$M" --slave-domain "$S" \
      --forward "$2" --backward "$3" --stats-json "$TMP/$label-netem.json" --stats-interval-s 0 \
      >"$TMP/$label-netem.log" 2>&1 &
    netem=$!
    PIDS="$PIDS $netem"
  fi
  "$BIN/ffteleop-master" --rt --cpu 0 --domain "$M" --record "$TMP/$label-master.rec" \
    --duration "$SECS" >"$TMP/$label-master.log" 2>&1
  kill -TERM "$slave" $netem
  wait "$slave" $netem 2>/dev/null
  "$BIN/recording_jitter" "$TMP/$label-slave.rec" "$TMP/$label-master.rec"
}

echo "measuring direct, netem 'delay 0ms', netem 'delay 100ms', bare loop ($SECS s each) ..." >&2
direct=$(run direct - -)
zero=$(run zero "delay 0ms" "delay 0ms")
run hundred "delay 100ms" "delay 100ms" >/dev/null
# The machine's own timer wake-up under the same scheduling: a bare
# clock_nanosleep loop's |period - 1 ms|, the floor any release can reach.
bare=$("$BIN/loop_jitter_baseline" "$SECS" --rt --cpu 0 2>/dev/null)

echo "added latency of netem at 'delay 0ms' (us; --rt, other core loaded):"
for what in forward backward transport_rtt; do
  d=$(echo "$direct" | grep "^$what ")
  z=$(echo "$zero" | grep "^$what ")
  printf "  %-14s direct p50 %7s p99 %7s | netem p50 %7s p99 %7s | added p50 %7s p99 %7s\n" "$what" \
    "$(field "$d" p50_us)" "$(field "$d" p99_us)" "$(field "$z" p50_us)" "$(field "$z" p99_us)" \
    "$(diff_us "$(field "$z" p50_us)" "$(field "$d" p50_us)")" \
    "$(diff_us "$(field "$z" p99_us)" "$(field "$d" p99_us)")"
done
echo "release error at 1 kHz, 'delay 100ms' (us; actual - scheduled):"
for dir in forward backward; do
  printf "  %-9s p50 %6s  p99 %6s  max %8s  (%s releases)\n" "$dir" \
    "$(json_field "$TMP/hundred-netem.json" $dir release_error_us p50)" \
    "$(json_field "$TMP/hundred-netem.json" $dir release_error_us p99)" \
    "$(json_field "$TMP/hundred-netem.json" $dir release_error_us max)" \
    "$(json_field "$TMP/hundred-netem.json" $dir release_error_us count)"
done
printf "  %-9s p50 %6s  p99 %6s  max %8s  (bare clock_nanosleep loop, |period - 1 ms|)\n" bare \
  "$(field "$bare" p50_us)" "$(field "$bare" p99_us)" "$(field "$bare" max_us)"
