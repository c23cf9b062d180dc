# Sourced by the shell tests and benchmarks (POSIX sh): a scratch directory
# in TMP and the children whose PIDs are added to PIDS, stopped on exit even
# when the script fails (TERM first, so that `timeout` passes it on to what
# it runs, then KILL after STOP_GRACE_S, default 0.5 s).
TMP=$(mktemp -d)
PIDS=""
cleanup() {
  for p in $PIDS; do kill -TERM "$p" 2>/dev/null; done
  sleep "${STOP_GRACE_S:-0.5}"
  for p in $PIDS; do kill -KILL "$p" 2>/dev/null; done
  rm -rf "$TMP"
}
trap cleanup EXIT INT TERM
