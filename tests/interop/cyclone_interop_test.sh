#!/bin/sh
# Interop (issue #7 item 6): a Cyclone DDS master (cyclone_master, types by
# Cyclone's idlc from our idl/ffteleop.idl) commands a real ffteleop-slave for
# 5 s on loopback. It must get the slave's states, ACTIVE, echoing its
# commands; the slave's recording must show every command it took accepted
# and the operator force applied. Proves the wire contract is standard DDS.
# Usage: cyclone_interop_test.sh BIN_DIR CYCLONE_MASTER DOMAIN
set -u
BIN=$1
CYCLONE=$2
DOMAIN=${3:-76}
SECONDS_RUN=5
FORCE=0.3
# Cyclone on loopback only (docs/platform.md), whatever the caller's environment
# says (cyclone_master's built-in default, spelled out): lo, no multicast (lo
# has none), fixed participant indices and a peer at 127.0.0.1 to meet the
# Fast DDS loopback profile's unicast discovery.
# shellcheck disable=SC2089,SC2090 # the quotes are XML's, meant literally
export CYCLONEDDS_URI='<General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>9</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery>'
TMP=$(mktemp -d)
PIDS=""
. "$(dirname "$0")/../support/check.sh"
cleanup() {
  for p in $PIDS; do kill -TERM "$p" 2>/dev/null; done
  [ -n "$PIDS" ] && sleep 0.5
  for p in $PIDS; do kill -KILL "$p" 2>/dev/null; done
  if [ "$fail" -eq 0 ]; then rm -rf "$TMP"; else echo "scratch kept: $TMP"; fi
}
trap cleanup EXIT
trap 'fail=1; exit 1' INT TERM
field() { sed -n "s/^$1=//p" "$TMP/cyclone.out"; }

"$BIN/ffteleop-slave" --rt --controller tuning --domain "$DOMAIN" --record "$TMP/slave.rec" \
  >"$TMP/slave.log" 2>&1 &
SLAVE=$!
PIDS="$SLAVE"
# cyclone_master waits (up to 10 s) for the slave's endpoints to match.
# --rt like the slave: a jittery sender bunches commands, which the slave's
# KEEP_LAST 1 reader then overwrites (not rejects).
timeout 60 "$CYCLONE" --rt --domain "$DOMAIN" --seconds "$SECONDS_RUN" --force "$FORCE" \
  >"$TMP/cyclone.out" 2>"$TMP/cyclone.err" &
CYC=$!
PIDS="$PIDS $CYC"
wait "$CYC"
rc=$?
PIDS="$SLAVE"
check "cyclone_master exits 0" [ "$rc" -eq 0 ] || cat "$TMP/cyclone.err"
kill -TERM "$SLAVE" 2>/dev/null
wait "$SLAVE"
slave_rc=$?
PIDS=""
check "ffteleop-slave stops cleanly on SIGTERM" [ "$slave_rc" -eq 0 ] || tail -5 "$TMP/slave.log"

# What the Cyclone side saw.
num() { [ -n "$1" ] && [ "$1" -eq "$1" ] 2>/dev/null; }
gt() { num "$1" && [ "$1" -gt "$2" ]; }
sent=$(field commands_sent)
echoed=$(field max_command_seq_echoed)
sent_all() { gt "$sent" 4900 && [ "$(field write_errors)" = 0 ]; }
active() { gt "$(field states_active)" 3000 && [ "$(field last_state_status)" = ACTIVE ]; }
# The slave starts in SAFE_HOLD until 20 fresh commands (~20 states); more
# means it held during the stream.
no_hold() { num "$(field states_safe_hold)" && [ "$(field states_safe_hold)" -lt 100 ] &&
  [ "$(field states_fault)" = 0 ]; }
echo_close() { num "$echoed" && num "$sent" && [ "$echoed" -le "$sent" ] &&
  [ $((sent - echoed)) -le 10 ]; }
check "Cyclone and Fast DDS endpoints matched" [ "$(field matched)" = 1 ]
check "Cyclone sent > 4900 commands, no write error" sent_all
check "Cyclone received > 3000 states" gt "$(field states_received)" 3000
check "... > 3000 of them ACTIVE, the last one ACTIVE" active
check "... no safe hold after the start-up one, no FAULT" no_hold
check "the states echo command_seq up to within 10 of the ${sent:-?} sent" echo_close

# What the slave recorded: delays.json (counts) and the trace (applied force).
"$BIN/ffteleop" report --no-plot --no-html "$TMP/slave.rec" --out "$TMP/report" \
  >"$TMP/report.out" 2>&1
check "ffteleop report reads the slave's recording" [ $? -eq 0 ] || cat "$TMP/report.out"
verdict() {
  [ -f "$TMP/report/delays.json" ] || return 1
  /usr/bin/python3 - "$TMP/report" "$sent" "$FORCE" <<'EOF'
import csv, glob, json, sys
out, sent, force = sys.argv[1], int(sys.argv[2] or 0), float(sys.argv[3])
slave = json.load(open(f"{out}/delays.json"))["runs"][0]["slave"]
received, rejected = slave["commands_received"], sum(slave["rejected"].values())
changes = slave["events"].get("status_changed", 0)
fh = [float(r["fh_n"]) for p in glob.glob(f"{out}/trace*.csv") for r in csv.DictReader(open(p))]
print(f"  slave: {received} commands received, {rejected} rejected {slave['rejected']}, "
      f"{changes} status changes, safe hold {slave['safe_hold_s']} s, fault {slave['fault_s']} s, "
      f"max applied operator force {max(fh, default=float('nan')):.4f} N")
ok = True
# Best effort, KEEP_LAST 1 on the slave: some commands are overwritten unread.
if not (received > 3000 and received <= sent):
    print(f"  commands received {received}, sent {sent}"); ok = False
if rejected != 0:
    print(f"  {rejected} commands rejected"); ok = False
if changes < 1 or slave["fault_s"] != 0:
    print("  the slave never went ACTIVE, or faulted"); ok = False
if not fh or abs(max(fh) - force) > 1e-6:
    print(f"  the applied operator force never reached the commanded {force} N"); ok = False
sys.exit(0 if ok else 1)
EOF
}
check "slave: > 3000 Cyclone commands accepted, 0 rejected, went ACTIVE, applied $FORCE N" verdict
# The slave's own summary line at exit says the same.
accepted=$(sed -n 's/.*commands: accepted \([0-9]*\),.*/\1/p' "$TMP/slave.log")
check "slave's summary: accepted ${accepted:-?} of ${sent:-?}" gt "$accepted" 3000

echo "  cyclone: $(tr '\n' ' ' <"$TMP/cyclone.out")"
echo "  slave: $(grep 'commands: accepted' "$TMP/slave.log")"
[ $fail -eq 0 ] && echo "all Cyclone DDS interop checks passed"
exit $fail
