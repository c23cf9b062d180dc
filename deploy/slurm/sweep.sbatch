#!/bin/bash
# An experiment's sweep as a Slurm array job, one shard per task (docs/cluster.md):
#
#   sbatch --array=0-$((N-1)) [-c CPUS] deploy/slurm/sweep.sbatch FILE OUTROOT [sweep options...]
#   sbatch --dependency=afterok:JOBID deploy/slurm/merge.sbatch OUTROOT [OUT]
#
# Task T runs `ffteleop sweep FILE --shard K/N --out OUTROOT/shard-K` with
# K = T + 1 and N the array's size: the points whose index i has
# i % N == K - 1. Offline on the task's CPUs (--jobs $SLURM_CPUS_PER_TASK,
# 1 without -c); with --live on DDS domains of its own
# (--domain FFTELEOP_DOMAIN_BASE + 2T, the slave side one more). A failed
# task is resubmitted alone (`sbatch --array=T ...`, same arguments): it
# resumes its folder, and takes N from the shards already in OUTROOT.
#
# Environment:
#   FFTELEOP_BIN          folder of ffteleop (and, --live, ffteleop-master,
#                         -netem, -slave); default the repository's build/bin
#   FFTELEOP_SHARDS       N, when the array is not the whole set of shards
#                         (default: the array's size, or for a resubmitted task
#                         the N of the shards in OUTROOT)
#   FFTELEOP_DOMAIN_BASE  --live: the first task's DDS domain (default 0)
#   FFTELEOP_FAIL_SHARDS  tests only: comma-separated K that fail at once
#                         (tests/integration/slurm_test.sh)
#SBATCH --job-name=ffteleop-sweep
#SBATCH --output=ffteleop-sweep-%A_%a.out
set -eu

me=sweep.sbatch
fail() {
  echo "$me: $*" >&2
  exit 2
}
[ $# -ge 2 ] || fail "usage: sbatch --array=0-(N-1) $me FILE OUTROOT [sweep options...]"
file=$1 outroot=$2
shift 2
[ -n "${SLURM_ARRAY_TASK_ID:-}" ] || fail "not an array task: submit with sbatch --array=0-(N-1)"
task=$SLURM_ARRAY_TASK_ID
count=${SLURM_ARRAY_TASK_COUNT:-1}

# The repository's build/bin: the script's own path as Slurm recorded it (sbatch
# runs a copy), else the folder sbatch was called from.
default_bin() {
  local script
  script=$(scontrol show job "$SLURM_JOB_ID" 2>/dev/null | sed -n 's/^ *Command=\([^ ]*\).*/\1/p' | head -n 1)
  if [ -n "$script" ]; then
    case $script in /*) ;; *) script=${SLURM_SUBMIT_DIR:-.}/$script ;; esac
    local repo
    repo=$(cd "$(dirname "$script")/../.." 2>/dev/null && pwd) || repo=
    if [ -n "$repo" ] && [ -x "$repo/build/bin/ffteleop" ]; then
      echo "$repo/build/bin"
      return
    fi
  fi
  echo "${SLURM_SUBMIT_DIR:-.}/build/bin"
}
bin=${FFTELEOP_BIN:-$(default_bin)}
ff=$bin/ffteleop
[ -x "$ff" ] || fail "$ff: no such program (set FFTELEOP_BIN to the folder of ffteleop)"

# N: the N of the shards already in OUTROOT, if any (ffteleop writes
# shard.json one member a line), must agree with the array unless the array
# is a part of the set (a resubmitted task).
known=$(sed -n 's/^  "shards": \([0-9]*\),$/\1/p' "$outroot"/shard-*/shard.json 2>/dev/null | sort -u)
[ "$(printf '%s\n' "$known" | grep -c .)" -le 1 ] ||
  fail "$outroot holds shards of several N ($(echo "$known" | tr "\n" " ")): set FFTELEOP_SHARDS"
whole=0
[ "${SLURM_ARRAY_TASK_MIN:-0}" -eq 0 ] && [ "${SLURM_ARRAY_TASK_MAX:-0}" -eq $((count - 1)) ] &&
  [ "$count" -gt 1 ] && whole=1
if [ -n "${FFTELEOP_SHARDS:-}" ]; then
  n=$FFTELEOP_SHARDS
elif [ -z "$known" ] || [ "$known" -eq "$count" ]; then
  n=$count
elif [ "$whole" -eq 0 ]; then
  n=$known # a resubmitted part of the array
else
  fail "$outroot holds shards of N = $known, but this array has $count tasks: set FFTELEOP_SHARDS=$known to rerun some of those, or use another OUTROOT for a new split"
fi
k=$((task + 1))
[ "$k" -le "$n" ] || fail "task $task is shard $k, but N = $n"

live=0 jobs_given=0
for a in "$@"; do
  case $a in
    --live) live=1 ;;
    --jobs | --jobs=* | -j | -j*) jobs_given=1 ;;
    --out | --out=* | --shard | --shard=* | --domain | --domain=* | --merge | --merge=*)
      fail "$a: set by $me (OUTROOT/shard-K, --shard K/N, --domain from FFTELEOP_DOMAIN_BASE)" ;;
  esac
done
extra=()
if [ "$live" -eq 1 ]; then
  domain=$((${FFTELEOP_DOMAIN_BASE:-0} + 2 * task))
  # DDS domain ids go to 232; the slave side is DOMAIN + 1.
  [ "$domain" -le 231 ] || fail "--live: task $task would take DDS domains $domain and $((domain + 1)) (at most 232): fewer live tasks or a lower FFTELEOP_DOMAIN_BASE"
  extra+=(--domain "$domain")
elif [ "$jobs_given" -eq 0 ]; then
  extra+=(--jobs "${SLURM_CPUS_PER_TASK:-1}")
fi

case ",${FFTELEOP_FAIL_SHARDS:-}," in
  *",$k,"*)
    echo "$me: shard $k/$n: failing on purpose (FFTELEOP_FAIL_SHARDS)" >&2
    exit 1
    ;;
esac

echo "$me: job ${SLURM_ARRAY_JOB_ID:-?} task $task on $(hostname): shard $k/$n of $file -> $outroot/shard-$k ($ff)"
mkdir -p "$outroot"
exec "$ff" sweep "$file" --shard "$k/$n" --out "$outroot/shard-$k" "${extra[@]}" "$@"
