# Sourced by tests/view/foxglove_client_test.sh and browser_test.sh (POSIX sh):
# a live run for a real client of ffteleop-view (docs/view.md, "Tests").
# ffteleop-slave on DOMAIN + 1, ffteleop-netem between it and the master on
# DOMAIN ('delay 100ms' each way), the view on both domains (--port 0), the
# master with a short run. Every process started is in PIDS (scratch.sh stops
# them on exit, failure or not); nothing else is touched.
# Needs: BIN, DOMAIN, ROOT set; tests/support/scratch.sh and check.sh sourced.
D1=$((DOMAIN + 1))

# view_live_require WHAT...: exit 77, loudly, without node, the test clients'
# node_modules, protoc, or (WHAT = chromium) the browser.
view_live_require() {
  why=""
  command -v node >/dev/null 2>&1 || why="node is not installed"
  [ -z "$why" ] && [ ! -d "$ROOT/tests/clients/node_modules/@foxglove/ws-protocol" ] &&
    why="tests/clients/node_modules is missing"
  command -v protoc >/dev/null 2>&1 || why="${why:+$why; }protoc is not installed"
  for w in "$@"; do
    if [ "$w" = chromium ] && [ ! -x "${CHROMIUM:-/usr/bin/chromium}" ]; then
      why="${why:+$why; }${CHROMIUM:-/usr/bin/chromium} is missing"
    fi
  done
  [ -x "$BIN/ffteleop-view" ] || why="${why:+$why; }$BIN/ffteleop-view is not built"
  if [ -n "$why" ]; then
    echo "SKIP ******** $why: run deploy/install-deps.sh (and build) ********"
    exit 77
  fi
}

# wait_pid PID SECONDS: waits for PID to exit, at most SECONDS; its status,
# or 124 when it is still running.
wait_pid() {
  i=0
  while kill -0 "$1" 2>/dev/null; do
    i=$((i + 1))
    [ $i -gt $(($2 * 10)) ] && return 124
    sleep 0.1
  done
  wait "$1"
}

# elapsed: seconds since view_live_start began, for the log.
elapsed() { echo "$(($(date +%s) - T0)) s"; }

# view_live_start MASTER_SECONDS: sets URL once the view is ready and the
# master has been running for a second. VIEW_LIVE_NETEM=0: master and slave
# direct on DOMAIN, no netem, the view on that one domain.
view_live_start() {
  if [ "${VIEW_LIVE_NETEM:-1}" = 0 ]; then
    D1=$DOMAIN
  fi
  T0=$(date +%s)
  protoc --include_imports --descriptor_set_out="$TMP/recording.desc" -I "$ROOT/idl" \
    "$ROOT/idl/recording.proto" || { echo "FAIL protoc of idl/recording.proto"; exit 1; }
  "$BIN/ffteleop-slave" --controller tuning --domain "$D1" --duration 60 --record "$TMP/slave.rec" \
    >"$TMP/slave.log" 2>&1 &
  SLAVE=$!
  PIDS="$PIDS $SLAVE"
  NETEM=""
  SLAVE_SIDE="--slave-domain $D1"
  if [ "${VIEW_LIVE_NETEM:-1}" = 0 ]; then
    SLAVE_SIDE=""
    : >"$TMP/netem.log"
  else
    "$BIN/ffteleop-netem" --master-domain "$DOMAIN" --slave-domain "$D1" --forward "delay 100ms" \
      --backward "delay 100ms" --stats-interval-s 0 --duration 60 --wait-for-slave-ms 30000 \
      >"$TMP/netem.log" 2>&1 &
    NETEM=$!
    PIDS="$PIDS $NETEM"
  fi
  # shellcheck disable=SC2086
  "$BIN/ffteleop-view" --domain "$DOMAIN" $SLAVE_SIDE --port 0 --duration 90 \
    --stats-json "$TMP/view.json" >"$TMP/view.out" 2>"$TMP/view.log" &
  VIEW=$!
  PIDS="$PIDS $VIEW"
  "$BIN/ffteleop-master" --domain "$DOMAIN" --duration "$1" --record "$TMP/master.rec" \
    >"$TMP/master.log" 2>&1 &
  MASTER=$!
  PIDS="$PIDS $MASTER"
  i=0
  until URL=$(sed -n 's|^ffteleop-view: \(http://[^ ]*/\) (Foxglove WebSocket ws://.*)$|\1|p' "$TMP/view.out") &&
    [ -n "$URL" ]; do
    i=$((i + 1))
    if [ $i -gt 200 ] || ! kill -0 "$VIEW" 2>/dev/null; then
      echo "FAIL ffteleop-view did not print its ready line"
      cat "$TMP/view.out" "$TMP/view.log"
      exit 1
    fi
    sleep 0.1
  done
  echo "[$(elapsed)] ffteleop-view ready: $URL"
  i=0  # the master starts once the slave has matched through netem
  until [ -z "$NETEM" ] || grep -q "forwarding" "$TMP/netem.log"; do
    i=$((i + 1))
    if [ $i -gt 300 ]; then
      echo "FAIL netem did not start forwarding within 30 s"
      tail -5 "$TMP/netem.log" "$TMP/slave.log" "$TMP/master.log"
      exit 1
    fi
    sleep 0.1
  done
  [ -n "$NETEM" ] && echo "[$(elapsed)] netem forwarding: the master runs"
  sleep 1
}

# view_live_stop: stops the master and the slave (their recordings closed),
# then netem and the view; checks the view's exit.
view_live_stop() {
  echo "[$(elapsed)] stopping"
  kill -TERM "$MASTER" "$SLAVE" 2>/dev/null
  wait_pid "$MASTER" 10
  wait_pid "$SLAVE" 10
  kill -TERM $NETEM "$VIEW" 2>/dev/null
  [ -n "$NETEM" ] && wait_pid "$NETEM" 10
  wait_pid "$VIEW" 10
  status=$?
  check "ffteleop-view exits 0 on SIGTERM" [ "$status" -eq 0 ] || { echo "  exit $status"; tail -5 "$TMP/view.log"; }
  [ -f "$TMP/view.json" ] && echo "view statistics: $(tr -d '\n' <"$TMP/view.json" | cut -c1-600)"
}

# view_live_keep NAME: on failure, keeps the run's files (recordings, logs,
# what the client got) in TEST_TMPDIR when rerun_on_stall.sh runs the test
# (it judges them for stalls and keeps them), else in
# build/Testing/view-tmp/NAME (scratch.sh removes TMP on exit).
view_live_keep() {
  if [ "$fail" -ne 0 ]; then
    keep=${TEST_TMPDIR:-$ROOT/build/Testing/view-tmp/$1}
    [ -z "${TEST_TMPDIR:-}" ] && rm -rf "$keep"
    mkdir -p "$keep" && cp -r "$TMP"/. "$keep"/ && echo "kept the run's files in $keep"
  fi
}
