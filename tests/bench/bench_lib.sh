# Shared by the live benchmark scripts (sourced, POSIX sh): the scratch
# directory and child cleanup of tests/support/scratch.sh, a bounded busy loop
# on the other core, and the parsers of recording_jitter's key=value lines.
STOP_GRACE_S=0.2
. "$(dirname "$0")/../support/scratch.sh"

# load_cpu1 SECONDS: keep CPU 1 busy for at most SECONDS.
load_cpu1() {
  timeout "$1" taskset -c 1 sh -c 'while :; do :; done' &
  PIDS="$PIDS $!"
}

field() { echo "$1" | tr ' ' '\n' | sed -n "s/^$2=//p"; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "n/a" }'; }
