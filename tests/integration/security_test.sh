#!/bin/sh
# DDS Security (issue #6), on loopback:
#  1. `ffteleop run --secure` of a short scenario through netem passes and its
#     metrics match `ffteleop sim` on the same delays;
#  2. with a secure slave running, an unauthenticated participant (no
#     security) and an authenticated one without permissions (an extra
#     identity of the same CA) each try for 3 s to command the slave and read
#     its state: the slave's recording shows no command received and they get
#     no state sample; the master's identity, same program, gets both (the
#     check can fail).
# Usage: security_test.sh BIN_DIR ACCESS_PEER DOMAIN
set -u
BIN=$1
PEER=$2
DOMAIN=${3:-70}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
command -v openssl >/dev/null || { echo "skip: openssl is not installed"; exit 77; }
TMP=$(mktemp -d)
PIDS=""
cleanup() {
  for p in $PIDS; do kill -TERM "$p" 2>/dev/null; done
  sleep 0.5
  for p in $PIDS; do kill -KILL "$p" 2>/dev/null; done
  rm -rf "$TMP"
}
trap cleanup EXIT INT TERM
. "$(dirname "$0")/../support/check.sh"

"$ROOT/deploy/security/make-pki.sh" "$TMP/pki" intruder >/dev/null 2>"$TMP/pki.err" ||
  { cat "$TMP/pki.err"; exit 1; }

# 1. A secure live run through netem.
"$BIN/ffteleop" run --controller tuning --secure "$TMP/pki" --domain "$DOMAIN" \
  --set simulation.duration_s=12 --out "$TMP/run" --no-plot >"$TMP/run.out" 2>&1
rc=$?
check "secure ffteleop run through netem exits 0" [ "$rc" -eq 0 ] || tail -5 "$TMP/run.out"
"$BIN/ffteleop" report --json --no-plot --no-html "$TMP/run/live/tuning/slave.rec" \
  "$TMP/run/live/tuning/master.rec" >"$TMP/live.json" 2>/dev/null
"$BIN/ffteleop" sim --controller tuning --json --set simulation.duration_s=12 >"$TMP/sim.json"
close() {
  /usr/bin/python3 - "$TMP/live.json" "$TMP/sim.json" <<'EOF'
import json, sys
live, sim = (json.loads(open(p).readline()) for p in sys.argv[1:3])
ok = True
for k in ("rise_time_s", "puncture_overshoot_mps"):
    if live[k] is None or sim[k] is None or abs(live[k] - sim[k]) > 0.1 * abs(sim[k]):
        print(f"  {k}: live {live[k]} offline {sim[k]}"); ok = False
sys.exit(0 if ok else 1)
EOF
}
check "secure run: rise time and overshoot within 10 % of ffteleop sim" close

# 2. Who may command the slave and read its state.
D2=$((DOMAIN + 2))
probe() { # probe LABEL PEER_ARGS... -> TMP/LABEL.{out,rec}
  label=$1; shift
  "$BIN/ffteleop-slave" --controller tuning --domain "$D2" --secure "$TMP/pki" \
    --record "$TMP/$label.rec" >"$TMP/$label-slave.log" 2>&1 &
  slave=$!
  PIDS="$PIDS $slave"
  sleep 1
  "$PEER" --domain "$D2" --seconds 3 "$@" >"$TMP/$label.out" 2>"$TMP/$label.err"
  kill -TERM "$slave"
  wait "$slave" 2>/dev/null
  "$BIN/ffteleop" report --no-plot --no-html "$TMP/$label.rec" --out "$TMP/$label-report" \
    >"$TMP/$label.report" 2>&1
}
field() { sed -n "s/.*$2=\([0-9a-z]*\).*/\1/p" "$TMP/$1.out"; }
slave_received() { sed -n 's/.*records ([^)]*), \([0-9]*\) received.*/\1/p' "$TMP/$1.report"; }

probe unauthenticated
check "unauthenticated: no state sample reached it" [ "$(field unauthenticated states_received)" = 0 ]
check "unauthenticated: the slave received no command" [ "$(slave_received unauthenticated)" = 0 ]

probe unauthorised --secure "$TMP/pki" --identity intruder
check "authenticated without permission: no state sample" [ "$(field unauthorised states_received)" = 0 ]
check "authenticated without permission: the slave received no command" \
  [ "$(slave_received unauthorised)" = 0 ]
check "authenticated without permission: its writer and reader were refused" \
  sh -c "grep -q 'writer=refused reader=refused' '$TMP/unauthorised.out'"

probe authorised --secure "$TMP/pki" --identity master
check "the master's identity: it reads states" [ "$(field authorised states_received)" -gt 100 ]
check "the master's identity: the slave received its commands" \
  [ "$(slave_received authorised)" -gt 100 ]

for f in unauthenticated unauthorised authorised; do echo "  $f: $(tail -1 "$TMP/$f.out"); slave received $(slave_received $f)"; done
[ $fail -eq 0 ] && echo "all security checks passed"
exit $fail
