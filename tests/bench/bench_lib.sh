# Shared by the live benchmark scripts (sourced, POSIX sh): a scratch
# directory, children tracked in PIDS and stopped on exit (TERM, so that
# `timeout` passes it on to the load it runs, then KILL), a bounded busy loop
# on the other core, and the parsers of recording_jitter's key=value lines.
TMP=$(mktemp -d)
PIDS=""
cleanup() {
  for p in $PIDS; do kill -TERM "$p" 2>/dev/null; done
  sleep 0.2
  for p in $PIDS; do kill -KILL "$p" 2>/dev/null; done
  rm -rf "$TMP"
}
trap cleanup EXIT INT TERM

# load_cpu1 SECONDS: keep CPU 1 busy for at most SECONDS.
load_cpu1() {
  timeout "$1" taskset -c 1 sh -c 'while :; do :; done' &
  PIDS="$PIDS $!"
}

field() { echo "$1" | tr ' ' '\n' | sed -n "s/^$2=//p"; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "n/a" }'; }
