#!/bin/sh
# ffteleop-netem's run-time reload (SIGUSR1) and its stop signals, live on
# loopback with a real slave and master:
#  1. a reload whose config names a FIFO, /dev/zero or an oversized file as
#     its trace, or whose config is itself a FIFO, is refused at once with a
#     message naming the file, and forwarding goes on with the running specs;
#     a good config then switches the specs;
#  2. --config naming a FIFO at start: exit 2 at once, naming the file;
#  3. SIGHUP (a closed terminal) stops the relay like SIGTERM: exit 0, final
#     statistics printed, --stats-json written with stop_signal 1.
# Usage: netem_reload_test.sh BIN_DIR DOMAIN   (uses DOMAIN and DOMAIN + 1)
set -u
BIN=$1
DOMAIN=${2:-86}
D1=$((DOMAIN + 1))
. "$(dirname "$0")/../support/scratch.sh"
. "$(dirname "$0")/../support/check.sh"

CONFIG="$TMP/netem.pbtxt"
config() { # config FORWARD_SPEC: written whole, then moved into place
  printf 'forward: "%s"\nbackward: "delay 10ms"\n' "$1" >"$CONFIG.new" && mv -f "$CONFIG.new" "$CONFIG"
}
config "delay 10ms"
LOG="$TMP/netem.log"
"$BIN/ffteleop-slave" --controller tuning --domain "$D1" --record "$TMP/slave.rec" \
  >"$TMP/slave.log" 2>&1 &
PIDS="$PIDS $!"
"$BIN/ffteleop-netem" --master-domain "$DOMAIN" --slave-domain "$D1" --config "$CONFIG" \
  --stats-interval-s 0.2 --stats-json "$TMP/netem.json" --wait-for-slave-ms 30000 >"$LOG" 2>&1 &
NETEM=$!
PIDS="$PIDS $NETEM"
"$BIN/ffteleop-master" --domain "$DOMAIN" --duration 60 --record "$TMP/master.rec" \
  >"$TMP/master.log" 2>&1 &
PIDS="$PIDS $!"

# forwarded: commands netem has forwarded so far (its latest statistics line).
forwarded() { sed -n 's/.*forward: [0-9]* in, \([0-9]*\) out.*/\1/p' "$LOG" | tail -1; }
# wait_for PATTERN COUNT SECONDS: until LOG has COUNT lines matching PATTERN.
wait_for() {
  i=0
  while [ "$(grep -c -- "$1" "$LOG")" -lt "$2" ]; do
    i=$((i + 1))
    [ $i -gt $(($3 * 10)) ] && return 1
    sleep 0.1
  done
}
# still_forwarding: the count grows within a second.
still_forwarding() {
  before=$(forwarded)
  sleep 1
  after=$(forwarded)
  [ -n "$before" ] && [ -n "$after" ] && [ "$after" -gt $((before + 500)) ] ||
    { echo "  forwarded $before, then $after a second later"; return 1; }
}

wait_for "; forwarding" 1 30
check "netem forwards between master and slave" wait_for "forward: [0-9]* in, [1-9]" 1 30 ||
  { tail -5 "$LOG" "$TMP/slave.log" "$TMP/master.log"; exit 1; }

mkfifo "$TMP/fifo.csv"
truncate -s 17M "$TMP/big.csv"
kept=0
# refused LABEL FORWARD_SPEC EXPECTED_TEXT: a reload that must keep the specs.
refused() {
  config "$2"
  kept=$((kept + 1))
  kill -USR1 "$NETEM"
  check "reload with $1: refused within 2 s" wait_for "SIGUSR1: kept the running specs" "$kept" 2
  check "reload with $1: the message says why ($3)" \
    sh -c "grep 'SIGUSR1: kept the running specs' '$LOG' | tail -1 | grep -qF -- '$3'" ||
    grep 'SIGUSR1' "$LOG" | tail -1
  check "reload with $1: forwarding goes on" still_forwarding
}
refused "a FIFO as trace" "trace $TMP/fifo.csv" "$TMP/fifo.csv: not a regular file (a FIFO)"
refused "/dev/zero as trace" "trace /dev/zero" "/dev/zero: not a regular file (a character device)"
refused "a 17 MiB trace" "trace $TMP/big.csv" "$TMP/big.csv: larger than 16 MiB"
refused "a bad spec" "delay 10ms limit 0" "expected a limit"
rm -f "$CONFIG"
mkfifo "$CONFIG"
kept=$((kept + 1))
kill -USR1 "$NETEM"
check "reload of a config that is a FIFO: refused within 2 s" \
  wait_for "SIGUSR1: kept the running specs: $CONFIG: not a regular file (a FIFO)" 1 2
check "reload of a config that is a FIFO: forwarding goes on" still_forwarding
rm -f "$CONFIG"
config "delay 20ms limit 500"
kill -USR1 "$NETEM"
check "a good reload switches the specs" \
  wait_for "SIGUSR1: new specs from $CONFIG forward 'delay 20ms limit 500'" 1 5
check "after the reloads netem is still running" kill -0 "$NETEM"

# 2. A FIFO as --config at start.
mkfifo "$TMP/start.fifo"
timeout 10 "$BIN/ffteleop-netem" --master-domain "$((DOMAIN + 2))" --slave-domain "$((DOMAIN + 3))" \
  --config "$TMP/start.fifo" >"$TMP/start.log" 2>&1
rc=$?
check "--config FIFO at start: exit 2 at once" [ "$rc" -eq 2 ] || cat "$TMP/start.log"
check "--config FIFO at start: the message names it" \
  grep -qF "$TMP/start.fifo: not a regular file (a FIFO)" "$TMP/start.log"

# 3. SIGHUP stops it.
kill -HUP "$NETEM"
i=0
while kill -0 "$NETEM" 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
check "SIGHUP stops netem within 10 s" sh -c "! kill -0 $NETEM 2>/dev/null"
wait "$NETEM"
rc=$?
check "SIGHUP: exit status 0" [ "$rc" -eq 0 ] || tail -3 "$LOG"
check "SIGHUP: --stats-json written, stop_signal 1" grep -q '"stop_signal": 1}' "$TMP/netem.json"
[ $fail -eq 0 ] && echo "all netem reload checks passed"
exit $fail
