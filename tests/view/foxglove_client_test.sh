#!/bin/sh
# The official Foxglove WebSocket client (@foxglove/ws-protocol over ws)
# against ffteleop-view in a live run through ffteleop-netem ('delay 100ms'
# each way): tests/clients/foxglove_client_test.mjs subscribes to every
# channel and decodes every message with the advertised schemas; its values
# must be the recorded samples, its state rate >= 90 % of the slave's
# (docs/view.md, "Tests"). Skipped (77) without node or node_modules.
# Usage: foxglove_client_test.sh BIN_DIR DOMAIN   (uses DOMAIN and DOMAIN + 1)
set -u
BIN=$1
DOMAIN=${2:-218}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
. "$ROOT/tests/view/view_live_run.sh"
view_live_require
. "$ROOT/tests/support/scratch.sh"
. "$ROOT/tests/support/check.sh"
CLIENT="$ROOT/tests/clients/foxglove_client_test.mjs"

started=$(date +%s)
view_live_start 15
check "the client collects 6 s of every channel" \
  timeout 40 node "$CLIENT" collect "$URL" "$TMP/got.json" 6 ||
  tail -5 "$TMP/view.log" "$TMP/netem.log" "$TMP/master.log"
view_live_stop
if [ -s "$TMP/got.json" ]; then
  check "what the client got is what the master and slave recorded" \
    node "$CLIENT" check "$TMP/got.json" "$TMP/recording.desc" "$TMP/slave.rec" "$TMP/master.rec"
fi
view_live_keep foxglove_client_test
echo "foxglove_client_test: $(($(date +%s) - started)) s"
exit $fail
