#!/bin/sh
# ffteleop-view's command line (docs/view.md, "Tests"): --help, bad options
# with their messages and exit status 2, a web root without index.html, a port
# in use ("127.0.0.1:PORT: Address already in use", exit 1), the ready line's
# exact format, --duration and SIGTERM stopping with exit 0 and --stats-json
# written. DDS only on loopback, on DOMAIN, with no master or slave.
# Usage: view_cli_test.sh BIN_DIR DOMAIN
set -u
BIN=$1
DOMAIN=${2:-214}
VIEW="$BIN/ffteleop-view"
. "$(dirname "$0")/../support/scratch.sh"
. "$(dirname "$0")/../support/check.sh"

# refused DESCRIPTION EXPECTED_STATUS EXPECTED_TEXT ARGS...: stderr must hold the text.
refused() {
  label=$1 want=$2 text=$3
  shift 3
  "$VIEW" "$@" >"$TMP/out" 2>"$TMP/err"
  status=$?
  check "$label: exit $want" [ "$status" -eq "$want" ] || { echo "  exit $status"; cat "$TMP/err"; }
  check "$label: says '$text'" grep -qF -- "$text" "$TMP/err" || cat "$TMP/err"
  check "$label: no ready line" [ ! -s "$TMP/out" ] || cat "$TMP/out"
}

"$VIEW" --help >"$TMP/help" 2>&1
check "--help exits 0" [ $? -eq 0 ]
for option in --domain --slave-domain --port --bind --secure --web-root --duration --stats-json \
  --discovery --interface --peer --discovery-server --identity; do
  check "--help lists $option" grep -q -- "$option" "$TMP/help"
done
check "--help names the channels" grep -q "/master/command.*/slave/state" "$TMP/help"

refused "--port 70000" 2 "--port 70000: expected 0..65535" --port 70000 --domain "$DOMAIN"
refused "--port abc" 2 "--port" --port abc --domain "$DOMAIN"
refused "--bind localhost" 2 "--bind localhost: not an IP address" --bind localhost --domain "$DOMAIN"
refused "same domains" 2 "--slave-domain must differ from --domain" --domain "$DOMAIN" \
  --slave-domain "$DOMAIN"
refused "--domain 300" 2 "--domain 300: expected 0..232" --domain 300
refused "--duration -1" 2 "--duration must be >= 0" --duration -1 --domain "$DOMAIN"
refused "an unknown option" 2 "unrecognised option '--colour'" --colour --domain "$DOMAIN"
mkdir "$TMP/empty"
refused "a web root without index.html" 2 "$TMP/empty/index.html" --web-root "$TMP/empty" \
  --domain "$DOMAIN"
check "the web root message says deploy/build.sh copies the page" grep -qF deploy/build.sh "$TMP/err"
mkdir "$TMP/pki" && : >"$TMP/pki/ca.crt" && : >"$TMP/pki/governance.p7s"
refused "--secure: the view's identity" 2 "--secure $TMP/pki: no view.crt" --secure "$TMP/pki" \
  --domain "$DOMAIN"

# A view on an ephemeral port: the ready line, exactly.
"$VIEW" --domain "$DOMAIN" --port 0 --stats-json "$TMP/first.json" >"$TMP/first.out" \
  2>"$TMP/first.err" &
FIRST=$!
PIDS="$PIDS $FIRST"
i=0
while [ ! -s "$TMP/first.out" ] && [ $i -lt 150 ]; do i=$((i + 1)); sleep 0.1; done
check "ready line within 15 s" [ -s "$TMP/first.out" ] || cat "$TMP/first.err"
LINE=$(head -1 "$TMP/first.out")
PORT=$(printf '%s\n' "$LINE" | sed -n 's|^ffteleop-view: http://127\.0\.0\.1:\([0-9]*\)/ .*|\1|p')
check "the ready line names an ephemeral port ($LINE)" [ -n "$PORT" ] && [ "$PORT" -gt 0 ]
check "the ready line's format" [ "$LINE" = \
  "ffteleop-view: http://127.0.0.1:$PORT/ (Foxglove WebSocket ws://127.0.0.1:$PORT)" ]
check "exactly one line on stdout" [ "$(wc -l <"$TMP/first.out")" -eq 1 ]

refused "a port in use" 1 "ffteleop-view: 127.0.0.1:$PORT: Address already in use" \
  --domain "$DOMAIN" --port "$PORT"

kill -TERM "$FIRST"
wait "$FIRST"
status=$?
check "SIGTERM: exit 0" [ $status -eq 0 ] || { echo "  exit $status"; cat "$TMP/first.err"; }
check "SIGTERM: --stats-json written with stop_signal 15" \
  grep -q '"stop_signal": 15' "$TMP/first.json" || cat "$TMP/first.json"
check "--stats-json has the one-domain channels" \
  grep -q '"/command": {.*"/state": {.*"/link": {' "$TMP/first.json"

start=$(date +%s)
"$VIEW" --domain "$DOMAIN" --slave-domain $((DOMAIN + 1)) --port 0 --duration 1 \
  --stats-json "$TMP/second.json" >"$TMP/second.out" 2>"$TMP/second.err"
status=$?
end=$(date +%s)
check "--duration 1: exit 0" [ $status -eq 0 ] || cat "$TMP/second.err"
check "--duration 1: stopped within 5 s (the server closes at once)" [ $((end - start)) -le 5 ]
check "--duration: stop_signal 0" grep -q '"stop_signal": 0' "$TMP/second.json"
check "--stats-json has the two-domain channels" \
  grep -q '"/master/command": {.*"/master/state": {.*"/slave/command": {.*"/slave/state": {' \
  "$TMP/second.json" || cat "$TMP/second.json"
check "--stats-json has the server's counters" grep -q '"messages_dropped": 0' "$TMP/second.json"
exit $fail
