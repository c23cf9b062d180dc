#!/bin/sh
# Real-time settings (docs/realtime.md): the real ffteleop-slave,
# ffteleop-netem and ffteleop-master, each started with --rt --cpu 0, are
# inspected while they run through /proc/PID/task/TID:
#   * exactly one thread of each process is at the --rt-priority asked for
#     (stat field 40, policy SCHED_FIFO = field 41 = 1), and it is the main
#     thread (the loop; the relay's forwarding thread);
#   * that thread alone is pinned: Cpus_allowed_list is "0";
#   * Fast DDS's threads are SCHED_FIFO at --rt-priority - 10 (the default
#     --rt-dds-priority) on every CPU: below the loop, above normal load;
#   * the program's own helper threads (ffteleop-rec, ffteleop-notice, ...)
#     are SCHED_OTHER with the CPUs the test itself has.
# Then a slave with --rt-dds-priority 0: the loop is its one SCHED_FIFO
# thread, every other thread SCHED_OTHER on all CPUs.
# Needs SCHED_FIFO (root or CAP_SYS_NICE) and two CPUs, else exit 77 (skip).
# Usage: rt_threads_test.sh BIN_DIR DOMAIN   (uses DOMAIN .. DOMAIN + 2)
set -u
BIN=$1
DOMAIN=${2:-206}
PRIO=61
. "$(dirname "$0")/../support/scratch.sh"
. "$(dirname "$0")/../support/check.sh"

chrt -f 1 true 2>/dev/null || {
  echo "SCHED_FIFO not permitted here: skipped"
  exit 77
}
[ "$(nproc)" -ge 2 ] || {
  echo "one CPU: a pin cannot be told from no pin: skipped"
  exit 77
}
ALL_CPUS=$(sed -n 's/^Cpus_allowed_list:[[:space:]]*//p' /proc/self/status)
[ "$ALL_CPUS" != 0 ] || {
  echo "this test itself is pinned to CPU 0: skipped"
  exit 77
}

RT="--rt --rt-priority $PRIO --cpu 0"
"$BIN/ffteleop-slave" $RT --duration 30 --domain $((DOMAIN + 1)) --record "$TMP/slave.rec" \
  >"$TMP/slave.log" 2>&1 &
slave=$!
PIDS="$PIDS $slave"
"$BIN/ffteleop-netem" $RT --duration 30 --master-domain "$DOMAIN" --slave-domain $((DOMAIN + 1)) \
  --stats-interval-s 0 >"$TMP/netem.log" 2>&1 &
netem=$!
PIDS="$PIDS $netem"
"$BIN/ffteleop-master" $RT --duration 30 --domain "$DOMAIN" --record "$TMP/master.rec" \
  >"$TMP/master.log" 2>&1 &
master=$!
PIDS="$PIDS $master"

# Once the master runs its loop (it starts it only when matched through
# netem), every process is in its loop: the master's recording grows.
i=0
while [ $i -lt 300 ]; do
  size=$(stat -c %s "$TMP/master.rec" 2>/dev/null || echo 0)
  [ "$size" -gt 20000 ] && break
  sleep 0.1
  i=$((i + 1))
done
check "the master's loop is running (its recording grows)" [ "$size" -gt 20000 ] ||
  cat "$TMP/master.log" "$TMP/netem.log" "$TMP/slave.log"
sleep 0.5 # a few hundred ticks in the loop

# threads PID: one line per thread: TID POLICY PRIORITY CPUS NAME
threads() {
  for t in /proc/"$1"/task/*; do
    tid=${t##*/}
    stat=$(cat "$t/stat" 2>/dev/null) || continue
    # The fields after the command name, which is in parentheses and may hold spaces.
    rest=${stat##*) }
    prio=$(echo "$rest" | awk '{ print $38 }')   # field 40: rt_priority
    policy=$(echo "$rest" | awk '{ print $39 }') # field 41: policy
    cpus=$(sed -n 's/^Cpus_allowed_list:[[:space:]]*//p' "$t/status")
    echo "$tid $policy $prio $cpus $(cat "$t/comm")"
  done
}

DDS_PRIO=$((PRIO - 10))
inspect() { # NAME PID COMM: the default --rt: loop at PRIO pinned, DDS at PRIO - 10
  name=$1
  pid=$2
  comm=$3
  threads "$pid" >"$TMP/$name.threads"
  echo "$name (pid $pid): tid policy rt_priority cpus name"
  sed 's/^/  /' "$TMP/$name.threads"
  count=$(wc -l <"$TMP/$name.threads")
  at_loop=$(awk -v prio="$PRIO" '$2 == 1 && $3 == prio' "$TMP/$name.threads" | wc -l)
  check "$name: several threads ($count)" [ "$count" -ge 3 ]
  check "$name: exactly one thread at the loop's priority $PRIO ($at_loop)" [ "$at_loop" -eq 1 ]
  check "$name: that thread is the loop (main) thread" \
    awk -v pid="$pid" -v prio="$PRIO" '$1 == pid && !($2 == 1 && $3 == prio) { bad = 1 }
      END { exit bad }' "$TMP/$name.threads"
  check "$name: the loop thread alone is pinned to CPU 0" \
    awk -v pid="$pid" -v all="$ALL_CPUS" '($1 == pid) != ($4 == "0") { bad = 1 }
      $1 != pid && $4 != all { bad = 1 } END { exit bad }' "$TMP/$name.threads"
  check "$name: Fast DDS's threads are SCHED_FIFO $DDS_PRIO, every other SCHED_OTHER" \
    awk -v pid="$pid" -v prio="$DDS_PRIO" -v comm="$comm" '$1 != pid {
        if ($5 == comm) { n++; if ($2 != 1 || $3 != prio) bad = 1 }
        else if ($2 != 0) bad = 1 } END { exit bad || n < 2 }' "$TMP/$name.threads"
}

inspect slave "$slave" ffteleop-slave
inspect netem "$netem" ffteleop-netem
inspect master "$master" ffteleop-master
check "slave: its recorder thread (ffteleop-rec) is among the others" \
  grep -q ' ffteleop-rec$' "$TMP/slave.threads"
check "master: its notice thread (ffteleop-notic) is among the others" \
  grep -q ' ffteleop-notic' "$TMP/master.threads"
for name in slave netem master; do
  check "$name: no warning about the real-time settings" \
    sh -c "! grep -q 'warning' '$TMP/$name.log'" || cat "$TMP/$name.log"
done

# ---------------------------------------------------- --rt-dds-priority 0
"$BIN/ffteleop-slave" $RT --rt-dds-priority 0 --duration 30 --domain $((DOMAIN + 2)) \
  --record "$TMP/slave2.rec" >"$TMP/slave2.log" 2>&1 &
slave2=$!
PIDS="$PIDS $slave2"
i=0
while [ $i -lt 100 ]; do
  size=$(stat -c %s "$TMP/slave2.rec" 2>/dev/null || echo 0)
  [ "$size" -gt 20000 ] && break
  sleep 0.1
  i=$((i + 1))
done
threads "$slave2" >"$TMP/slave2.threads"
echo "slave --rt-dds-priority 0 (pid $slave2): tid policy rt_priority cpus name"
sed 's/^/  /' "$TMP/slave2.threads"
check "dds priority 0: several threads ($(wc -l <"$TMP/slave2.threads"))" \
  [ "$(wc -l <"$TMP/slave2.threads")" -ge 3 ] || cat "$TMP/slave2.log"
check "dds priority 0: the loop thread alone is SCHED_FIFO $PRIO and pinned to CPU 0" \
  awk -v pid="$slave2" -v prio="$PRIO" '($1 == pid) != ($2 == 1 && $3 == prio && $4 == "0") { bad = 1 }
    END { exit bad }' "$TMP/slave2.threads"
check "dds priority 0: every other thread is SCHED_OTHER on all CPUs ($ALL_CPUS)" \
  awk -v pid="$slave2" -v all="$ALL_CPUS" '$1 != pid && ($2 != 0 || $4 != all) { bad = 1 }
    END { exit bad }' "$TMP/slave2.threads"
check "dds priority 0: the recorder and the notice thread are among them" \
  awk '$5 ~ /^ffteleop-(rec|notic)/ { n++ } END { exit n != 2 }' "$TMP/slave2.threads"
"$BIN/ffteleop-slave" --rt --rt-priority 50 --rt-dds-priority 50 --duration 1 \
  --record "$TMP/slave3.rec" >"$TMP/slave3.log" 2>&1
rc=$?
check "dds priority not below --rt-priority: refused (exit $rc)" [ "$rc" -eq 2 ]

[ $fail -eq 0 ] && echo "all real-time thread checks passed"
exit $fail
