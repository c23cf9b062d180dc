#!/bin/sh
# Two hosts on one machine (issue #6): network namespaces joined by a veth
# pair, the master and ffteleop-netem on "host A", the slave on "host B", for
# each discovery mode (multicast, unicast peers, a Fast DDS discovery server
# on host A). Each mode runs a short scenario through netem ('delay 100ms'
# each way) and checks the slave's metrics against `ffteleop sim` with the same
# delays, and that the slave received the master's commands (which can only
# cross the veth). Addresses exist only inside the namespaces; every namespace
# and process is removed on exit, failure included.
# Needs root and `ip netns`; exits 77 (skipped) otherwise.
# Usage: two_host_test.sh BIN_DIR [MODE...]   (modes: multicast unicast server)
set -u
BIN=$1
shift
MODES=${*:-multicast unicast server}
if [ "$(id -u)" -ne 0 ]; then echo "skip: needs root for ip netns"; exit 77; fi
TAG="fft$$"
if ! ip netns add "$TAG-probe" 2>/dev/null; then echo "skip: ip netns is not available"; exit 77; fi
ip netns del "$TAG-probe"
TMP=$(mktemp -d)
A="$TAG-a"
B="$TAG-b"
cleanup() {
  for ns in "$A" "$B"; do
    for pid in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$pid" 2>/dev/null; done
    ip netns del "$ns" 2>/dev/null
  done
  if [ "$fail" -ne 0 ] || [ -n "${KEEP_TMP:-}" ]; then echo "logs kept in $TMP"; else rm -rf "$TMP"; fi
}
. "$(dirname "$0")/../support/check.sh"
trap cleanup EXIT INT TERM

# 10.231.<pid % 250>.0/24: a private subnet that exists only on the veth.
NET="10.231.$(($$ % 250))"
ADDR_A="$NET.1"
ADDR_B="$NET.2"
ip netns add "$A" && ip netns add "$B" || { echo "FAIL cannot create namespaces"; exit 1; }
ip link add "$TAG-va" type veth peer name "$TAG-vb" || { echo "FAIL cannot create veth"; exit 1; }
ip link set "$TAG-va" netns "$A"
ip link set "$TAG-vb" netns "$B"
for side in "$A $TAG-va $ADDR_A" "$B $TAG-vb $ADDR_B"; do
  set -- $side
  ip -n "$1" link set lo up
  ip -n "$1" addr add "$3/24" dev "$2"
  ip -n "$1" link set "$2" up
  ip -n "$1" route add 224.0.0.0/4 dev "$2"  # SPDP multicast goes over the veth
done

cat >"$TMP/scenario.pbtxt" <<'EOF'
simulation { duration_s: 12 }
EOF
"$BIN/ffteleop" sim --controller tuning --json --config "$TMP/scenario.pbtxt" >"$TMP/sim.json"

for mode in $MODES; do
  dir="$TMP/$mode"
  mkdir -p "$dir"
  case $mode in
    multicast)
      net_a="--discovery multicast --interface $ADDR_A"
      net_b="--discovery multicast --interface $ADDR_B" ;;
    unicast)
      # The master's and netem's peer is host A itself; netem also needs B.
      net_a="--interface $ADDR_A --peer $ADDR_A --peer $ADDR_B"
      net_b="--interface $ADDR_B --peer $ADDR_A" ;;
    server)
      ip netns exec "$A" fast-discovery-server -i 0 -l "$ADDR_A" -p 11811 >"$dir/server.log" 2>&1 &
      net_a="--interface $ADDR_A --discovery-server $ADDR_A:11811"
      net_b="--interface $ADDR_B --discovery-server $ADDR_A:11811" ;;
    *) echo "FAIL unknown mode $mode"; fail=1; continue ;;
  esac
  # shellcheck disable=SC2086
  ip netns exec "$B" "$BIN/ffteleop-slave" --controller tuning --domain 1 $net_b \
    --config "$TMP/scenario.pbtxt" --record "$dir/slave.rec" >"$dir/slave.log" 2>&1 &
  # shellcheck disable=SC2086
  ip netns exec "$A" "$BIN/ffteleop-netem" --master-domain 0 --slave-domain 1 $net_a \
    --forward 'delay 100ms' --backward 'delay 100ms' --stats-interval-s 0 \
    --wait-for-slave-ms 30000 >"$dir/netem.log" 2>&1 &
  # shellcheck disable=SC2086
  timeout 90 ip netns exec "$A" "$BIN/ffteleop-master" --domain 0 $net_a \
    --config "$TMP/scenario.pbtxt" --record "$dir/master.rec" --wait-for-slave-ms 30000 \
    >"$dir/master.log" 2>&1
  rc=$?
  for ns in "$A" "$B"; do
    for pid in $(ip netns pids "$ns"); do kill -TERM "$pid" 2>/dev/null; done
  done
  sleep 1
  for ns in "$A" "$B"; do
    for pid in $(ip netns pids "$ns"); do kill -KILL "$pid" 2>/dev/null; done
  done
  check "$mode: the master ran the scenario" [ "$rc" -eq 0 ] || tail -3 "$dir/master.log"
  "$BIN/ffteleop" report --no-plot --no-html "$dir/slave.rec" "$dir/master.rec" --out "$dir/r" \
    >"$dir/report.txt" 2>&1
  "$BIN/ffteleop" report --json --no-plot --no-html "$dir/slave.rec" "$dir/master.rec" \
    --out "$dir/r" >"$dir/live.json" 2>/dev/null
  received=$(sed -n 's/.*slave .*records ([^)]*), \([0-9]*\) received.*/\1/p' "$dir/report.txt")
  check "$mode: the slave on host B received the master's commands (${received:-0})" \
    [ "${received:-0}" -gt 5000 ]
  # Through netem only (no sample bypasses it, e.g. via the discovery server):
  # the one-way delay the slave measured is netem's 100 ms.
  p50=$(sed -n 's/.*forward delay .*p50 \([0-9.]*\) .*/\1/p' "$dir/report.txt")
  check "$mode: forward delay p50 ${p50:-?} ms, within 1 ms of netem's 100 ms" \
    awk -v p="${p50:-0}" 'BEGIN { exit !(p > 99 && p < 101) }'
  close() {
    /usr/bin/python3 - "$dir/live.json" "$TMP/sim.json" <<'EOF'
import json, sys
try:
    live, sim = (json.loads(open(p).readline()) for p in sys.argv[1:3])
except (ValueError, OSError) as e:
    print(f"  no metrics: {e}"); sys.exit(1)
ok = True
for k in ("rise_time_s", "puncture_overshoot_mps"):
    if live.get(k) is None or sim[k] is None or abs(live[k] - sim[k]) > 0.1 * abs(sim[k]):
        print(f"  {k}: live {live.get(k)} offline {sim[k]}"); ok = False
sys.exit(0 if ok else 1)
EOF
  }
  check "$mode: rise time and overshoot within 10 % of ffteleop sim" close
done

[ $fail -eq 0 ] && echo "all two-host checks passed"
exit $fail
