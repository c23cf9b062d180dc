#!/bin/sh
# Live benchmarks, measured side by side in one run (issue #3):
#   1. round trip master -> slave -> master vs a bare Fast DDS ping-pong with the
#      same types and QoS profiles;
#   2. the slave loop's period jitter vs a bare clock_nanosleep loop, the other
#      core loaded, without and with --rt.
# Usage: tests/bench/live_bench.sh [BIN_DIR] [SECONDS]   (default build/bin, 20)
set -u
BIN=${1:-build/bin}
SECS=${2:-20}
DOMAIN=$(( ($$ % 90) + 110 ))
. "$(dirname "$0")/bench_lib.sh"

# Load the other core for the whole run, bounded in time.
load_cpu1 $(( SECS * 8 + 120 ))


for mode in "" "--rt"; do
  label=${mode:-"no-rt"}
  echo "measuring $label ..." >&2
  bare=$("$BIN/loop_jitter_baseline" "$SECS" $mode --cpu 0 2>/dev/null)
  "$BIN/ffteleop-slave" $mode --cpu 0 --controller tuning --domain "$DOMAIN" \
    --record "$TMP/slave$label.rec" >"$TMP/slave.log" 2>&1 &
  slave=$!
  PIDS="$PIDS $slave"
  "$BIN/ffteleop-master" $mode --cpu 0 --domain "$DOMAIN" --record "$TMP/master$label.rec" \
    --duration "$SECS" >"$TMP/master.log" 2>&1
  kill -TERM "$slave"
  wait "$slave" 2>/dev/null
  live=$("$BIN/recording_jitter" "$TMP/slave$label.rec" "$TMP/master$label.rec")
  slave_line=$(echo "$live" | grep '^slave')
  echo "loop jitter |period - 1 ms| [$label, other core loaded] (us):"
  printf "  %-8s p50 %7s  p99 %7s  max %8s  overruns %s\n" bare \
    "$(field "$bare" p50_us)" "$(field "$bare" p99_us)" "$(field "$bare" max_us)" "$(field "$bare" overruns)"
  printf "  %-8s p50 %7s  p99 %7s  max %8s  overruns %s\n" slave \
    "$(field "$slave_line" p50_us)" "$(field "$slave_line" p99_us)" "$(field "$slave_line" max_us)" "$(field "$slave_line" overruns)"
  echo "  ratio slave/bare: p50 $(ratio "$(field "$slave_line" p50_us)" "$(field "$bare" p50_us)")  p99 $(ratio "$(field "$slave_line" p99_us)" "$(field "$bare" p99_us)")"
  if [ "$label" = "--rt" ]; then RT_LIVE=$live; fi
done

# Bare ping-pong: same topics, types and profiles; the reply comes from the data callback.
"$BIN/dds_pingpong" --role pong --domain "$DOMAIN" --count $(( SECS * 1000 )) >"$TMP/pong.log" 2>&1 &
PIDS="$PIDS $!"
ping=$("$BIN/dds_pingpong" --role ping --domain "$DOMAIN" --count $(( SECS * 1000 )) 2>&1 | tail -5)
ping_p50=$(echo "$ping" | grep -o 'p50[ =]*[0-9.]*' | grep -o '[0-9.]*$' | head -1)
ping_p99=$(echo "$ping" | grep -o 'p99[ =]*[0-9.]*' | grep -o '[0-9.]*$' | head -1)
transport=$(echo "$RT_LIVE" | grep '^transport_rtt')
echo_rtt=$(echo "$RT_LIVE" | grep '^echo_rtt')
echo "round trip, --rt (us):"
echo "  bare ping-pong      p50 $ping_p50  p99 $ping_p99"
echo "  ffteleop transport  p50 $(field "$transport" p50_us)  p99 $(field "$transport" p99_us)   (command leg + echoing state leg)"
echo "  ffteleop echo       p50 $(field "$echo_rtt" p50_us)  p99 $(field "$echo_rtt" p99_us)   (includes up to a period waiting in each 1 kHz loop)"
echo "  ratio transport/bare: p50 $(ratio "$(field "$transport" p50_us)" "$ping_p50")  p99 $(ratio "$(field "$transport" p99_us)" "$ping_p99")"
