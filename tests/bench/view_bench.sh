#!/bin/sh
# What watching costs (docs/view.md, "Cost"), side by side in one run: master
# and slave --rt on CPU 0 (the other core loaded), without ffteleop-view and
# with it attached plus one headless Chromium on its page and one Foxglove
# WebSocket client subscribed to every channel; rounds alternate off/on so
# that drifts of a shared machine fall on both. Reported: the slave loop's
# period jitter and the master -> slave -> master round trips (from the
# recordings, recording_jitter), their ratios on/off, and the view's CPU use
# at the 1 kHz state rate.
# Usage: tests/bench/view_bench.sh [BIN_DIR] [SECONDS] [ROUNDS]
#   (default build/bin, 20, 2). Needs node, tests/clients/node_modules and
#   /usr/bin/chromium (deploy/install-deps.sh).
set -u
BIN=${1:-build/bin}
SECS=${2:-20}
ROUNDS=${3:-2}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
DOMAIN=$(( ($$ % 90) + 110 ))
. "$(dirname "$0")/bench_lib.sh"
command -v node >/dev/null && [ -d "$ROOT/tests/clients/node_modules" ] && [ -x /usr/bin/chromium ] ||
  { echo "view_bench: needs node, tests/clients/node_modules and chromium (deploy/install-deps.sh)"; exit 1; }
load_cpu1 $(( (SECS + 15) * 2 * ROUNDS + 120 ))

# cpu_ticks PID: utime + stime of a process, in clock ticks.
cpu_ticks() { awk '{ print $14 + $15 }' "/proc/$1/stat"; }

run() { # run LABEL ROUND [view] -> recording_jitter's lines (+ "view_cpu pct=")
  label=$1 round=$2 view=${3:-}
  "$BIN/ffteleop-slave" --rt --cpu 0 --controller tuning --domain "$DOMAIN" \
    --record "$TMP/$label$round-slave.rec" >"$TMP/$label$round-slave.log" 2>&1 &
  slave=$!
  PIDS="$PIDS $slave"
  if [ -n "$view" ]; then
    "$BIN/ffteleop-view" --domain "$DOMAIN" --port 0 >"$TMP/view.out" 2>"$TMP/view.log" &
    viewpid=$!
    PIDS="$PIDS $viewpid"
    i=0
    until url=$(sed -n 's/^ffteleop-view: \(http:[^ ]*\).*/\1/p' "$TMP/view.out") && [ -n "$url" ]; do
      i=$((i + 1))
      [ $i -gt 100 ] && { echo "view_bench: ffteleop-view did not start: $(cat "$TMP/view.log")" >&2; exit 1; }
      sleep 0.1
    done
    node "$ROOT/tests/bench/view_bench_clients.mjs" "$url" $((SECS + 4)) >"$TMP/clients.log" 2>&1 &
    clients=$!
    PIDS="$PIDS $clients"
    sleep 3  # the browser and the client connected before the measured run starts
    t0=$(cpu_ticks "$viewpid")
    w0=$(date +%s.%N)
  fi
  "$BIN/ffteleop-master" --rt --cpu 0 --domain "$DOMAIN" --duration "$SECS" \
    --record "$TMP/$label$round-master.rec" >"$TMP/$label$round-master.log" 2>&1
  if [ -n "$view" ]; then
    t1=$(cpu_ticks "$viewpid")
    w1=$(date +%s.%N)
    wait "$clients" || { echo "view_bench: the clients failed: $(tail -3 "$TMP/clients.log")" >&2; exit 1; }
    kill -TERM "$viewpid"
    wait "$viewpid" 2>/dev/null
    awk -v a="$t0" -v b="$t1" -v s="$w0" -v e="$w1" -v hz="$(getconf CLK_TCK)" \
      'BEGIN { printf "view_cpu pct=%.1f\n", 100 * (b - a) / hz / (e - s) }'
    grep '^clients' "$TMP/clients.log"
  fi
  kill -TERM "$slave"
  wait "$slave" 2>/dev/null
  "$BIN/recording_jitter" "$TMP/$label$round-slave.rec" "$TMP/$label$round-master.rec"
}

echo "measuring without and with ffteleop-view ($ROUNDS rounds of $SECS s each) ..." >&2
off="" on=""
r=1
while [ $r -le "$ROUNDS" ]; do
  off="$off
$(run off $r)"
  on="$on
$(run on $r view)"
  r=$((r + 1))
done
# median LINES WHAT FIELD: the median over the rounds of a field.
median() {
  echo "$1" | grep "^$2 " | while read -r line; do field "$line" "$3"; done | sort -g |
    awk '{ v[NR] = $1 } END { if (NR == 0) print "n/a"; else if (NR % 2) print v[(NR + 1) / 2]; else printf "%.1f", (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
echo "ffteleop-view attached / not (--rt, CPU 0, other core loaded; median of $ROUNDS rounds; us):"
for what in transport_rtt echo_rtt slave; do
  a50=$(median "$off" "$what" p50_us) a99=$(median "$off" "$what" p99_us)
  b50=$(median "$on" "$what" p50_us) b99=$(median "$on" "$what" p99_us)
  printf "  %-14s off p50 %7s p99 %7s | on p50 %7s p99 %7s | ratio p50 %s p99 %s\n" "$what" \
    "$a50" "$a99" "$b50" "$b99" "$(ratio "$b50" "$a50")" "$(ratio "$b99" "$a99")"
done
echo "$on" | grep '^view_cpu' | tr '\n' ' ' | sed 's/^/  view CPU (% of one core) per round: /'
echo
echo "$on" | grep '^clients' | sed 's/^/  /'
