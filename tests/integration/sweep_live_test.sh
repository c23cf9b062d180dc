#!/bin/sh
# `ffteleop sweep --live` (issue #5): two points through real ffteleop-slave,
# -netem and -master processes, one after another. The rows carry the
# measured one-way delays (p50 within 1 ms of each point's spec) and metrics
# close to the offline sweep of the same file; SIGINT during the second point
# stops every child, keeps the first row, and a rerun runs only the second.
# Usage: sweep_live_test.sh FFTELEOP DOMAIN
set -u
FF=$1
DOMAIN=${2:-60}
TMP=$(mktemp -d)
SWEEP_PID=""
cleanup() {
  if [ -n "$SWEEP_PID" ]; then
    kill -TERM "$SWEEP_PID" 2>/dev/null
    sleep 1
    kill -KILL "$SWEEP_PID" 2>/dev/null
  fi
  # Children of an interrupted sweep would carry our folder in their arguments.
  for pid in $(pgrep -f "$TMP" 2>/dev/null); do kill -KILL "$pid" 2>/dev/null; done
  rm -rf "$TMP"
}
trap cleanup EXIT INT TERM
. "$(dirname "$0")/../support/check.sh"

cat >"$TMP/live.pbtxt" <<'EOF'
name: "live-small"
controllers: "tuning"
scenario { simulation { duration_s: 10 } }
forward: "delay {one_way_ms}ms"
backward: "delay {one_way_ms}ms"
axis { name: "one_way_ms" values: [50, 100] }
EOF

"$FF" sweep "$TMP/live.pbtxt" --live --domain "$DOMAIN" --out "$TMP/live" --no-plot \
  >"$TMP/live.out" 2>"$TMP/live.err"
check "live sweep exits 0" [ $? -eq 0 ] || cat "$TMP/live.err"
"$FF" sweep "$TMP/live.pbtxt" --out "$TMP/offline" --no-plot >/dev/null 2>&1
compare() {
  /usr/bin/python3 - "$TMP/live/results.csv" "$TMP/offline/results.csv" <<'EOF'
import csv, sys
live = list(csv.DictReader(open(sys.argv[1])))
offline = {r["key"]: r for r in csv.DictReader(open(sys.argv[2]))}
ok = len(live) == 2
for r in live:
    spec = float(r["one_way_ms"])
    for leg in ("forward_delay_p50_ms", "backward_delay_p50_ms"):
        if r[leg] == "" or abs(float(r[leg]) - spec) > 1.0:
            print(f"  {r['key']}: {leg} = {r[leg]!r}, spec {spec} ms"); ok = False
    o = offline[r["key"]]
    if r["diverged"] != "false":
        print(f"  {r['key']}: diverged"); ok = False
    for metric, tol in (("rise_time_s", 0.10), ("puncture_overshoot_mps", 0.10)):
        a, b = float(r[metric] or "nan"), float(o[metric] or "nan")
        if not abs(a - b) <= tol * abs(b):
            print(f"  {r['key']}: {metric} live {a} offline {b}"); ok = False
sys.exit(0 if ok else 1)
EOF
}
check "2 live rows: delays as specified, metrics within 10 % of offline" compare

# SIGINT during the second point: first row kept, children gone, rerun resumes.
"$FF" sweep "$TMP/live.pbtxt" --live --domain "$DOMAIN" --out "$TMP/int" --no-plot \
  >/dev/null 2>"$TMP/int.err" &
SWEEP_PID=$!
i=0
while [ "$i" -lt 600 ] && [ ! -d "$TMP/int/live/1-tuning_one_way_ms_100" ]; do
  sleep 0.1; i=$((i + 1))
done
sleep 2
kill -INT "$SWEEP_PID"
wait "$SWEEP_PID"
rc=$?
SWEEP_PID=""
check "SIGINT: exit 130" [ "$rc" -eq 130 ]
no_children() { ! pgrep -f "ffteleop-(slave|master|netem) .*$TMP/int" >/dev/null; }
check "SIGINT: no child process left" no_children
check "SIGINT: the first point's row is kept" [ "$(($(wc -l <"$TMP/int/results.csv") - 1))" -eq 1 ]
"$FF" sweep "$TMP/live.pbtxt" --live --domain "$DOMAIN" --out "$TMP/int" --no-plot \
  >/dev/null 2>"$TMP/int2.err"
check "rerun exits 0" [ $? -eq 0 ]
check "rerun runs only the second point" grep -q "1 already done; running 1 live" "$TMP/int2.err"
check "rerun completes both rows" [ "$(($(wc -l <"$TMP/int/results.csv") - 1))" -eq 2 ]

[ $fail -eq 0 ] && echo "all live sweep checks passed"
exit $fail
