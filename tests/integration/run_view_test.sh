#!/bin/sh
# `ffteleop run` with the view, MCAP and the status line (docs/view.md
# "Server", "Export", "Status line"):
# 1. --view 0 --mcap: the view's URL is printed before the run, answers
#    GET / while master, netem and slave run; another run asking for the
#    view's port fails before any run starts; run.mcap is written beside the
#    recordings; no child is left; without a terminal there is no status line.
# 2. Under a pseudo-terminal (script(1)) the status line shows its fields
#    (elapsed, status, Fm, rtt near the 200 ms of the link, netem drops) and
#    is redrawn at least once a second; --no-status: none.
# 3. sweep --live --view 0 --mcap: one view for the sweep, run.mcap per point.
# Every process the test starts is killed by PID at the end, even on failure.
# Usage: run_view_test.sh FFTELEOP DOMAIN (uses DOMAIN to DOMAIN + 3)
set -u
FF=$1
DOMAIN=${2:-196}
BIN=$(dirname "$FF")
for tool in curl script; do
  command -v "$tool" >/dev/null || { echo "SKIP: no $tool"; exit 77; }
done
[ -x "$BIN/ffteleop-view" ] || { echo "SKIP: no $BIN/ffteleop-view"; exit 77; }
TMP=$(mktemp -d)
PIDS=""
cleanup() {
  for pid in $PIDS; do kill -KILL "$pid" 2>/dev/null; done
  rm -rf "$TMP"
}
trap cleanup EXIT INT TERM
. "$(dirname "$0")/../support/check.sh"

# wait_for SECONDS COMMAND...: polls COMMAND every 0.1 s.
wait_for() {
  n=$(($1 * 10))
  shift
  while [ "$n" -gt 0 ]; do
    "$@" && return 0
    sleep 0.1
    n=$((n - 1))
  done
  return 1
}
# A process whose arguments name our folder (a child of a run).
ours_running() { pgrep -f "$TMP/$1" >/dev/null; }
none_left() { ! ours_running "$1"; }

# ------------------------------------------------ 1. --view 0 --mcap, no terminal
"$FF" run --controller tuning --domain "$DOMAIN" --set simulation.duration_s=5 --no-plot \
  --out "$TMP/a" --view 0 --mcap >"$TMP/a.out" 2>"$TMP/a.err" &
RUN=$!
PIDS="$RUN"
url_printed() { grep -q '^view: http://127\.0\.0\.1:[0-9]*/ (Foxglove: ws://127\.0\.0\.1:[0-9]*)$' "$TMP/a.out" 2>/dev/null; }
check "the view's URL is printed" wait_for 30 url_printed || cat "$TMP/a.out" "$TMP/a.err"
URL=$(sed -n 's|^view: \(http://[^ ]*\) .*|\1|p' "$TMP/a.out")
PORT=$(echo "$URL" | sed 's|.*:\([0-9]*\)/$|\1|')
master_running() { pgrep -f "$TMP/a/live/tuning/master.rec" >/dev/null; }
check "the URL is printed before the run starts" sh -c "! grep -q '^live tuning' '$TMP/a.out' ||
  [ \$(grep -n '^view: ' '$TMP/a.out' | cut -d: -f1) -lt \$(grep -n '^live tuning' '$TMP/a.out' | cut -d: -f1) ]"
check "the run's master starts" wait_for 30 master_running
sleep 1
code=$(curl -s -o "$TMP/page.html" -w '%{http_code}' --max-time 5 "$URL")
check "GET / answers 200 with a page while the run lasts ($URL: $code)" \
  sh -c "[ '$code' = 200 ] && grep -qi '<html' '$TMP/page.html'"
check "the master still runs after the GET" master_running

# The view's port is taken: a clear error before any run.
"$FF" run --controller tuning --domain $((DOMAIN + 2)) --set simulation.duration_s=2 --no-plot \
  --out "$TMP/busy" --view "$PORT" >"$TMP/busy.out" 2>"$TMP/busy.err" &
BUSY=$!
PIDS="$PIDS $BUSY"
busy_done() { ! kill -0 "$BUSY" 2>/dev/null; }
check "a run asking for the taken port $PORT ends within 30 s" wait_for 30 busy_done
wait "$BUSY"
rc=$?
check "... with a non-zero status ($rc)" [ "$rc" -ne 0 ]
check "... naming ffteleop-view" grep -q "ffteleop-view" "$TMP/busy.err" || cat "$TMP/busy.err"
check "... before any run" sh -c "! grep -q '^live ' '$TMP/busy.out' && [ ! -d '$TMP/busy/live' ]"
check "... leaving no child" none_left busy

run_done() { ! kill -0 "$RUN" 2>/dev/null; }
check "the run ends within 60 s" wait_for 60 run_done
wait "$RUN"
rc=$?
check "the run exits 0 ($rc)" [ "$rc" -eq 0 ] || cat "$TMP/a.err"
MCAP=$TMP/a/live/tuning/run.mcap
check "run.mcap is printed" grep -qx "mcap: $MCAP" "$TMP/a.out"
mcap_magic() {
  head -c 8 "$MCAP" >"$TMP/head.bin" && tail -c 8 "$MCAP" >"$TMP/tail.bin" &&
    cmp -s "$TMP/head.bin" "$TMP/tail.bin" && [ "$(head -c 6 "$TMP/head.bin" | tail -c 5)" = MCAP0 ]
}
check "run.mcap starts and ends with the MCAP magic" mcap_magic
check "no child left (view, master, netem, slave)" wait_for 5 none_left a ||
  pgrep -fa "$TMP/a"
check "the view stopped cleanly (its statistics written)" [ -s "$TMP/a/view.json" ]
check "no terminal: no status line" sh -c "! grep -q 'rtt\|waiting for the slave' '$TMP/a.err'" ||
  cat "$TMP/a.err"

# ------------------------------------------------ 2. the status line on a terminal
script -qfec "'$FF' run --controller tuning --domain $((DOMAIN + 2)) --set simulation.duration_s=4 \
  --no-plot --out '$TMP/tty'" "$TMP/tty.typescript" >/dev/null 2>&1 </dev/null
rc=$?
check "run under a pseudo-terminal exits 0 ($rc)" [ "$rc" -eq 0 ]
status_lines() {
  /usr/bin/python3 - "$TMP/tty.typescript" <<'EOF'
import re, statistics, sys
# newline="": keep the carriage returns the line is redrawn after.
text = open(sys.argv[1], encoding="utf-8", errors="replace", newline="").read()
line = re.compile(r"^tuning  (\d+\.\d)/4\.0 s  (?:ACTIVE|SAFE_HOLD|FAULT)  Fm -?\d+\.\d\d N  rtt (\d+\.\d) ms"
                  r"  netem drops (\d+|-)/(\d+|-)\x1b\[K")
seen = [m for m in (line.match(part) for part in text.split("\r")) if m]
elapsed = [float(m.group(1)) for m in seen]
rtt = [float(m.group(2)) for m in seen]
drops = [m.group(3) for m in seen if m.group(3) != "-"]
print(f"  {len(seen)} status lines, elapsed {elapsed}, rtt {rtt}, forward drops {drops}")
# The last line is drawn again when the run ends (possibly at the same 0.1 s).
ok = len(set(elapsed)) >= 3 and all(b >= a for a, b in zip(elapsed, elapsed[1:]))
ok = ok and all(b - a <= 1.5 for a, b in zip(elapsed, elapsed[1:]))
ok = ok and 195 <= statistics.median(rtt) <= 300 and len(drops) > 0
sys.exit(0 if ok else 1)
EOF
}
check "the status line shows its fields, redrawn every second" status_lines ||
  tr '\r' '\n' <"$TMP/tty.typescript" | tail -n 12
check "no child left after the terminal run" none_left tty

script -qfec "'$FF' run --controller tuning --domain $((DOMAIN + 2)) --set simulation.duration_s=2 \
  --no-plot --out '$TMP/quiet' --no-status" "$TMP/quiet.typescript" >/dev/null 2>&1 </dev/null
rc=$?
check "--no-status under a pseudo-terminal exits 0 ($rc)" [ "$rc" -eq 0 ]
check "--no-status: no status line" sh -c "! grep -q 'rtt\|waiting for the slave' '$TMP/quiet.typescript'"

# ------------------------------------------------ 3. sweep --live --view 0 --mcap
cat >"$TMP/sweep.pbtxt" <<'EOF'
name: "view-small"
controllers: "tuning"
scenario { simulation { duration_s: 2 } }
forward: "delay {one_way_ms}ms"
backward: "delay {one_way_ms}ms"
axis { name: "one_way_ms" values: [50] }
EOF
"$FF" sweep "$TMP/sweep.pbtxt" --live --domain "$DOMAIN" --out "$TMP/sweep" --no-plot \
  --view 0 --mcap >"$TMP/sweep.out" 2>"$TMP/sweep.err" </dev/null
rc=$?
check "sweep --live --view 0 --mcap exits 0 ($rc)" [ "$rc" -eq 0 ] || cat "$TMP/sweep.err"
check "sweep: the view's URL is printed" grep -q '^view: http://127\.0\.0\.1:[0-9]*/ ' "$TMP/sweep.out"
check "sweep: the point's run.mcap" \
  grep -qx "mcap: $TMP/sweep/live/0-tuning_one_way_ms_50/run.mcap" "$TMP/sweep.out"
view_read_states() {
  /usr/bin/python3 -c 'import json, sys
c = json.load(open(sys.argv[1]))["channels"]
sys.exit(0 if c["/master/state"]["received"] > 0 and c["/slave/state"]["received"] > 0 else 1)' "$1"
}
check "sweep: the view read the point's states (its statistics)" view_read_states "$TMP/sweep/view.json"
check "sweep: no child left" none_left sweep

[ $fail -eq 0 ] && echo "all run view checks passed"
exit $fail
