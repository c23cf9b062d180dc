#!/bin/sh
# The built-in page in headless Chromium (puppeteer-core) against
# ffteleop-view in a live run through ffteleop-netem ('delay 100ms' each way):
# tests/clients/browser_test.mjs checks no console or page error, plots that
# change, >= 20 redraws a second, and the page's last plotted values against
# the recordings (docs/view.md, "Tests"). FFTELEOP_SAVE_SCREENSHOT=1 saves a
# screenshot to docs/figures/view.png. Skipped (77) without node,
# node_modules or Chromium.
# Usage: browser_test.sh BIN_DIR DOMAIN   (uses DOMAIN and DOMAIN + 1)
set -u
BIN=$1
DOMAIN=${2:-220}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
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
# The master's run (30 s at most) is stopped once the page has been sampled:
# Chromium may take seconds to start on a loaded machine.
view_live_start 30
# shellcheck disable=SC2086
check "Chromium opens the page and plots" \
  timeout 60 node "$CLIENT" collect "$URL" "$TMP/got.json" 4 $SHOT ||
  tail -5 "$TMP/view.log" "$TMP/netem.log" "$TMP/master.log"
view_live_stop
if [ -s "$TMP/got.json" ]; then
  check "the page: no errors, moving plots, >= 20 redraws/s, the recorded values" \
    node "$CLIENT" check "$TMP/got.json" "$TMP/recording.desc" "$TMP/slave.rec" "$TMP/master.rec"
fi
view_live_keep browser_test
echo "browser_test: $(($(date +%s) - started)) s"
exit $fail
