#!/bin/sh
# A sweep as a real Slurm array job (docs/cluster.md): a one-node Slurm 22.05
# of the test's own (munged with its own key and socket, slurmctld and slurmd
# on ports 16817/16818, state and spool in a temporary folder) inside a
# network namespace with only loopback, so nothing listens outside it.
#  1. the delay sweep (deploy/experiments/delay-sweep.pbtxt on a 20 s
#     scenario) as an array of 4 tasks (deploy/slurm/sweep.sbatch), merged by
#     deploy/slurm/merge.sbatch, equals the single-machine `ffteleop sweep` of
#     the same file byte for byte (results, figures, tables);
#  2. with one task made to fail (FFTELEOP_FAIL_SHARDS) the array fails and the
#     merge refuses the set, naming the missing shard and writing nothing;
#     that task resubmitted alone (sbatch --array=2) takes N from the other
#     shards, and the merge gives the same bytes again;
#  3. the merge refuses a shard of another N (one task with FFTELEOP_SHARDS=3)
#     and a shard of another experiment;
#  4. --live: two tasks at once, each with its own DDS domains, each row with
#     the delays of its own point's netem;
#  5. `ffteleop tune --slurm` (each round of new runs an array of
#     sweep.sbatch) gives the local tune's files byte for byte; with a task
#     made to fail it stops naming the round folder and the task, and the
#     rerun resumes to the same files.
# Usage: slurm_test.sh BIN_DIR. Needs root (namespace, daemons); exits 77
# (skipped) without root, Slurm, munge or matplotlib.
set -u
BIN=$1
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
FF=$BIN/ffteleop
skip() {
  echo "skip: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "needs root (a network namespace and the Slurm daemons)"
for p in slurmctld slurmd sbatch squeue sinfo scontrol scancel munged ip nsenter; do
  command -v "$p" >/dev/null 2>&1 || skip "$p is not installed (Debian: slurm-wlm, munge, iproute2)"
done
/usr/bin/python3 -c 'import matplotlib, numpy, markdown' 2>/dev/null ||
  skip "/usr/bin/python3 lacks matplotlib/numpy/markdown (the merge draws the figures)"
NS=ffteleop-slurm-$$
ip netns add "$NS" 2>/dev/null || skip "ip netns is not available"

TMP=$(mktemp -d /tmp/ffteleop-slurm.XXXXXX)
chmod 755 "$TMP" # munged wants its socket's folders searchable
cleanup() {
  # Everything the test started runs in its namespace: the daemons, the
  # job steps (slurmstepd) and their sweeps.
  [ -n "${SLURM_CONF:-}" ] && nsenter --net="/var/run/netns/$NS" scancel --quiet --user=root >/dev/null 2>&1
  for sig in TERM KILL; do
    pids=$(ip netns pids "$NS" 2>/dev/null)
    [ -z "$pids" ] && break
    # shellcheck disable=SC2086
    kill -"$sig" $pids 2>/dev/null
    i=0
    while [ $i -lt 50 ] && [ -n "$(ip netns pids "$NS" 2>/dev/null)" ]; do
      sleep 0.1
      i=$((i + 1))
    done
  done
  ip netns del "$NS" 2>/dev/null
  rm -rf "$TMP"
}
trap cleanup EXIT
trap 'exit 1' INT TERM
. "$(dirname "$0")/../support/check.sh"
in_ns() { nsenter --net="/var/run/netns/$NS" "$@"; }
# Only loopback, up. glibc's getaddrinfo (AI_ADDRCONFIG, which Slurm uses)
# counts no IPv4 as configured when 127.0.0.1 is the only address: a second
# loopback address makes it resolve 127.0.0.1.
in_ns ip link set lo up
in_ns ip addr add 127.0.0.2/8 dev lo

# Munge with its own key and socket.
mkdir -p "$TMP/state" "$TMP/spool" "$TMP/logs"
if command -v mungekey >/dev/null 2>&1; then
  mungekey --create --keyfile="$TMP/munge.key" >/dev/null 2>&1
else
  dd if=/dev/urandom of="$TMP/munge.key" bs=1024 count=1 2>/dev/null
fi
chmod 400 "$TMP/munge.key"
in_ns munged --foreground --force --socket="$TMP/munge.sock" --key-file="$TMP/munge.key" \
  --pid-file="$TMP/munged.pid" --log-file="$TMP/munged.log" --seed-file="$TMP/munged.seed" \
  >"$TMP/munged.out" 2>&1 &

export SLURM_CONF="$TMP/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=ffteleop-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$TMP/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$TMP/state
SlurmdSpoolDir=$TMP/spool
SlurmctldPidFile=$TMP/slurmctld.pid
SlurmdPidFile=$TMP/slurmd.pid
SlurmctldLogFile=$TMP/slurmctld.log
SlurmdLogFile=$TMP/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
SchedulerType=sched/builtin
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
PlugStackConfig=$TMP/plugstack.conf
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
: >"$TMP/plugstack.conf"
i=0
while [ $i -lt 50 ] && [ ! -S "$TMP/munge.sock" ]; do sleep 0.1; i=$((i + 1)); done
check "munged runs on its own socket" [ -S "$TMP/munge.sock" ] || { cat "$TMP/munged.out"; exit 1; }
in_ns slurmctld -D -f "$SLURM_CONF" >"$TMP/slurmctld.out" 2>&1 &
in_ns slurmd -D -f "$SLURM_CONF" -N localhost >"$TMP/slurmd.out" 2>&1 &
node_idle() { [ "$(in_ns sinfo -h -N -o %T 2>/dev/null)" = idle ]; }
i=0
while [ $i -lt 300 ] && ! node_idle; do sleep 0.1; i=$((i + 1)); done
check "slurmctld and slurmd up, the node idle" node_idle ||
  { tail -n 20 "$TMP/slurmctld.out" "$TMP/slurmd.out"; exit 1; }
listening() { # every listening TCP socket of the namespace: Slurm's two ports only
  in_ns ss -Hltn | awk '{ print $4 }' | sed 's/.*://' | sort -n | tr '\n' ' '
}
check "only slurmctld and slurmd listen, inside the namespace" [ "$(listening)" = "16817 16818 " ]
check "nothing of the test listens outside it" \
  sh -c "! ss -Hltn | awk '{ print \$4 }' | grep -q -E ':1681[78]\$'"

# The experiment: the delay sweep on a 20 s scenario (153 points).
EXP=$TMP/delay-sweep.pbtxt
cat "$ROOT/deploy/experiments/delay-sweep.pbtxt" >"$EXP"
echo 'scenario { simulation { duration_s: 20 } }' >>"$EXP"
SBATCH=$ROOT/deploy/slurm/sweep.sbatch
MERGE=$ROOT/deploy/slurm/merge.sbatch
# submit ARGS...: sbatch, then wait (polling squeue every 0.2 s, at most 90 s:
# `sbatch --wait` polls far more slowly); succeeds when every task of the job
# COMPLETED. The jobs see FFTELEOP_BIN.
submit() {
  job=$(FFTELEOP_BIN=$BIN in_ns sbatch --parsable -o "$TMP/logs/%x-%A_%a.out" "$@") || return 1
  job=${job%%;*}
  i=0
  while [ -n "$(in_ns squeue -h -j "$job" 2>/dev/null)" ]; do
    [ $i -lt 450 ] || { echo "  job $job still running after 90 s"; return 1; }
    sleep 0.2
    i=$((i + 1))
  done
  echo "  job $job finished, waited about $((i / 5)) s"
  states=$(in_ns scontrol -o show job "$job" | sed -n 's/.* JobState=\([A-Z_]*\) .*/\1/p' | sort -u)
  [ "$states" = COMPLETED ]
}
same_as_single() { # same_as_single DIR [--no-figures]: results, figures and tables equal the single sweep's
  for f in results.csv results.jsonl experiment.pbtxt figures/tables.md; do
    cmp "$TMP/single/$f" "$1/$f" || return 1
  done
  [ "${2:-}" = --no-figures ] && return 0
  n=0
  for f in "$TMP/single"/figures/*.png; do
    cmp "$f" "$1/figures/$(basename "$f")" || return 1
    n=$((n + 1))
  done
  [ "$n" -ge 14 ] || { echo "  only $n figures"; return 1; }
}

start=$(date +%s)
"$FF" sweep "$EXP" --out "$TMP/single" --jobs 2 >/dev/null 2>"$TMP/single.err"
check "the single-machine sweep exits 0" [ $? -eq 0 ] || cat "$TMP/single.err"

# 1. Four tasks, then the merge as a job of its own.
submit --array=0-3 -c 1 "$SBATCH" "$EXP" "$TMP/run1"
check "an array of 4 tasks: every task exits 0" [ $? -eq 0 ] || tail -n 5 "$TMP"/logs/*
check "4 shard folders with their manifests" \
  sh -c "[ \$(ls '$TMP'/run1/shard-*/shard.json | wc -l) -eq 4 ]"
check "task 1 ran shard 2/4 on 1 CPU (--jobs 1)" \
  grep -q -- '"command": ".*--shard 2/4 --out .*/run1/shard-2 --jobs 1"' "$TMP/run1/shard-2/shard.json"
if [ -x "$ROOT/build/bin/ffteleop" ]; then
  # Without FFTELEOP_BIN: the repository's build/bin, from the script's path.
  submit --export=ALL,FFTELEOP_BIN= "$MERGE" "$TMP/run1"
  check "merge.sbatch exits 0" [ $? -eq 0 ] || tail -n 5 "$TMP"/logs/ffteleop-merge*
  check "... with the repository's build/bin when FFTELEOP_BIN is not set" \
    grep -q "merge.sbatch: merging .* ($ROOT/build/bin/ffteleop)" "$TMP"/logs/ffteleop-merge*
else
  submit "$MERGE" "$TMP/run1"
  check "merge.sbatch exits 0" [ $? -eq 0 ] || tail -n 5 "$TMP"/logs/ffteleop-merge*
fi
check "the merged array equals the single-machine sweep, byte for byte" same_as_single "$TMP/run1/merged"

# 2. A failed task: the merge refuses; the task resubmitted alone mends it.
submit --array=0-3 -c 1 --export=ALL,FFTELEOP_FAIL_SHARDS=3 "$SBATCH" "$EXP" "$TMP/run2"
check "an array with a failing task fails" [ $? -ne 0 ]
check "... and leaves no folder for shard 3" [ ! -e "$TMP/run2/shard-3" ]
"$FF" sweep --merge "$TMP/run2/merged" "$TMP"/run2/shard-* >/dev/null 2>"$TMP/refused.err"
rc=$?
check "the merge refuses the set without shard 3 (exit 2)" [ $rc -eq 2 ]
check "... naming it" grep -q "refused, nothing written: shard 3 of 4 missing" "$TMP/refused.err" ||
  cat "$TMP/refused.err"
check "... and writing nothing" [ ! -e "$TMP/run2/merged" ]
submit --array=2 -c 1 "$SBATCH" "$EXP" "$TMP/run2"
check "task 2 resubmitted alone exits 0" [ $? -eq 0 ]
check "... as shard 3/4 (N from the other shards' manifests)" \
  grep -q '"shard": 3,' "$TMP/run2/shard-3/shard.json"
"$FF" sweep --merge "$TMP/run2/merged" "$TMP"/run2/shard-* --no-plot >/dev/null 2>"$TMP/merge2.err"
check "then the merge exits 0" [ $? -eq 0 ] || cat "$TMP/merge2.err"
check "... and its results and tables equal the single-machine sweep's, byte for byte" \
  same_as_single "$TMP/run2/merged" --no-figures

# 3. Shards that do not belong.
submit --array=0 -c 1 --export=ALL,FFTELEOP_SHARDS=3 "$SBATCH" "$EXP" "$TMP/run3"
check "one task of a 3-shard split exits 0" [ $? -eq 0 ]
"$FF" sweep --merge "$TMP/m3" "$TMP/run3/shard-1" "$TMP/run2/shard-2" "$TMP/run2/shard-3" \
  "$TMP/run2/shard-4" >/dev/null 2>"$TMP/n.err"
check "the merge refuses a shard of another N" \
  sh -c "[ $? -eq 2 ] && grep -q 'run3/shard-1 is shard 1/3 (a different number of shards)' '$TMP/n.err' && [ ! -e '$TMP/m3' ]" ||
  cat "$TMP/n.err"
sed 's/duration_s: 20/duration_s: 19/' "$EXP" >"$TMP/other.pbtxt"
"$FF" sweep "$TMP/other.pbtxt" --shard 1/4 --out "$TMP/other-1" --jobs 2 >/dev/null 2>&1
"$FF" sweep --merge "$TMP/m4" "$TMP/other-1" "$TMP/run2/shard-2" "$TMP/run2/shard-3" \
  "$TMP/run2/shard-4" >/dev/null 2>"$TMP/e.err"
check "the merge refuses a shard of another experiment" \
  sh -c "[ $? -eq 2 ] && grep -q 'a different experiment' '$TMP/e.err' && [ ! -e '$TMP/m4' ]" ||
  cat "$TMP/e.err"
# 4. Live points: two tasks at once on the node, each through its own master,
# netem and slave on DDS domains of its own (FFTELEOP_DOMAIN_BASE + 2T): each
# measures its own point's delays.
cat >"$TMP/live.pbtxt" <<'EOF2'
name: "live-small"
controllers: "tuning"
scenario { simulation { duration_s: 3 } }
forward: "delay {one_way_ms}ms"
backward: "delay {one_way_ms}ms"
axis { name: "one_way_ms" values: [20, 60] }
EOF2
submit --array=0-1 -c 1 --export=ALL,FFTELEOP_DOMAIN_BASE=150 "$SBATCH" "$TMP/live.pbtxt" "$TMP/live" \
  --live --no-status
check "a live array of 2 tasks exits 0" [ $? -eq 0 ] || tail -n 5 "$TMP"/logs/*
check "... the tasks on DDS domains 150 and 152" sh -c \
  "grep -q -- '--domain 150' '$TMP/live/shard-1/shard.json' && grep -q -- '--domain 152' '$TMP/live/shard-2/shard.json'"
"$FF" sweep --merge "$TMP/live/merged" "$TMP"/live/shard-* --no-plot >/dev/null 2>"$TMP/live.err"
check "the live shards merge" [ $? -eq 0 ] || cat "$TMP/live.err"
own_delays() {
  /usr/bin/python3 - "$TMP/live/merged/results.csv" <<'EOF2'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ok = len(rows) == 2
for r in rows:
    spec = float(r["one_way_ms"])
    for c in ("forward_delay_p50_ms", "backward_delay_p50_ms"):
        if r[c] == "" or abs(float(r[c]) - spec) > 2.0:
            print(f"  {r['key']}: {c} = {r[c]!r}, spec {spec} ms")
            ok = False
sys.exit(0 if ok else 1)
EOF2
}
check "... each row measured its own netem's delay (p50 within 2 ms)" own_delays
# 5. A tune whose rounds run on the array (ffteleop tune --slurm): the same
# result as the tune run locally, byte for byte; a failed task stops it naming
# the round folder and the task; the rerun resumes to the same result.
cat >"$TMP/tune.pbtxt" <<'EOF2'
name: "slurm-tune"
controllers: "direct"
tune {
  param { path: "simulation.duration_s" from: 1 to: 3 }
  objective { term { metric: "duration_s" target: 1.7 } }
  search { global_evaluations: 8 global_lanes: 4 local: "none" seed: 3 }
}
EOF2
tune_start=$(date +%s)
"$FF" tune "$TMP/tune.pbtxt" --out "$TMP/tune-local" --no-plot >/dev/null 2>"$TMP/tune-local.err"
check "the local tune exits 0" [ $? -eq 0 ] || cat "$TMP/tune-local.err"
t0=$(date +%s.%N)
in_ns "$FF" tune "$TMP/tune.pbtxt" --out "$TMP/tune-slurm" --no-plot --slurm --slurm-tasks 2 \
  --slurm-option=-c1 --slurm-script "$SBATCH" >/dev/null 2>"$TMP/tune-slurm.err"
check "tune --slurm exits 0" [ $? -eq 0 ] || tail -n 20 "$TMP/tune-slurm.err"
rounds=$(ls -d "$TMP"/tune-slurm/rounds/* 2>/dev/null | wc -l)
echo "  tune --slurm: $rounds rounds in $(awk "BEGIN { printf \"%.1f\", $(date +%s.%N) - $t0 }") s"
check "... its rounds ran as arrays ($rounds rounds, a task of 2 with shard 2/2)" sh -c \
  "[ $rounds -ge 3 ] && grep -q -- '--shard 2/2 .* --jobs 1' '$TMP'/tune-slurm/rounds/*/shard-2/shard.json"
for f in tune.json best.pbtxt convergence.csv results.csv results.jsonl; do
  check "tune --slurm: $f equals the local tune's, byte for byte" \
    cmp "$TMP/tune-local/$f" "$TMP/tune-slurm/$f"
done
in_ns env FFTELEOP_FAIL_SHARDS=2 "$FF" tune "$TMP/tune.pbtxt" --out "$TMP/tune-fail" --no-plot \
  --slurm --slurm-tasks 2 --slurm-option=-c1 --slurm-script "$SBATCH" >/dev/null 2>"$TMP/tune-fail.err"
rc=$?
check "tune --slurm with a failing task stops (exit $rc)" [ $rc -ne 0 ]
check "... naming the round folder and the task" \
  grep -q "^ffteleop tune: round [0-9]* (.*/tune-fail/rounds/[0-9]*): Slurm job [0-9]*.*1 of 2 tasks failed" \
  "$TMP/tune-fail.err" || cat "$TMP/tune-fail.err"
check "... task 1, shard 2/2, with its log" grep -q "task 1 (shard 2/2, .*shard-2): .* log .*_1.out" \
  "$TMP/tune-fail.err"
in_ns "$FF" tune "$TMP/tune.pbtxt" --out "$TMP/tune-fail" --no-plot --slurm --slurm-tasks 2 \
  --slurm-option=-c1 --slurm-script "$SBATCH" >/dev/null 2>"$TMP/tune-resume.err"
check "the rerun resumes and exits 0" [ $? -eq 0 ] || tail -n 20 "$TMP/tune-resume.err"
check "... reusing the stored runs" grep -q "evaluations, .* runs in .* ([1-9][0-9]* reused" "$TMP/tune-resume.err"
for f in best.pbtxt convergence.csv results.csv results.jsonl; do
  check "resumed tune --slurm: $f equals the local tune's" cmp "$TMP/tune-local/$f" "$TMP/tune-fail/$f"
done
echo "slurm test: the tunes took $(($(date +%s) - tune_start)) s"
echo "slurm test: $(($(date +%s) - start)) s after the cluster was up"

[ $fail -eq 0 ] && echo "all slurm checks passed"
exit $fail
