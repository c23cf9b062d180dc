#!/bin/bash
# The merge of a sweep run by deploy/slurm/sweep.sbatch (docs/cluster.md):
#
#   sbatch --dependency=afterok:JOBID deploy/slurm/merge.sbatch OUTROOT [OUT] [--no-plot]
#
# Runs `ffteleop sweep --merge OUT OUTROOT/shard-*` (OUT default
# OUTROOT/merged): results, figures and report as the single-machine sweep.
# It refuses, writing nothing, when a shard is missing, incomplete or of
# another experiment, and names it; after a failed task, resubmit that task
# (sbatch --array=T deploy/slurm/sweep.sbatch ...) and this job again.
# The figures need /usr/bin/python3 with matplotlib on the node.
# FFTELEOP_BIN: folder of ffteleop (default the repository's build/bin).
#SBATCH --job-name=ffteleop-merge
#SBATCH --output=ffteleop-merge-%j.out
set -eu

me=merge.sbatch
fail() {
  echo "$me: $*" >&2
  exit 2
}
[ $# -ge 1 ] || fail "usage: sbatch --dependency=afterok:JOBID $me OUTROOT [OUT] [--no-plot]"
outroot=$1
shift
out=$outroot/merged
if [ $# -ge 1 ] && [ "${1#--}" = "$1" ]; then
  out=$1
  shift
fi

# As deploy/slurm/sweep.sbatch: the script's path as Slurm recorded it, else
# the folder sbatch was called from.
default_bin() {
  local script
  script=$(scontrol show job "${SLURM_JOB_ID:-0}" 2>/dev/null | sed -n 's/^ *Command=\([^ ]*\).*/\1/p' | head -n 1)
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

set -- "$outroot"/shard-* "$@"
[ -d "$1" ] || fail "$outroot: no shard-* folders"
echo "$me: merging $outroot/shard-* -> $out ($ff)"
exec "$ff" sweep --merge "$out" "$@"
