#!/bin/sh
# `ffteleop tune` end to end (docs/tuning.md): a tune whose optimum is
# analytic finds it (duration_s is the simulated time the parameter sets, so
# (duration_s - 1.7)^2 is least at 1.7, to the 1 ms step); the same file and
# seed give byte-identical tune.json, best.pbtxt and convergence.csv, also
# with another --jobs; a tune interrupted by SIGINT (or killed) resumes from
# its stored rows to the uninterrupted result without running any point twice; a
# complete rerun runs nothing; two objectives give a Pareto front; bad tune
# files exit 2 with file:line:column and run nothing; --slurm (through
# stand-ins for sbatch and squeue) gives the local files byte for byte.
# Usage: tune_test.sh FFTELEOP
set -u
FF=$1
TMP=$(mktemp -d)
TUNE_PID=""
cleanup() {
  [ -n "$TUNE_PID" ] && kill -KILL "$TUNE_PID" 2>/dev/null
  rm -rf "$TMP"
}
trap cleanup EXIT INT TERM
. "$(dirname "$0")/../support/check.sh"
PLOT=--no-plot
if /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then PLOT=""; fi
json() {  # json FILE EXPRESSION (python, `j` is the file's object)
  /usr/bin/python3 -c "import json, sys; j = json.load(open(sys.argv[1])); print($2)" "$1"
}

check "--help names the options" sh -c \
  "'$FF' tune --help | grep -q -- --max-evaluations && '$FF' tune --help | grep -q -- --list"

# 1. The known optimum.
cat >"$TMP/known.pbtxt" <<'EOF2'
name: "known"
controllers: "direct"
tune {
  param { path: "simulation.duration_s" from: 1 to: 3 }
  objective { term { metric: "duration_s" target: 1.7 } }
  search { global_evaluations: 30 local_evaluations: 40 starts: 2 seed: 3 tolerance: 1e-6 }
}
EOF2
"$FF" tune "$TMP/known.pbtxt" --out "$TMP/k1" $PLOT >"$TMP/k1.out" 2>"$TMP/k1.err"
check "known optimum: exit 0" [ $? -eq 0 ]
best=$(json "$TMP/k1/tune.json" 'j["best"]["params"]["simulation.duration_s"]')
check "known optimum: duration_s $best within 1 ms of 1.7" \
  /usr/bin/python3 -c "import sys; sys.exit(abs($best - 1.7) > 1e-3)"
check "known optimum: objective 0 (duration_s of the run is 1.700 s)" \
  [ "$(json "$TMP/k1/tune.json" 'j["best"]["value"]')" = "0" ]
check "progress lines on stderr (not a terminal)" grep -q "^tune: .* evaluations .*best" "$TMP/k1.err"
check "best.pbtxt runs with sim --config" sh -c \
  "'$FF' sim --controller direct --config '$TMP/k1/best.pbtxt' --json | grep -q '\"duration_s\": 1.7[,}]'"
check "report.md has the sensitivity table" grep -q "^### Sensitivity" "$TMP/k1/report.md"
check "convergence.csv: one row per evaluation" sh -c \
  "[ \$((\$(wc -l <'$TMP/k1/convergence.csv') - 1)) -eq $(json "$TMP/k1/tune.json" 'j["evaluations"]') ]"
[ -z "$PLOT" ] && check "figures/convergence.png" test -s "$TMP/k1/figures/convergence.png"
[ -z "$PLOT" ] && /usr/bin/python3 -c 'import markdown' 2>/dev/null &&
  check "report.html" grep -q "<table" "$TMP/k1/report.html"

# 2. The same file and seed give the same answer (another --jobs too).
"$FF" tune "$TMP/known.pbtxt" --out "$TMP/k2" --jobs 1 --no-plot >/dev/null 2>&1
for f in tune.json best.pbtxt convergence.csv; do
  check "same seed: $f byte-identical (--jobs 1 against all cores)" cmp -s "$TMP/k1/$f" "$TMP/k2/$f"
done
"$FF" tune "$TMP/known.pbtxt" --out "$TMP/k3" --seed 4 --no-plot >/dev/null 2>&1
check "another --seed: another path" sh -c "! cmp -s '$TMP/k1/convergence.csv' '$TMP/k3/convergence.csv'"
"$FF" tune "$TMP/known.pbtxt" --out "$TMP/k1" --no-plot >/dev/null 2>&1
check "a complete rerun runs nothing" [ "$(json "$TMP/k1/tune.json" 'j["runs"]')" = "0" ]
check "... and gives the same best" sh -c "[ '$(json "$TMP/k1/tune.json" 'j["best"]')' = '$(json "$TMP/k2/tune.json" 'j["best"]')' ]"

# 3. Interrupted by SIGINT, resumed: the uninterrupted result, no point run twice.
cat >"$TMP/slow.pbtxt" <<'EOF2'
name: "slow"
controllers: "direct" controllers: "backstepping" controllers: "tuning"
tune {
  param { path: "simulation.duration_s" from: 8 to: 16 }
  param { path: "backstepping.lambda" from: 0.5 to: 2 controllers: "tuning" }
  objective { term { metric: "duration_s" target: 12 }
              term { metric: "control_tv_n" controller: "tuning" weight: 1 } }
  search { global_evaluations: 40 local_evaluations: 20 starts: 2 seed: 5 }
}
EOF2
"$FF" tune "$TMP/slow.pbtxt" --out "$TMP/ref" --no-plot >/dev/null 2>&1
check "slow: exit 0" [ $? -eq 0 ]
check "slow: each run stored once (repeats answered from the cache)" sh -c \
  "[ $(json "$TMP/ref/tune.json" 'j["runs"]') -eq \$((\$(wc -l <'$TMP/ref/results.csv') - 1)) ] &&
   [ $(json "$TMP/ref/tune.json" 'j["repeats"]') -gt 0 ]"
check "slow: one best file per controller (a parameter applies to tuning only)" \
  test -s "$TMP/ref/best-tuning.pbtxt" -a -s "$TMP/ref/best-direct.pbtxt" -a ! -e "$TMP/ref/best.pbtxt"
# --jobs 1: slower, so that SIGINT lands mid-run even on a loaded machine
# (and the resumed run, on all cores, must still give the same result).
"$FF" tune "$TMP/slow.pbtxt" --out "$TMP/int" --jobs 1 --no-plot >/dev/null 2>"$TMP/int.err" &
TUNE_PID=$!
i=0
while [ "$i" -lt 400 ]; do
  rows=$(($(wc -l 2>/dev/null <"$TMP/int/results.csv" || echo 1) - 1))
  [ "$rows" -ge 30 ] && break
  sleep 0.02
  i=$((i + 1))
done
kill -INT "$TUNE_PID"
wait "$TUNE_PID"
rc=$?
TUNE_PID=""
check "SIGINT: exit 130 and says how to resume" \
  sh -c "[ $rc -eq 130 ] && grep -q 'run the same command again to resume' '$TMP/int.err'"
stored=$(($(wc -l <"$TMP/int/results.csv") - 1))
total=$(($(wc -l <"$TMP/ref/results.csv") - 1))
check "SIGINT: stopped part way ($stored of $total runs stored)" \
  sh -c "[ $stored -ge 30 ] && [ $stored -lt $total ]"
cp "$TMP/int/results.csv" "$TMP/int-snapshot.csv"
"$FF" tune "$TMP/slow.pbtxt" --out "$TMP/int" --no-plot >/dev/null 2>&1
check "resumed: exit 0" [ $? -eq 0 ]
check "resumed: every stored run reused" \
  [ "$(json "$TMP/int/tune.json" 'j["reused"]')" = "$stored" ]
check "resumed: runs now + runs stored = the uninterrupted run's runs (none twice)" sh -c \
  "[ \$(($(json "$TMP/int/tune.json" 'j["runs"]') + $stored)) -eq $(json "$TMP/ref/tune.json" 'j["runs"]') ]"
/usr/bin/python3 - "$TMP/int/results.csv" "$TMP/int-snapshot.csv" "$TMP/ref/results.csv" <<'EOF2'
import csv, sys
def rows(path):
    return [r for r in csv.DictReader(open(path, newline=""))]
final, snap, ref = rows(sys.argv[1]), rows(sys.argv[2]), rows(sys.argv[3])
keys = [r["key"] for r in final]
assert len(keys) == len(set(keys)), "a key stored twice"
assert sorted(keys) == sorted(r["key"] for r in ref), "not the uninterrupted run's keys"
by_key = {r["key"]: r for r in final}
for r in snap:  # the interrupted run's rows are kept as they were (not run again)
    a = dict(r); b = dict(by_key[r["key"]]); a.pop("index"); b.pop("index")
    assert a == b, r["key"]
EOF2
check "resumed: keys unique, the uninterrupted run's, stored rows unchanged" [ $? -eq 0 ]
for f in best-direct.pbtxt best-backstepping.pbtxt best-tuning.pbtxt convergence.csv; do
  check "resumed: $f equals the uninterrupted run's" cmp -s "$TMP/ref/$f" "$TMP/int/$f"
done
check "resumed: tune.json's best and evaluations equal the uninterrupted run's" sh -c \
  "[ '$(json "$TMP/int/tune.json" '(j["best"], j["evaluations"], j["base"])')' = '$(json "$TMP/ref/tune.json" '(j["best"], j["evaluations"], j["base"])')' ]"

# ... and killed (SIGKILL: no chance to finish): the complete rows are reused.
"$FF" tune "$TMP/slow.pbtxt" --out "$TMP/kill" --jobs 1 --no-plot >/dev/null 2>&1 &
TUNE_PID=$!
i=0
while [ "$i" -lt 400 ]; do
  rows=$(($(wc -l 2>/dev/null <"$TMP/kill/results.csv" || echo 1) - 1))
  [ "$rows" -ge 30 ] && break
  sleep 0.02
  i=$((i + 1))
done
kill -KILL "$TUNE_PID"
wait "$TUNE_PID"
rc=$?
TUNE_PID=""
check "SIGKILL: killed" [ "$rc" -eq 137 ]
"$FF" tune "$TMP/slow.pbtxt" --out "$TMP/kill" --no-plot >/dev/null 2>&1
reused=$(json "$TMP/kill/tune.json" 'j["reused"]')
check "killed, rerun: $reused runs reused, the rest run once" sh -c \
  "[ $reused -ge 30 ] && [ \$(($(json "$TMP/kill/tune.json" 'j["runs"]') + $reused)) -eq $(json "$TMP/ref/tune.json" 'j["runs"]') ]"
for f in best-tuning.pbtxt convergence.csv; do
  check "killed, rerun: $f equals the uninterrupted run's" cmp -s "$TMP/ref/$f" "$TMP/kill/$f"
done

# 4. Two objectives: the Pareto front of the evaluations.
cat >"$TMP/two.pbtxt" <<'EOF2'
name: "two"
controllers: "direct"
tune {
  param { path: "simulation.duration_s" from: 1 to: 3 }
  objective { name: "near" term { metric: "duration_s" target: 1.5 } }
  objective { name: "far" term { metric: "duration_s" target: 2.5 } }
  search { global_evaluations: 30 local_evaluations: 10 starts: 1 }
}
EOF2
"$FF" tune "$TMP/two.pbtxt" --out "$TMP/two" --no-plot >/dev/null 2>&1
/usr/bin/python3 - "$TMP/two/pareto.csv" "$TMP/two/convergence.csv" <<'EOF2'
import csv, sys
front = list(csv.DictReader(open(sys.argv[1])))
every = [r for r in csv.DictReader(open(sys.argv[2])) if r["feasible"] == "true"]
assert len(front) >= 3, len(front)
for p in front:  # non-dominated, inside [1.5, 2.5]
    d = float(p["simulation.duration_s"])
    assert 1.5 - 1e-3 <= d <= 2.5 + 1e-3, d
    for q in every:
        assert not (float(q["near"]) <= float(p["near"]) and float(q["far"]) <= float(p["far"])
                    and (float(q["near"]), float(q["far"])) != (float(p["near"]), float(p["far"])))
EOF2
check "two objectives: pareto.csv is the non-dominated set" [ $? -eq 0 ]
check "two objectives: the report's Pareto table" grep -q "^## Pareto front" "$TMP/two/report.md"

# 5. Bad files: located errors, nothing run.
bad() {  # bad NAME EXPECTED-MESSAGE TUNE-BODY
  printf 'controllers: "direct"\ntune {\n%s\n}\n' "$3" >"$TMP/$1.pbtxt"
  "$FF" tune "$TMP/$1.pbtxt" --out "$TMP/bad-$1" >/dev/null 2>"$TMP/$1.err"
  rc=$?
  check "bad file ($1): exit 2, '$2'" sh -c "[ $rc -eq 2 ] && grep -qF -- '$TMP/$1.pbtxt:$2' '$TMP/$1.err'"
  check "bad file ($1): nothing run" test ! -e "$TMP/bad-$1/results.csv"
}
OBJ='objective { term { metric: "duration_s" } }'
bad bounds '3:47: tune param simulation.duration_s to = 1: must be above from = 3' \
  "param { path: \"simulation.duration_s\" from: 3 to: 1 }
$OBJ"
bad log '3:38: tune param link.forward_delay_s from = 0: scale LOG needs from > 0' \
  "param { path: \"link.forward_delay_s\" from: 0 to: 1 scale: LOG }
$OBJ"
bad range '3:47: tune param simulation.duration_s to = 200000: must be in (0, 1e+05]' \
  "param { path: \"simulation.duration_s\" from: 1 to: 200000 }
$OBJ"
bad path '3:9: tune param path = "simulation.duration": no such scenario field' \
  "param { path: \"simulation.duration\" from: 1 to: 2 }
$OBJ"
bad empty '4:1: tune objective objective1: empty' \
  'param { path: "simulation.duration_s" from: 1 to: 2 }
objective { }'
bad metric '4:20: tune objective objective1 term metric = "duration": unknown metric' \
  'param { path: "simulation.duration_s" from: 1 to: 2 }
objective { term { metric: "duration" } }'
bad claims '4:13: tune objective objective1 claims_distance = true: needs the controllers' \
  'param { path: "simulation.duration_s" from: 1 to: 2 }
objective { claims_distance: true }'

"$FF" tune "$TMP/known.pbtxt" --list --out "$TMP/listed" >"$TMP/list.out" 2>&1
check "--list prints the space and runs nothing" sh -c \
  "grep -q 'simulation.duration_s in \[1, 3\] linear' '$TMP/list.out' && [ ! -e '$TMP/listed' ]"

# 6. --slurm through stand-ins for sbatch (each task of the array in turn,
# before it returns) and squeue (nothing queued): the rounds' files, the
# shards of deploy/slurm/sweep.sbatch, the rows taken over byte for byte, a
# failed task named and resumed. tests/integration/slurm_test.sh does the
# same on a real Slurm.
mkdir -p "$TMP/bin"
cat >"$TMP/bin/sbatch" <<'EOF2'
#!/bin/sh
array= out=
while [ $# -gt 0 ]; do
  case $1 in
    --array=*) array=${1#--array=} ;;
    --output=*) out=${1#--output=} ;;
    -*) ;;
    *) break ;;
  esac
  shift
done
echo "$$"
min=${array%-*} max=${array#*-}
t=$min
while [ "$t" -le "$max" ]; do
  SLURM_JOB_ID=$$ SLURM_ARRAY_JOB_ID=$$ SLURM_ARRAY_TASK_ID=$t SLURM_ARRAY_TASK_COUNT=$((max - min + 1)) \
    SLURM_ARRAY_TASK_MIN=$min SLURM_ARRAY_TASK_MAX=$max \
    bash "$@" >"$(echo "$out" | sed "s/%A/$$/; s/%a/$t/")" 2>&1
  t=$((t + 1))
done
EOF2
printf '#!/bin/sh\nexit 0\n' >"$TMP/bin/squeue"
chmod +x "$TMP/bin/sbatch" "$TMP/bin/squeue"
SCRIPT=$(cd "$(dirname "$0")/../.." && pwd)/deploy/slurm/sweep.sbatch
cat >"$TMP/slurm.pbtxt" <<'EOF2'
name: "slurm"
controllers: "direct" controllers: "tuning"
tune {
  param { path: "simulation.duration_s" from: 1 to: 3 }
  param { path: "backstepping.lambda" from: 0.5 to: 2 controllers: "tuning" }
  objective { term { metric: "duration_s" target: 1.7 } term { metric: "control_tv_n" controller: "tuning" } }
  search { global_evaluations: 6 global_lanes: 3 local_evaluations: 3 starts: 2 seed: 2 }
}
EOF2
"$FF" tune "$TMP/slurm.pbtxt" --out "$TMP/sl-local" --no-plot >/dev/null 2>&1
PATH=$TMP/bin:$PATH "$FF" tune "$TMP/slurm.pbtxt" --out "$TMP/sl" --no-plot --slurm --slurm-tasks 3 \
  --slurm-script "$SCRIPT" >/dev/null 2>"$TMP/sl.err"
check "--slurm (stand-in sbatch): exit 0" [ $? -eq 0 ] || tail -n 5 "$TMP/sl.err"
for f in tune.json best-direct.pbtxt best-tuning.pbtxt convergence.csv results.csv results.jsonl; do
  check "--slurm (stand-in sbatch): $f equals the local tune's, byte for byte" \
    cmp -s "$TMP/sl-local/$f" "$TMP/sl/$f"
done
check "--slurm: each round a file of points and its shards" sh -c \
  "grep -q '^point {' '$TMP'/sl/rounds/0000/points.pbtxt && ls '$TMP'/sl/rounds/*/shard-3/shard.json >/dev/null"
PATH=$TMP/bin:$PATH FFTELEOP_FAIL_SHARDS=2 "$FF" tune "$TMP/slurm.pbtxt" --out "$TMP/slf" --no-plot \
  --slurm --slurm-tasks 3 --slurm-script "$SCRIPT" >/dev/null 2>"$TMP/slf.err"
rc=$?
check "--slurm, task 1 failing: stops (exit $rc), naming the round folder and the task" sh -c \
  "[ $rc -ne 0 ] && grep -q 'round 0 (.*/slf/rounds/0000): Slurm job [0-9]*: 1 of 2 tasks failed' '$TMP/slf.err' &&
   grep -q 'task 1 (shard 2/2, .*/slf/rounds/0000/shard-2): ' '$TMP/slf.err'" || cat "$TMP/slf.err"
PATH=$TMP/bin:$PATH "$FF" tune "$TMP/slurm.pbtxt" --out "$TMP/slf" --no-plot --slurm --slurm-tasks 3 \
  --slurm-script "$SCRIPT" >/dev/null 2>&1
check "--slurm, rerun: resumes (round 0's shard 1 finds its run done)" \
  grep -q "shard 1/2: 1 of 2 points .*, 1 already done; running 0" "$TMP"/slf/rounds/0000/slurm-*_0.out
for f in best-tuning.pbtxt convergence.csv results.csv results.jsonl; do
  check "--slurm, rerun: $f equals the local tune's" cmp -s "$TMP/sl-local/$f" "$TMP/slf/$f"
done
"$FF" tune "$TMP/slurm.pbtxt" --out "$TMP/slx" --slurm --slurm-option=--array=1 >/dev/null 2>"$TMP/slx.err"
check "--slurm-option --array: refused (exit 2)" sh -c "[ $? -eq 2 ] && grep -q 'set by ffteleop tune --slurm' '$TMP/slx.err'"
exit $fail
