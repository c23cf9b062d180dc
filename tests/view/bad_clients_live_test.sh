#!/bin/sh
# Bad clients against ffteleop-view during a live run (docs/view.md, "Tests"):
# master and slave --rt on one loopback domain, the view watching, then
# tests/clients/bad_clients.mjs: malformed frames and requests, unknown
# operations, a client that never reads, 100 clients at once, 1,000 clients
# connecting and leaving. Passes when the view answered every bad request
# with an error status, still serves afterwards, its memory stayed bounded,
# and the slave's recording shows its loop unaffected: ACTIVE throughout the
# storm, no stall of its 1 kHz loop (tests/support/stall_evidence) and no
# command deadline missed.
# Usage: bad_clients_live_test.sh BIN_DIR STALL_EVIDENCE DOMAIN
set -u
BIN=$1
STALL_EVIDENCE=$2
DOMAIN=$3
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
. "$ROOT/tests/support/scratch.sh"
. "$ROOT/tests/support/check.sh"
if ! command -v node >/dev/null || [ ! -d "$ROOT/tests/clients/node_modules" ]; then
  echo "SKIP: needs node and tests/clients/node_modules (deploy/install-deps.sh)"
  exit 77
fi

"$BIN/ffteleop-slave" --rt --controller tuning --domain "$DOMAIN" --record "$TMP/slave.rec" \
  >"$TMP/slave.log" 2>&1 &
SLAVE=$!
PIDS="$PIDS $SLAVE"
# A small per-client queue, so that the client that never reads fills it
# within the storm (the default is 4 MiB).
"$BIN/ffteleop-view" --domain "$DOMAIN" --port 0 --client-queue-kib 64 --stats-json "$TMP/view.json" \
  >"$TMP/view.out" 2>"$TMP/view.log" &
VIEW=$!
PIDS="$PIDS $VIEW"
"$BIN/ffteleop-master" --rt --domain "$DOMAIN" --duration 60 --record "$TMP/master.rec" \
  >"$TMP/master.log" 2>&1 &
MASTER=$!
PIDS="$PIDS $MASTER"

i=0
until URL=$(sed -n 's/^ffteleop-view: \(http:[^ ]*\).*/\1/p' "$TMP/view.out") && [ -n "$URL" ]; do
  i=$((i + 1))
  if [ $i -gt 150 ]; then
    echo "FAIL ffteleop-view did not print its ready line"; cat "$TMP/view.log"; exit 1
  fi
  sleep 0.1
done
sleep 2  # the loops are running and the view has seen samples

check "the view survives the bad clients and still serves" \
  timeout 120 node "$ROOT/tests/clients/bad_clients.mjs" "$URL" "$VIEW" ||
  { tail -20 "$TMP/view.log"; }
check "ffteleop-view is still running" kill -0 "$VIEW"
kill -TERM "$MASTER" "$SLAVE" 2>/dev/null
wait "$MASTER" 2>/dev/null
wait "$SLAVE" 2>/dev/null
kill -TERM "$VIEW"
check "ffteleop-view stops cleanly on SIGTERM" wait "$VIEW"
[ -f "$TMP/view.json" ] && echo "view statistics: $(tr -d '\n' <"$TMP/view.json")"
dropped=$(sed -n 's/.*"messages_dropped": *\([0-9]*\).*/\1/p' "$TMP/view.json")
check "the client that never read had messages dropped, not queued without bound ($dropped dropped)" \
  test "${dropped:-0}" -gt 0

# The slave's own record of the storm.
"$BIN/ffteleop" export "$TMP/slave.rec" --csv "$TMP/csv" >/dev/null ||
  { echo "FAIL ffteleop export --csv of the slave's recording"; exit 1; }
not_active=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "status") c = i; next }
  c && $c != "STATUS_ACTIVE" && seen { n++ } $c == "STATUS_ACTIVE" { seen = 1 } END { print n + 0 }' \
  "$TMP/csv/slave_slave_step.csv")
check "the slave stayed ACTIVE throughout ($not_active steps not ACTIVE after the first ACTIVE)" \
  test "$not_active" -eq 0
check "the slave's recording shows no stall of its loop over 20 ms" \
  sh -c '! "$1" --threshold-ms 20 "$2"' _ "$STALL_EVIDENCE" "$TMP/slave.rec" ||
  "$STALL_EVIDENCE" --threshold-ms 20 "$TMP/slave.rec"
exit "$fail"
