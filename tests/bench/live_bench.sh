#!/bin/sh
# Live benchmarks, measured side by side in one run (docs/realtime.md):
#   1. the slave loop's period jitter vs a bare clock_nanosleep loop, the other
#      core loaded, without and with --rt;
#   2. the transport round trip master -> slave -> master (--rt --cpu 0, the
#      other core loaded) vs a bare Fast DDS ping-pong (dds_pingpong --qos
#      bare: the live topics' QoS and transport, no deadline, no liveliness)
#      under the same scheduling: --rt --cpu 0 applied to the writing thread
#      only (--rt-scope thread, what the live programs do), and to the whole
#      process (--rt-scope process, every Fast DDS thread SCHED_FIFO on CPU 0,
#      what they did before the loop scaffold).
# Usage: tests/bench/live_bench.sh [BIN_DIR] [SECONDS] [LIVE_BIN_DIR]
#   (default build/bin, 20, BIN_DIR). LIVE_BIN_DIR: where ffteleop-master and
#   ffteleop-slave come from, e.g. an older build to compare with; the
#   baselines and the readers always come from BIN_DIR.
# LIVE_RT_EXTRA: more options for the --rt live run, e.g. "--rt-dds-priority 70"
#   (Fast DDS's threads SCHED_FIFO 70 on every CPU; dds_pingpong --rt-scope
#   split is its bare counterpart).
set -u
LIVE_RT_EXTRA=${LIVE_RT_EXTRA:-}
BIN=${1:-build/bin}
SECS=${2:-20}
LIVE_BIN=${3:-$BIN}
DOMAIN=$(( ($$ % 90) + 110 ))
. "$(dirname "$0")/bench_lib.sh"

# Load the other core for the whole run, bounded in time.
load_cpu1 $(( SECS * 8 + 120 ))


for mode in "" "--rt"; do
  label=${mode:-"no-rt"}
  extra=""
  [ "$mode" = "--rt" ] && extra=$LIVE_RT_EXTRA
  echo "measuring $label ..." >&2
  bare=$("$BIN/loop_jitter_baseline" "$SECS" $mode --cpu 0 2>/dev/null)
  "$LIVE_BIN/ffteleop-slave" $mode $extra --cpu 0 --controller tuning --domain "$DOMAIN" \
    --record "$TMP/slave$label.rec" >"$TMP/slave.log" 2>&1 &
  slave=$!
  PIDS="$PIDS $slave"
  "$LIVE_BIN/ffteleop-master" $mode $extra --cpu 0 --domain "$DOMAIN" --record "$TMP/master$label.rec" \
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

# Bare ping-pongs: the live topics' QoS and transport; the reply comes from
# the data callback. The same scheduling as the live run: both sides --rt
# --cpu 0, the other core loaded.
pingpong() { # QOS SCOPE -> "p50 p99"
  "$BIN/dds_pingpong" --role pong --domain "$DOMAIN" --count $((SECS * 1000)) --qos "$1" \
    --rt --cpu 0 --rt-scope "$2" --dds-priority 70 >"$TMP/pong.log" 2>&1 &
  pong=$!
  PIDS="$PIDS $pong"
  out=$("$BIN/dds_pingpong" --role ping --domain "$DOMAIN" --count $((SECS * 1000)) --qos "$1" \
    --rt --cpu 0 --rt-scope "$2" --dds-priority 70 2>&1 | tail -5)
  wait "$pong" 2>/dev/null
  p50=$(echo "$out" | grep -o 'p50[ =]*[0-9.]*' | grep -o '[0-9.]*$' | head -1)
  p99=$(echo "$out" | grep -o 'p99[ =]*[0-9.]*' | grep -o '[0-9.]*$' | head -1)
  echo "$p50 $p99"
}
echo "measuring the ping-pongs ..." >&2
set -- $(pingpong bare thread)
thread_p50=$1 thread_p99=$2
set -- $(pingpong bare process)
process_p50=$1 process_p99=$2
set -- $(pingpong bare split)
split_p50=$1 split_p99=$2
set -- $(pingpong profiles thread)
profiles_p50=$1 profiles_p99=$2

transport=$(echo "$RT_LIVE" | grep '^transport_rtt')
wire=$(echo "$RT_LIVE" | grep '^wire_rtt')
to_write=$(echo "$RT_LIVE" | grep '^tick_to_write')
echo_rtt=$(echo "$RT_LIVE" | grep '^echo_rtt')
t50=$(field "$transport" p50_us)
t99=$(field "$transport" p99_us)
w50=$(field "$wire" p50_us)
w99=$(field "$wire" p99_us)
echo "round trip, --rt --cpu 0, other core loaded (us):"
echo "  bare ping-pong, RT on the writing thread only   p50 $thread_p50  p99 $thread_p99   (the live programs' scheduling)"
echo "  bare ping-pong, RT on every thread (process)    p50 $process_p50  p99 $process_p99"
echo "  bare ping-pong, split (DDS threads FIFO 70, all CPUs) p50 $split_p50  p99 $split_p99   (--rt-dds-priority 70)"
echo "  ping-pong with the ffteleop QoS profiles         p50 $profiles_p50  p99 $profiles_p99   (deadline, liveliness)"
echo "  ffteleop transport  p50 $t50  p99 $t99   (command leg + echoing state leg, from each sample's tick stamp)"
echo "  ffteleop wire       p50 $w50  p99 $w99   (the same legs from Fast DDS's source stamp, taken in write())"
echo "  ffteleop tick->write p50 $(field "$to_write" p50_us)  p99 $(field "$to_write" p99_us)   (both senders' work before write())"
echo "  ffteleop echo       p50 $(field "$echo_rtt" p50_us)  p99 $(field "$echo_rtt" p99_us)   (includes up to a period waiting in each 1 kHz loop)"
echo "  ratio transport/bare(thread): p50 $(ratio "$t50" "$thread_p50")  p99 $(ratio "$t99" "$thread_p99")"
echo "  ratio wire/bare(thread):      p50 $(ratio "$w50" "$thread_p50")  p99 $(ratio "$w99" "$thread_p99")"
echo "  ratio transport/bare(process): p50 $(ratio "$t50" "$process_p50")  p99 $(ratio "$t99" "$process_p99")"
echo "  ratio transport/bare(split):   p50 $(ratio "$t50" "$split_p50")  p99 $(ratio "$t99" "$split_p99")"
echo "  ratio wire/bare(split):        p50 $(ratio "$w50" "$split_p50")  p99 $(ratio "$w99" "$split_p99")"
echo "  (live --rt run: --rt --cpu 0 ${LIVE_RT_EXTRA:-with no --rt-dds-priority})"
