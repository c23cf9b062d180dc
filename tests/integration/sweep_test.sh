#!/bin/sh
# `ffteleop sweep` end to end (issue #5): a 3 delays x 3 controllers sweep of a
# short scenario gives the same metrics as the individual `ffteleop sim` runs;
# a rerun skips finished points; a sweep interrupted by SIGINT or killed with
# SIGKILL resumes to the same results; the figures and the report (also from
# `ffteleop report DIR`) exist and are not empty; a bad file exits 2 with its
# location; --passivity sweeps the link layers as an axis of strings; shards
# (--shard K/N) merged with --merge equal the single sweep byte for byte, and
# the merge refuses an incomplete or mixed set (docs/cluster.md).
# Usage: sweep_test.sh FFTELEOP
set -u
FF=$1
if ! /usr/bin/python3 -c 'import matplotlib, numpy, markdown' 2>/dev/null; then
  echo "skip: /usr/bin/python3 lacks matplotlib/numpy/markdown"; exit 77
fi
TMP=$(mktemp -d)
SWEEP_PID=""
cleanup() {
  [ -n "$SWEEP_PID" ] && kill -KILL "$SWEEP_PID" 2>/dev/null
  rm -rf "$TMP"
}
trap cleanup EXIT INT TERM
. "$(dirname "$0")/../support/check.sh"

cat >"$TMP/small.pbtxt" <<'EOF'
name: "small"
scenario { simulation { duration_s: 20 } }
axis {
  name: "round_trip_delay_s"
  set { field: "link.forward_delay_s" scale: 0.5 }
  set { field: "link.backward_delay_s" scale: 0.5 }
  values: [0, 0.2, 0.4]
}
EOF

# 1. The sweep and the individual runs agree.
"$FF" sweep "$TMP/small.pbtxt" --out "$TMP/s" --jobs 2 >"$TMP/out" 2>"$TMP/err"
check "sweep exits 0" [ $? -eq 0 ]
check "progress lines when not on a terminal" grep -q "^sweep: 9/9 points (100%)" "$TMP/err"
for c in direct backstepping tuning; do
  for d in 0 0.2 0.4; do
    h=$(awk -v d="$d" 'BEGIN { print d / 2 }')
    "$FF" sim --controller "$c" --json --set simulation.duration_s=20 \
      --set link.forward_delay_s="$h" --set link.backward_delay_s="$h" \
      | sed "s/^{/{\"_delay\": $d, /" >>"$TMP/sim.jsonl"
  done
done
compare() {
  /usr/bin/python3 - "$TMP/s/results.csv" "$TMP/sim.jsonl" <<'EOF'
import csv, json, math, sys
rows = {(r["controller"], float(r["round_trip_delay_s"])): r for r in csv.DictReader(open(sys.argv[1]))}
sims = [json.loads(line) for line in open(sys.argv[2])]
assert len(rows) == 9 and len(sims) == 9, (len(rows), len(sims))
bad = compared = 0
for s in sims:
    r = rows[(s["controller"], s["_delay"])]
    for k, v in s.items():
        if k.startswith("_") or k in ("controller", "scenario", "finite") or k not in r:
            continue
        compared += 1
        got = float(r[k]) if r[k] != "" else None
        if (v is None) != (got is None) or (v is not None and not math.isclose(v, got, rel_tol=1e-9, abs_tol=1e-15)):
            print(f"  {s['controller']} delay {s['_delay']}: {k} sweep {r[k]!r} sim {v!r}")
            bad += 1
if compared < 9 * 12:
    print(f"  only {compared} values compared")
    bad += 1
sys.exit(1 if bad else 0)
EOF
}
check "9 rows whose metrics equal ffteleop sim's, point by point" compare

# 2. A rerun runs nothing and leaves the results as they were.
cp "$TMP/s/results.csv" "$TMP/first.csv"
"$FF" sweep "$TMP/small.pbtxt" --out "$TMP/s" --no-plot >/dev/null 2>"$TMP/err2"
check "rerun exits 0" [ $? -eq 0 ]
check "rerun skips all 9 points" grep -q "9 already done; running 0" "$TMP/err2"
check "rerun keeps results.csv byte for byte" cmp -s "$TMP/first.csv" "$TMP/s/results.csv"

# 3. Figures and report; the report again from the folder alone.
figures_ok() {
  n=0
  for f in "$1"/figures/*.png; do
    [ -s "$f" ] || return 1
    [ "$(head -c 4 "$f" | od -An -c | tr -d ' ')" = "211PNG" ] || return 1
    grep -q "](figures/$(basename "$f"))" "$1/report.md" || return 1
    n=$((n + 1))
  done
  [ "$n" -ge 10 ]
}
"$FF" sweep "$TMP/small.pbtxt" --out "$TMP/s" >/dev/null 2>&1
check "10 non-empty PNG figures, each linked from report.md" figures_ok "$TMP/s"
check "report.md has the stability boundary and the command" \
  sh -c "grep -q '## Stability boundary' '$TMP/s/report.md' && grep -q 'ffteleop sweep' '$TMP/s/report.md'"
check "report.html has images and tables" \
  sh -c "grep -q '<img' '$TMP/s/report.html' && grep -q '<table' '$TMP/s/report.html'"
rm -rf "$TMP/s/figures" "$TMP/s/report.md" "$TMP/s/report.html"
"$FF" report "$TMP/s" >"$TMP/out3" 2>&1
check "ffteleop report DIR exits 0" [ $? -eq 0 ]
check "ffteleop report DIR redraws figures and report" figures_ok "$TMP/s"

# 4. Interrupted (SIGINT) and killed (SIGKILL) sweeps resume to the same rows.
# 30 s runs: long enough to stop part way (60 points, one thread), half the
# time of 60 s ones (this runs under the sanitizers too).
cat >"$TMP/long.pbtxt" <<'EOF'
name: "long"
scenario { simulation { duration_s: 30 } }
axis {
  name: "round_trip_delay_s"
  set { field: "link.forward_delay_s" scale: 0.5 }
  set { field: "link.backward_delay_s" scale: 0.5 }
  range { from: 0 to: 0.38 step: 0.02 }
}
EOF
"$FF" sweep "$TMP/long.pbtxt" --out "$TMP/ref" --jobs 1 --no-plot >/dev/null 2>&1
for sig in INT KILL; do
  "$FF" sweep "$TMP/long.pbtxt" --out "$TMP/$sig" --jobs 1 --no-plot >/dev/null 2>"$TMP/$sig.err" &
  SWEEP_PID=$!
  # Wait for the first rows, then stop it halfway.
  i=0
  while [ "$i" -lt 200 ] && [ "$(cat "$TMP/$sig/results.csv" 2>/dev/null | wc -l)" -lt 8 ]; do
    sleep 0.05; i=$((i + 1))
  done
  kill -"$sig" "$SWEEP_PID"
  wait "$SWEEP_PID" 2>/dev/null
  rc=$?
  SWEEP_PID=""
  rows=$(($(wc -l <"$TMP/$sig/results.csv") - 1))
  if [ "$sig" = INT ]; then
    check "SIGINT: exit 130 and says how to resume" \
      sh -c "[ $rc -eq 130 ] && grep -q 'run the same command again to resume' '$TMP/$sig.err'"
  else
    check "SIGKILL: killed" [ "$rc" -eq 137 ]
  fi
  check "$sig: stopped part way ($rows of 60 rows)" sh -c "[ $rows -ge 1 ] && [ $rows -lt 60 ]"
  "$FF" sweep "$TMP/long.pbtxt" --out "$TMP/$sig" --jobs 2 --no-plot >/dev/null 2>"$TMP/$sig.err2"
  check "$sig: the rerun reuses the stored points" grep -q "already done; running" "$TMP/$sig.err2"
  # Run times are in timing.csv, not in the rows: the files are equal byte for byte.
  check "$sig: resumed results.csv equals an uninterrupted sweep's" \
    cmp -s "$TMP/ref/results.csv" "$TMP/$sig/results.csv"
  check "$sig: resumed results.jsonl equals an uninterrupted sweep's" \
    cmp -s "$TMP/ref/results.jsonl" "$TMP/$sig/results.jsonl"
done

# 5. A bad file: exit 2, one line with file:line:column.
printf 'axis {\n  name: "d"\n  values: 1\n}\ncontrollers: "tunning"\n' >"$TMP/bad.pbtxt"
"$FF" sweep "$TMP/bad.pbtxt" --out "$TMP/bad" >/dev/null 2>"$TMP/bad.err"
check "bad file exits 2" [ $? -eq 2 ]
check "bad file's message is located" \
  grep -q "^ffteleop sweep: $TMP/bad.pbtxt:5:1: controllers = \"tunning\"" "$TMP/bad.err"
check "nothing written for a bad file" [ ! -e "$TMP/bad" ]

# 6. --passivity adds an axis of strings: each row equals `ffteleop sim --passivity`;
# the report is redrawn from the folder alone; a bad name exits 2, named.
cat >"$TMP/layers.pbtxt" <<'EOF'
name: "layers"
controllers: "direct"
scenario { simulation { duration_s: 20 } }
axis {
  name: "round_trip_delay_s"
  set { field: "link.forward_delay_s" scale: 0.5 }
  set { field: "link.backward_delay_s" scale: 0.5 }
  values: [0.4]
}
EOF
check "--help documents --passivity" sh -c "'$FF' sweep --help | grep -q -- '--passivity'"
"$FF" sweep "$TMP/layers.pbtxt" --out "$TMP/p" --passivity none,tdpa,wave >/dev/null 2>"$TMP/p.err"
check "--passivity sweep exits 0" [ $? -eq 0 ]
for m in none tdpa wave; do
  "$FF" sim --controller direct --json --passivity "$m" --set simulation.duration_s=20 \
    --set link.forward_delay_s=0.2 --set link.backward_delay_s=0.2 \
    | sed "s/^{/{\"_method\": \"$m\", /" >>"$TMP/psim.jsonl"
done
compare_layers() {
  /usr/bin/python3 - "$TMP/p/results.csv" "$TMP/psim.jsonl" <<'EOF'
import csv, json, math, sys
rows = {r["passivity"]: r for r in csv.DictReader(open(sys.argv[1]))}
sims = [json.loads(line) for line in open(sys.argv[2])]
assert sorted(rows) == ["none", "tdpa", "wave"], sorted(rows)
bad = 0
for s in sims:
    r = rows[s["_method"]]
    assert r["passivity.method"] == s["_method"], r["passivity.method"]
    for k in ("force_error_rms_n", "max_abs_position_drift_m", "dissipated_energy_j",
              "max_abs_velocity_mps", "impact_force_n"):
        got = float(r[k]) if r[k] != "" else None
        v = s[k]
        if (v is None) != (got is None) or (v is not None and not math.isclose(v, got, rel_tol=1e-9, abs_tol=1e-15)):
            print(f"  {s['_method']}: {k} sweep {r[k]!r} sim {v!r}")
            bad += 1
# Without a layer direct force diverges at 0.4 s round trip; TDPA keeps it bounded.
if rows["none"]["diverged"] != "true" or rows["tdpa"]["diverged"] != "false":
    print("  expected none diverged, tdpa stable:", rows["none"]["diverged"], rows["tdpa"]["diverged"])
    bad += 1
sys.exit(1 if bad else 0)
EOF
}
check "3 rows (none, tdpa, wave) whose metrics equal ffteleop sim --passivity's" compare_layers
check "the report names the layers in its boundary table" \
  grep -q "direct force (A) (passivity=tdpa)" "$TMP/p/report.md"
rm -f "$TMP/p/report.md"
"$FF" report "$TMP/p" >/dev/null 2>&1
check "ffteleop report DIR of a --passivity sweep" grep -q "passivity=wave" "$TMP/p/report.md"
"$FF" sweep "$TMP/layers.pbtxt" --out "$TMP/p" --passivity none,tdpa,wave --no-plot >/dev/null 2>"$TMP/p.err2"
check "--passivity rerun skips all 3 points" grep -q "3 already done; running 0" "$TMP/p.err2"
"$FF" sweep "$TMP/layers.pbtxt" --out "$TMP/pbad" --passivity none,tdpaa >/dev/null 2>"$TMP/pbad.err"
check "--passivity with an unknown name exits 2" [ $? -eq 2 ]
check "... naming it and the registered ones" \
  grep -q "^ffteleop sweep: --passivity: unknown passivity method 'tdpaa' (registered: none, tdpa, wave)" "$TMP/pbad.err"

# 7. Shards and their merge (docs/cluster.md): the merged folder equals the
# single sweep of section 1 (results, figures, tables) byte for byte; the merge
# refuses, writing nothing, a shard missing, twice, of another N or experiment,
# incomplete or stale; resuming the incomplete shard mends it.
check "run time in timing.csv, one line per point" \
  sh -c "[ \$(wc -l <'$TMP/s/timing.csv') -eq 10 ] && head -1 '$TMP/s/timing.csv' | grep -qx 'index,key,digest,wall_time_s'"
check "no wall_time_s in the rows" sh -c "! grep -q wall_time '$TMP/s/results.csv' '$TMP/s/results.jsonl'"
"$FF" sweep "$TMP/small.pbtxt" --shard 2/2 --list >"$TMP/list2"
check "--shard 2/2 --list: the odd indices" sh -c "[ \"\$(cut -d' ' -f1 '$TMP/list2' | tr '\n' ' ')\" = '1 3 5 7 ' ]"
for k in 1 2; do
  "$FF" sweep "$TMP/small.pbtxt" --shard $k/2 --out "$TMP/sh$k" --jobs 2 >/dev/null 2>"$TMP/sh$k.err"
  check "shard $k/2 exits 0" [ $? -eq 0 ]
done
check "a shard writes its manifest and no report" \
  sh -c "grep -q '\"shards\": 2' '$TMP/sh1/shard.json' && [ ! -e '$TMP/sh1/report.md' ] && [ ! -e '$TMP/sh1/figures' ]"
check "shard 1/2 ran 5 of 9 points" grep -q "shard 1/2: 5 of 9 points" "$TMP/sh1.err"
"$FF" report "$TMP/sh1" >/dev/null 2>"$TMP/sh1.report.err"
check "ffteleop report of a shard exits 2, pointing to the merge" \
  sh -c "[ $? -eq 2 ] && grep -q 'a shard of a sweep: its report is the merge' '$TMP/sh1.report.err'"
"$FF" sweep --merge "$TMP/m" "$TMP/sh2" "$TMP/sh1" >"$TMP/m.out" 2>"$TMP/m.err"
check "merge exits 0" [ $? -eq 0 ]
for f in results.csv results.jsonl experiment.pbtxt figures/tables.md; do
  check "merged $f equals the single sweep's" cmp -s "$TMP/s/$f" "$TMP/m/$f"
done
same_figures() {
  n=0
  for f in "$TMP/s"/figures/*.png; do
    cmp -s "$f" "$TMP/m/figures/$(basename "$f")" || { echo "  differs: $(basename "$f")"; return 1; }
    n=$((n + 1))
  done
  [ "$n" -ge 10 ]
}
check "merged figures equal the single sweep's, byte for byte" same_figures
# report.md differs in its command block only (the merge and the shards' commands).
strip_command() { awk '/^```sh$/ { skip = 1 } !skip { print } /^```$/ && skip { skip = 0 }' "$1"; }
strip_command "$TMP/s/report.md" >"$TMP/s.report"
strip_command "$TMP/m/report.md" >"$TMP/m.report"
check "merged report.md equals the single one but for the command" cmp -s "$TMP/s.report" "$TMP/m.report"
check "merged report.md names the shards' commands" grep -q "^# shard 2/2: ffteleop sweep .*--shard 2/2" "$TMP/m/report.md"
refused() { # refused NAME PATTERN DIR...: exit 2, the message, nothing written
  name=$1 pattern=$2
  shift 2
  rm -rf "$TMP/r"
  "$FF" sweep --merge "$TMP/r" "$@" >/dev/null 2>"$TMP/r.err"
  rc=$?
  check "merge refuses $name (exit 2, nothing written)" sh -c "[ $rc -eq 2 ] && [ ! -e '$TMP/r' ]"
  check "... saying so: $pattern" grep -q -- "$pattern" "$TMP/r.err"
}
refused "a missing shard" "shard 2 of 2 missing" "$TMP/sh1"
refused "a shard twice" "sh1: shard 1/2 again" "$TMP/sh1" "$TMP/sh2" "$TMP/sh1"
"$FF" sweep "$TMP/small.pbtxt" --shard 3/3 --out "$TMP/n3" >/dev/null 2>&1
refused "a shard of another N" "n3: shard 3/3, but .*sh1 is shard 1/2" "$TMP/sh1" "$TMP/sh2" "$TMP/n3"
sed 's/values: \[0, 0.2, 0.4\]/values: [0, 0.2, 0.3]/' "$TMP/small.pbtxt" >"$TMP/other.pbtxt"
"$FF" sweep "$TMP/other.pbtxt" --shard 2/2 --out "$TMP/o2" >/dev/null 2>&1
refused "a shard of another experiment" "o2: a different experiment" "$TMP/sh1" "$TMP/o2"
refused "a folder that is no shard" "s: no shard.json" "$TMP/sh1" "$TMP/s"
cp -r "$TMP/sh2" "$TMP/cut"
sed -i '$d' "$TMP/cut/results.csv"
refused "an incomplete shard" "cut: shard 2/2 is incomplete: 1 of its 4 points has no row" "$TMP/sh1" "$TMP/cut"
cp -r "$TMP/sh2" "$TMP/stale"
sed -i '2s/^\([0-9]*,[^,]*\),[0-9a-f]*,/\1,0123456789abcdef,/' "$TMP/stale/results.csv"
sed -i '1s/"digest": "[0-9a-f]*"/"digest": "0123456789abcdef"/' "$TMP/stale/results.jsonl"
refused "a stale point" "stale: point 1 .* is stale" "$TMP/sh1" "$TMP/stale"
"$FF" sweep "$TMP/small.pbtxt" --shard 2/2 --out "$TMP/cut" >/dev/null 2>"$TMP/cut.err"
check "rerunning the incomplete shard runs only its missing point" grep -q "3 already done; running 1" "$TMP/cut.err"
"$FF" sweep --merge "$TMP/m2" "$TMP/sh1" "$TMP/cut" --no-plot >/dev/null 2>&1
check "then the merge equals the single sweep" cmp -s "$TMP/s/results.csv" "$TMP/m2/results.csv"
"$FF" sweep "$TMP/small.pbtxt" --shard 3/2 >/dev/null 2>"$TMP/bad-shard.err"
check "--shard 3/2 exits 2, saying why" \
  sh -c "[ $? -eq 2 ] && grep -q -- '--shard 3/2: K must be in \[1, N\]' '$TMP/bad-shard.err'"

[ $fail -eq 0 ] && echo "all sweep checks passed"
exit $fail
