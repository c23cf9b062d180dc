#!/bin/sh
# deploy/slurm/sweep.sbatch and merge.sbatch without Slurm (docs/cluster.md):
# run as an array task would be (SLURM_* variables set by hand) with a
# stand-in ffteleop that prints its arguments, they pass the right shard,
# N, --jobs and --domain; take N from the shards in OUTROOT for a
# resubmitted task; refuse what they cannot decide, exit 2 with a message.
# The real array job is tests/integration/slurm_test.sh (root).
# Usage: slurm_scripts_test.sh
set -u
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
command -v bash >/dev/null || { echo "skip: no bash"; exit 77; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT INT TERM
. "$(dirname "$0")/../support/check.sh"
SB=$ROOT/deploy/slurm/sweep.sbatch
MB=$ROOT/deploy/slurm/merge.sbatch

mkdir -p "$TMP/bin"
printf '#!/bin/sh\necho "$@"\n' >"$TMP/bin/ffteleop"
chmod +x "$TMP/bin/ffteleop"
# task ID COUNT MIN MAX [VAR=VALUE...] -- ARGS...: sweep.sbatch as array task ID.
task() {
  id=$1 count=$2 min=$3 max=$4
  shift 4
  env FFTELEOP_BIN="$TMP/bin" SLURM_JOB_ID=7 SLURM_ARRAY_JOB_ID=7 SLURM_ARRAY_TASK_ID="$id" \
    SLURM_ARRAY_TASK_COUNT="$count" SLURM_ARRAY_TASK_MIN="$min" SLURM_ARRAY_TASK_MAX="$max" \
    "$@" 2>"$TMP/err" | tail -n 1
}
manifest() { # manifest DIR N: a shard.json as ffteleop writes it (one member a line)
  mkdir -p "$1"
  printf '{\n  "shard": 1,\n  "shards": %s,\n  "mode": "offline"\n}\n' "$2" >"$1/shard.json"
}

check "task 1 of 4 with 3 CPUs: shard 2/4, --jobs 3" \
  [ "$(task 1 4 0 3 SLURM_CPUS_PER_TASK=3 "$SB" F.pbtxt "$TMP/o")" = \
    "sweep F.pbtxt --shard 2/4 --out $TMP/o/shard-2 --jobs 3" ]
check "without -c: --jobs 1; extra options passed on" \
  [ "$(task 0 2 0 1 "$SB" F.pbtxt "$TMP/o" --idealized)" = \
    "sweep F.pbtxt --shard 1/2 --out $TMP/o/shard-1 --jobs 1 --idealized" ]
check "--jobs given: kept, none added" \
  [ "$(task 0 2 0 1 SLURM_CPUS_PER_TASK=3 "$SB" F.pbtxt "$TMP/o" --jobs 5)" = \
    "sweep F.pbtxt --shard 1/2 --out $TMP/o/shard-1 --jobs 5" ]
check "--live: task 3 on domain base + 6, no --jobs" \
  [ "$(task 3 4 0 3 FFTELEOP_DOMAIN_BASE=100 "$SB" F.pbtxt "$TMP/o" --live)" = \
    "sweep F.pbtxt --shard 4/4 --out $TMP/o/shard-4 --domain 106 --live" ]

manifest "$TMP/r/shard-1" 4
manifest "$TMP/r/shard-2" 4
check "a resubmitted task (--array=2) takes N from the shards in OUTROOT" \
  [ "$(task 2 1 2 2 "$SB" F.pbtxt "$TMP/r")" = "sweep F.pbtxt --shard 3/4 --out $TMP/r/shard-3 --jobs 1" ]
check "task 0 resubmitted alone too" \
  [ "$(task 0 1 0 0 "$SB" F.pbtxt "$TMP/r")" = "sweep F.pbtxt --shard 1/4 --out $TMP/r/shard-1 --jobs 1" ]
check "a whole array of the same N" \
  [ "$(task 3 4 0 3 "$SB" F.pbtxt "$TMP/r")" = "sweep F.pbtxt --shard 4/4 --out $TMP/r/shard-4 --jobs 1" ]
check "FFTELEOP_SHARDS wins" \
  [ "$(task 5 8 0 7 FFTELEOP_SHARDS=8 "$SB" F.pbtxt "$TMP/r")" = \
    "sweep F.pbtxt --shard 6/8 --out $TMP/r/shard-6 --jobs 1" ]

refused() { # refused PATTERN ID COUNT MIN MAX [VAR=VALUE...] SCRIPT ARGS...: exit 2, PATTERN
  pattern=$1 id=$2 count=$3 min=$4 max=$5
  shift 5
  env FFTELEOP_BIN="$TMP/bin" SLURM_JOB_ID=7 SLURM_ARRAY_TASK_ID="$id" SLURM_ARRAY_TASK_COUNT="$count" \
    SLURM_ARRAY_TASK_MIN="$min" SLURM_ARRAY_TASK_MAX="$max" "$@" >/dev/null 2>"$TMP/err"
  rc=$?
  [ $rc -eq 2 ] && grep -q -- "$pattern" "$TMP/err" || { cat "$TMP/err"; return 1; }
}
check "a new whole array of another N into an old OUTROOT: refused" \
  refused "holds shards of N = 4, but this array has 8 tasks: set FFTELEOP_SHARDS=4" \
  5 8 0 7 "$SB" F.pbtxt "$TMP/r"
manifest "$TMP/r/shard-3" 3
check "shards of several N in OUTROOT: refused" refused "holds shards of several N (3 4 )" \
  2 1 2 2 "$SB" F.pbtxt "$TMP/r"
check "--out among the options: refused" refused "--out: set by sweep.sbatch" \
  0 2 0 1 "$SB" F.pbtxt "$TMP/o" --out x
check "--live past DDS domain 232: refused" refused "would take DDS domains 240 and 241" \
  120 200 0 199 "$SB" F.pbtxt "$TMP/o" --live
check "a task past N: refused" refused "task 4 is shard 5, but N = 4" \
  4 1 4 4 FFTELEOP_SHARDS=4 "$SB" F.pbtxt "$TMP/o"
check "no ffteleop: refused" refused "no such program (set FFTELEOP_BIN" \
  0 2 0 1 FFTELEOP_BIN="$TMP/none" "$SB" F.pbtxt "$TMP/o"
env FFTELEOP_BIN="$TMP/bin" "$SB" F.pbtxt "$TMP/o" >/dev/null 2>"$TMP/err"
check "not an array task: exit 2" sh -c "[ $? -eq 2 ] && grep -q 'not an array task' '$TMP/err'"
env FFTELEOP_BIN="$TMP/bin" SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=4 SLURM_ARRAY_TASK_MIN=0 \
  SLURM_ARRAY_TASK_MAX=3 FFTELEOP_FAIL_SHARDS=1,2 "$SB" F.pbtxt "$TMP/o" >/dev/null 2>"$TMP/err"
check "FFTELEOP_FAIL_SHARDS: that shard exits 1 at once" \
  sh -c "[ $? -eq 1 ] && grep -q 'shard 2/4: failing on purpose' '$TMP/err'"

mkdir -p "$TMP/m/shard-1" "$TMP/m/shard-2"
check "merge.sbatch: --merge OUTROOT/merged OUTROOT/shard-*" \
  [ "$(FFTELEOP_BIN="$TMP/bin" "$MB" "$TMP/m" 2>/dev/null | tail -n 1)" = \
    "sweep --merge $TMP/m/merged $TMP/m/shard-1 $TMP/m/shard-2" ]
check "merge.sbatch OUTROOT OUT --no-plot" \
  [ "$(FFTELEOP_BIN="$TMP/bin" "$MB" "$TMP/m" "$TMP/out" --no-plot 2>/dev/null | tail -n 1)" = \
    "sweep --merge $TMP/out $TMP/m/shard-1 $TMP/m/shard-2 --no-plot" ]
FFTELEOP_BIN="$TMP/bin" "$MB" "$TMP/empty" >/dev/null 2>"$TMP/err"
check "merge.sbatch without shard folders: exit 2" sh -c "[ $? -eq 2 ] && grep -q 'no shard-\\* folders' '$TMP/err'"

[ $fail -eq 0 ] && echo "all slurm script checks passed"
exit $fail
