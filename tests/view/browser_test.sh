#!/bin/sh
# The built-in page in headless Chromium (puppeteer-core) against
# ffteleop-view in a live run of master and slave on one domain (the view's
# one-domain channels; view_foxglove_client covers the run through netem):
# tests/clients/browser_test.mjs checks no console or page error, plots that
# change, >= 20 redraws a second, and the page's last plotted values against
# the recordings; then the view is restarted on the same port and the page
# must reconnect by itself (docs/view.md, "Tests").
# FFTELEOP_SAVE_SCREENSHOT=1 saves a screenshot to docs/figures/view.png
# (FFTELEOP_SCREENSHOT_DELAY_S seconds into the run, default 0).
# Skipped (77) without node, node_modules or Chromium.
# Master and slave are direct: with ffteleop-netem between them as well, this
# 2-core machine is oversubscribed (netem, the view on two domains, master,
# slave and Chromium) and the page's redraw rate measures the CPU left over,
# not the page (docs/view.md, "Web page").
# Usage: browser_test.sh BIN_DIR DOMAIN
# VIEW_LIVE_NETEM=1: through ffteleop-netem instead (DOMAIN and DOMAIN + 1).
set -u
BIN=$1
DOMAIN=${2:-220}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
VIEW_LIVE_NETEM=${VIEW_LIVE_NETEM:-0}
. "$ROOT/tests/view/view_live_run.sh"
view_live_require chromium
[ -d "$ROOT/tests/clients/node_modules/puppeteer-core" ] ||
  { echo "SKIP ******** tests/clients/node_modules/puppeteer-core is missing: run deploy/install-deps.sh ********"; exit 77; }
. "$ROOT/tests/support/scratch.sh"
. "$ROOT/tests/support/check.sh"
CLIENT="$ROOT/tests/clients/browser_test.mjs"
SHOT=""
[ "${FFTELEOP_SAVE_SCREENSHOT:-0}" = 1 ] && SHOT="$ROOT/docs/figures/view.png"

started=$(date +%s)
# The master's run (60 s at most) is stopped once the page has been sampled:
# Chromium may take seconds to start on a loaded machine.
# FFTELEOP_SCREENSHOT_DELAY_S (with FFTELEOP_SAVE_SCREENSHOT=1) takes the saved
# screenshot that much later, the master's run longer by as much.
view_live_start $((60 + ${FFTELEOP_SCREENSHOT_DELAY_S:-0}))
# The client samples the page, then asks (the marker file) for the view to
# be restarted on the same port and waits for the page to reconnect.
FFTELEOP_RESTART_MARKER="$TMP/restart" timeout 120 node "$CLIENT" collect "$URL" "$TMP/got.json" 4 $SHOT \
  >"$TMP/client.log" 2>&1 &
NODE=$!
PIDS="$PIDS $NODE"
while kill -0 "$NODE" 2>/dev/null && [ ! -f "$TMP/restart" ]; do sleep 0.1; done
if [ -f "$TMP/restart" ]; then
  PORT=$(echo "$URL" | sed 's|.*:\([0-9]*\)/$|\1|')
  kill -TERM "$VIEW"
  wait_pid "$VIEW" 10
  "$BIN/ffteleop-view" --domain "$DOMAIN" $SLAVE_SIDE --port "$PORT" --duration 90 \
    --stats-json "$TMP/view.json" >"$TMP/view2.out" 2>"$TMP/view2.log" &
  VIEW=$!
  PIDS="$PIDS $VIEW"
  echo "[$(elapsed)] ffteleop-view restarted on port $PORT"
fi
wait "$NODE"
status=$?
echo "[$(elapsed)] client done"
cat "$TMP/client.log"
check "Chromium opens the page and plots" [ "$status" -eq 0 ] ||
  tail -5 "$TMP/view.log" "$TMP/netem.log" "$TMP/master.log"
view_live_stop
if [ -s "$TMP/got.json" ]; then
  check "the page: no errors, moving plots, >= 20 redraws/s, the recorded values" \
    node "$CLIENT" check "$TMP/got.json" "$TMP/recording.desc" "$TMP/slave.rec" "$TMP/master.rec"
fi
view_live_keep browser_test
echo "browser_test: $(($(date +%s) - started)) s"
exit $fail
