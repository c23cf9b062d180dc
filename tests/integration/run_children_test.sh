#!/bin/sh
# The children of `ffteleop run` (slave, netem, master) never outlive it:
# 1. kill -9 of `ffteleop run`: every child exits within 5 s, cleanly (its
#    log ends with its summary line), by the parent-death signal;
# 2. a Ctrl-C, as a terminal sends it (SIGINT to the foreground process
#    group): `ffteleop run` stops every child and exits within 10 s.
# The children run in a process group of their own, not in `ffteleop run`'s.
# Every process the test starts is killed by PID at the end, even on failure.
# Usage: run_children_test.sh FFTELEOP DOMAIN
set -u
FF=$1
DOMAIN=${2:-224}
TMP=$(mktemp -d)
PIDS=""
cleanup() {
  for pid in $PIDS; do kill -KILL "$pid" 2>/dev/null; done
  rm -rf "$TMP"
}
trap cleanup EXIT INT TERM
. "$(dirname "$0")/../support/check.sh"

# stat_field PID N: field N of /proc/PID/stat (3: state, 4: parent, 5: process group).
stat_field() {
  field=$2
  s=$(cat "/proc/$1/stat" 2>/dev/null) || return 1
  rest=${s##*) } # the command name, field 2, may hold spaces
  # shellcheck disable=SC2086
  set -- $rest
  shift $((field - 3))
  echo "$1"
}
children_of() {
  for d in /proc/[0-9]*; do
    pid=${d#/proc/}
    [ "$(stat_field "$pid" 4 2>/dev/null)" = "$1" ] && echo "$pid"
  done
}
# Running: in /proc and not a zombie (a reparented zombie may wait for a reaper).
running() { state=$(stat_field "$1" 3) && [ "$state" != Z ]; }
none_running() {
  for pid in "$@"; do running "$pid" && return 1; done
  return 0
}
# wait_for SECONDS COMMAND...: polls COMMAND every 0.1 s.
wait_for() {
  n=$(($1 * 10))
  shift
  while [ "$n" -gt 0 ]; do
    "$@" && return 0
    sleep 0.1
    n=$((n - 1))
  done
  return 1
}
three_children() { [ "$(children_of "$RUN" | wc -l)" -eq 3 ]; }

# start NAME: `ffteleop run` leading its own session and process group, as a
# terminal's foreground job; sets RUN and KIDS once master, netem and slave run.
start() {
  setsid "$FF" run --controller direct --domain "$DOMAIN" --out "$TMP/$1" --no-plot \
    --set simulation.duration_s=30 >"$TMP/$1.out" 2>&1 &
  RUN=$!
  PIDS="$PIDS $RUN"
  if ! wait_for 30 three_children; then
    echo "FAIL $1: ffteleop run did not start its three children"
    cat "$TMP/$1.out"
    exit 1
  fi
  KIDS=$(children_of "$RUN" | tr '\n' ' ')
  PIDS="$PIDS $KIDS"
  # Running for a while: the master is matched and commanding.
  sleep 3
}
# clean_exits DIR: master and slave printed their summary, netem its
# statistics file (each does so only when it stops on a signal or at its end).
clean_exits() {
  grep -q "ffteleop-slave: commands: accepted" "$1/slave.log" &&
    grep -q "ffteleop-master: states: accepted" "$1/master.log" &&
    [ -s "$1/netem.json" ]
}

# ---------------------------------------------------------------- kill -9
start kill
group_of_run=$(stat_field "$RUN" 5)
own_group() {
  g=""
  for pid in $KIDS; do
    k=$(stat_field "$pid" 5) || return 1
    [ "$k" != "$group_of_run" ] || return 1
    [ -z "$g" ] || [ "$k" = "$g" ] || return 1
    g=$k
  done
}
check "the children share a process group that is not ffteleop run's" own_group
kill -KILL "$RUN"
check "kill -9: every child exits within 5 s" wait_for 5 none_running $KIDS ||
  for pid in $KIDS; do running "$pid" && tr '\0' ' ' <"/proc/$pid/cmdline" && echo; done
check "kill -9: the children stopped cleanly" clean_exits "$TMP/kill/live/direct" ||
  tail -n 3 "$TMP/kill/live/direct/"*.log

# ---------------------------------------------------------------- Ctrl-C
start int
kill -s INT -- "-$RUN"
check "Ctrl-C: ffteleop run exits within 10 s" wait_for 10 none_running "$RUN"
wait "$RUN"
rc=$?
check "Ctrl-C: ffteleop run says it was interrupted" grep -q "interrupted" "$TMP/int.out" ||
  cat "$TMP/int.out"
check "Ctrl-C: a non-zero exit status ($rc)" [ "$rc" -ne 0 ]
check "Ctrl-C: no child left" none_running $KIDS
check "Ctrl-C: the children stopped cleanly" clean_exits "$TMP/int/live/direct" ||
  tail -n 3 "$TMP/int/live/direct/"*.log

[ $fail -eq 0 ] && echo "all run children checks passed"
exit $fail
