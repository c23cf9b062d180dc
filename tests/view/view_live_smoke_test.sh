#!/bin/sh
# ffteleop-view live (docs/view.md, "Tests"): slave on DOMAIN + 1,
# ffteleop-netem (10 ms each way) between it and the master on DOMAIN, and the
# view on both domains. A minimal WebSocket client (view_smoke_client.mjs)
# checks the advertised channels and their schemas, that /slave/state,
# /slave/command, /master/state and /link frames arrive at the loops' 1 kHz
# and /netem/stats ones at netem's 1 Hz per direction, each with log time =
# the sample's stamp_ns. Then SIGTERM: exit 0, --stats-json counts. Prints the view's CPU
# use over the run (from /proc/PID/stat).
# Usage: view_live_smoke_test.sh BIN_DIR DOMAIN   (uses DOMAIN and DOMAIN + 1)
set -u
BIN=$1
DOMAIN=${2:-216}
D1=$((DOMAIN + 1))
HERE=$(cd "$(dirname "$0")" && pwd)
. "$HERE/../support/scratch.sh"
. "$HERE/../support/check.sh"
if ! command -v node >/dev/null || [ ! -d "$HERE/../clients/node_modules/ws" ]; then
  echo "SKIP: needs node and tests/clients/node_modules (deploy/install-deps.sh)"
  exit 77
fi

"$BIN/ffteleop-slave" --controller tuning --domain "$D1" --duration 20 --record "$TMP/slave.rec" \
  >"$TMP/slave.log" 2>&1 &
PIDS="$PIDS $!"
"$BIN/ffteleop-netem" --master-domain "$DOMAIN" --slave-domain "$D1" --forward "delay 10ms" \
  --backward "delay 10ms" --stats-interval-s 0 --duration 20 --wait-for-slave-ms 15000 \
  >"$TMP/netem.log" 2>&1 &
PIDS="$PIDS $!"
"$BIN/ffteleop-view" --domain "$DOMAIN" --slave-domain "$D1" --port 0 \
  --stats-json "$TMP/view.json" >"$TMP/view.out" 2>"$TMP/view.log" &
VIEW=$!
PIDS="$PIDS $VIEW"
"$BIN/ffteleop-master" --domain "$DOMAIN" --duration 12 --record "$TMP/master.rec" \
  >"$TMP/master.log" 2>&1 &
PIDS="$PIDS $!"

i=0
until PORT=$(sed -n 's|^ffteleop-view: http://127\.0\.0\.1:\([0-9]*\)/ .*|\1|p' "$TMP/view.out") &&
  [ -n "$PORT" ]; do
  i=$((i + 1))
  if [ $i -gt 150 ]; then
    echo "FAIL ffteleop-view did not print its ready line"; cat "$TMP/view.log"; exit 1
  fi
  sleep 0.1
done
# ticks: the view's user + system CPU time so far, in clock ticks.
ticks() { awk '{ print $14 + $15 }' "/proc/$VIEW/stat"; }
t0=$(ticks)
s0=$(date +%s.%N)
i=0  # until the master runs (it starts once the slave has matched through netem)
until grep -q "forwarding" "$TMP/netem.log" || [ $i -gt 150 ]; do i=$((i + 1)); sleep 0.1; done
sleep 1

timeout 30 node "$HERE/view_smoke_client.mjs" "ws://127.0.0.1:$PORT" 3 \
  /slave/state /master/state /link /slave/command /netem/stats >"$TMP/client.json"
status=$?
check "the client sees the channels and the frames of /slave/state, /master/state, /link..." \
  [ $status -eq 0 ] || { tail -n 5 "$TMP/view.log" "$TMP/netem.log" "$TMP/master.log"; }
cat "$TMP/client.json"
t1=$(ticks)
s1=$(date +%s.%N)
has() { grep -qF -- "$1" "$TMP/client.json"; }
check "advertised: the seven two-domain channels" has \
  '"topics":["/batch","/link","/master/command","/master/state","/netem/stats","/slave/command","/slave/state"]'
check "schemas: recording.proto's SlaveState on /slave/state" has \
  '"/slave/state":"ffteleop.record.SlaveState"'
check "schemas: ForceCommand on /master/command" has '"/master/command":"ffteleop.record.ForceCommand"'
check "schemas: LinkDelay on /link" has '"/link":"ffteleop.view.LinkDelay"'
check "schemas: NetemStats on /netem/stats" has '"/netem/stats":"ffteleop.view.NetemStats"'
check "schemas: Batch on /batch" has '"/batch":"ffteleop.view.Batch"'
check "encodings: protobuf only" has '"encodings":["protobuf/protobuf"]'
check "server name" has '"server":"ffteleop-view"'
# count TOPIC: frames the client counted in its 3 s.
count() { sed -n "s|.*\"counts\":{.*\"$1\":\([0-9]*\).*|\1|p" "$TMP/client.json"; }
# The streams flow (a tenth of 1 kHz at least: without --rt, on a loaded
# machine, the loops themselves lose ticks; their rate is the live tests').
for topic in /slave/state /master/state /slave/command; do
  n=$(count "$topic")
  check "$topic: >= 300 frames in 3 s of a 1 kHz stream (got ${n:-none})" [ "${n:-0}" -ge 300 ]
done
n=$(count /link)
check "/link: >= 600 frames in 3 s (commands and states; got ${n:-none})" [ "${n:-0}" -ge 600 ]
# between LOW HIGH KEY: /link's median KEY (seconds) is within [LOW, HIGH].
between() {
  node -e 'const j = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
    const v = j.link_median_s[process.argv[4]];
    console.log(`  median ${process.argv[4]}: ${v} s`);
    process.exit(v !== null && v >= Number(process.argv[2]) && v <= Number(process.argv[3]) ? 0 : 1);' \
    "$TMP/client.json" "$@"
}
# netem adds 10 ms each way (same host: one clock).
check "/link: commands' one-way delay 10-60 ms" between 0.010 0.060 forward
check "/link: states' one-way delay 10-60 ms" between 0.010 0.060 backward
check "/link: round trip 20-120 ms" between 0.020 0.120 round_trip
n=$(count /netem/stats)
# netem publishes both directions once a second; the last pair (transient
# local) comes at subscription.
check "/netem/stats: >= 4 frames in 3 s (got ${n:-none})" [ "${n:-0}" -ge 4 ]

kill -TERM "$VIEW"
wait "$VIEW"
status=$?
check "SIGTERM: the view exits 0" [ $status -eq 0 ] || { echo "  exit $status"; tail "$TMP/view.log"; }
cat "$TMP/view.json"
check "--stats-json: /slave/state received" grep -q '"/slave/state": {"id": 4, "received": [1-9]' \
  "$TMP/view.json"
check "--stats-json: messages sent to the client" grep -q '"messages_sent": [1-9]' "$TMP/view.json"
hz=$(getconf CLK_TCK)
echo "ffteleop-view CPU over the client's run: $(echo "$t0 $t1 $s0 $s1 $hz" |
  awk '{ printf "%.1f %% of one core (%.2f s CPU in %.2f s)", 100 * ($2 - $1) / $5 / ($4 - $3), ($2 - $1) / $5, $4 - $3 }')"
exit $fail
