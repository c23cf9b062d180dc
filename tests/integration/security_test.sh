#!/bin/sh
# DDS Security (issue #6), on loopback:
#  0. make-pki.sh refuses unsafe or reserved extra names and bad domains (exit
#     2, nothing written) and grants each role only its own domain: netem
#     subscribes commands and publishes states on the master side, the reverse
#     on the slave side;
#  1. `ffteleop run --secure` of a short scenario through netem passes and its
#     metrics match `ffteleop sim` on the same delays; meanwhile the view
#     identity on the master-side domain reads commands, states and netem's
#     statistics, and may not create a command writer;
#  2. with a secure slave running, an unauthenticated participant (no
#     security) and an authenticated one without permissions (an extra
#     identity of the same CA) each try for 3 s to command the slave and read
#     its state: the slave's recording shows no command received and they get
#     no state sample; the master's identity, same program, gets both (the
#     check can fail);
#  3. the master's identity on the slave-side domain of a PKI with netem (a
#     master bypassing netem) gets no state and puts no command into the
#     slave; netem's identity there does both.
set -u
BIN=$1
PEER=$2
DOMAIN=${3:-70}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
command -v openssl >/dev/null || { echo "skip: openssl is not installed"; exit 77; }
. "$(dirname "$0")/../support/scratch.sh"
. "$(dirname "$0")/../support/check.sh"

PKI="$ROOT/deploy/security/make-pki.sh"

# 0. make-pki.sh's arguments and grants.
refused() { # refused ARGS...: exit 2, a message naming the problem, nothing written
  rm -rf "$TMP/bad"
  "$PKI" "$@" >"$TMP/bad.out" 2>"$TMP/bad.err"
  [ $? -eq 2 ] && [ -s "$TMP/bad.err" ] && [ ! -e "$TMP/bad" ] || { cat "$TMP/bad.err"; return 1; }
}
for name in ca master Slave Device NETEM View governance permissions-master 'a b' .hidden '_x' 'x<y>' \
  'x&y' "x'y" 'x"y' 'x/y' ../x 'CN=x,O=y' "$(printf 'line\nbreak')" '' \
  "$(printf 'n%.0s' $(seq 65))"; do
  check "make-pki.sh refuses the extra name '$name'" refused "$TMP/bad" -- "$name"
done
check "make-pki.sh refuses an extra name given twice" refused "$TMP/bad" twice TWICE
check "make-pki.sh names the refused name" grep -q "'TWICE'" "$TMP/bad.err"
check "make-pki.sh refuses domain 233" refused --master-domain 233 "$TMP/bad"
check "make-pki.sh refuses a domain that is no number" refused --slave-domain 1x "$TMP/bad"
check "make-pki.sh refuses netem with one domain for both sides" \
  refused --master-domain 5 --slave-domain 5 "$TMP/bad"
check "make-pki.sh refuses --no-netem with two domains" \
  refused --no-netem --master-domain 5 --slave-domain 6 "$TMP/bad"
"$PKI" "$TMP/pki0" "$(printf 'n%.0s' $(seq 64))" 'Lab-peer_2.x' >/dev/null 2>"$TMP/pki0.err"
check "make-pki.sh takes 64-character and dotted extra names" [ $? -eq 0 ] || cat "$TMP/pki0.err"
"$PKI" --no-netem --master-domain 9 "$TMP/pki9" >/dev/null 2>"$TMP/pki9.err"
check "make-pki.sh --no-netem exits 0" [ $? -eq 0 ] || cat "$TMP/pki9.err"
check "make-pki.sh --no-netem issues no netem identity" \
  sh -c "[ ! -e '$TMP/pki9/netem.key' ] && [ ! -e '$TMP/pki9/permissions-netem.p7s' ]"
# grants DIR ROLE -> "domain:pub=..;sub=.." per allow rule, from the signed file.
grants() {
  openssl smime -verify -text -in "$1/permissions-$2.p7s" -CAfile "$1/ca.crt" 2>/dev/null |
    /usr/bin/python3 -c '
import sys, xml.etree.ElementTree as ET
for r in ET.fromstring(sys.stdin.read()).iter("allow_rule"):
    ids = ",".join(i.text for i in r.iter("id"))
    pub = ",".join(t.text for p in r.iter("publish") for t in p.iter("topic"))
    sub = ",".join(t.text for s in r.iter("subscribe") for t in s.iter("topic"))
    print(f"{ids}:pub={pub};sub={sub}", end=" ")'
}
check "make-pki.sh --no-netem: master and slave on the one domain" \
  [ "$(grants "$TMP/pki9" master)$(grants "$TMP/pki9" slave)" = \
  "9:pub=ffteleop/command;sub=ffteleop/state,ffteleop/operator_force 9:pub=ffteleop/state;sub=ffteleop/command " ]
check "make-pki.sh --no-netem: view reads on the one domain" \
  [ "$(grants "$TMP/pki9" view)" = "9:pub=;sub=ffteleop/command,ffteleop/state,ffteleop/netem_stats " ]

D1=$((DOMAIN + 1))
"$PKI" --master-domain "$DOMAIN" --slave-domain "$D1" "$TMP/pki" intruder >/dev/null \
  2>"$TMP/pki.err" || { cat "$TMP/pki.err"; exit 1; }
C=ffteleop/command
S=ffteleop/state
F=ffteleop/operator_force
N=ffteleop/netem_stats
check "netem: commands in, states and its statistics out on the master side, the reverse on the slave side" \
  [ "$(grants "$TMP/pki" netem)" = "$DOMAIN:pub=$S,$N;sub=$C $D1:pub=$C;sub=$S " ]
check "view: subscribes commands, states and netem's statistics on both domains, publishes nothing" \
  [ "$(grants "$TMP/pki" view)" = "$DOMAIN,$D1:pub=;sub=$C,$S,$N " ]
check "master: its own topics on the master-side domain only" \
  [ "$(grants "$TMP/pki" master)" = "$DOMAIN:pub=$C;sub=$S,$F " ]
check "device: publishes the operator's force on the master-side domain, nothing else" \
  [ "$(grants "$TMP/pki" device)" = "$DOMAIN:pub=$F;sub= " ]
check "slave: its own topics on the slave-side domain only" \
  [ "$(grants "$TMP/pki" slave)" = "$D1:pub=$S;sub=$C " ]
check "an extra name: both domains, neither topic" \
  [ "$(grants "$TMP/pki" intruder)" = "$DOMAIN,$D1:pub=ffteleop/unused;sub= " ]

# 1. A secure live run through netem, watched by the view identity.
"$PEER" --domain "$DOMAIN" --seconds 12 --secure "$TMP/pki" --identity view --view 1 \
  >"$TMP/view.out" 2>"$TMP/view.err" &
view_peer=$!
PIDS="$PIDS $view_peer"
"$BIN/ffteleop" run --controller tuning --secure "$TMP/pki" --domain "$DOMAIN" \
  --set simulation.duration_s=12 --out "$TMP/run" --no-plot >"$TMP/run.out" 2>&1
rc=$?
wait "$view_peer"
check "secure ffteleop run through netem exits 0" [ "$rc" -eq 0 ] || tail -5 "$TMP/run.out"
"$BIN/ffteleop" report --json --no-plot --no-html "$TMP/run/live/tuning/slave.rec" \
  "$TMP/run/live/tuning/master.rec" >"$TMP/live.json" 2>/dev/null
"$BIN/ffteleop" sim --controller tuning --json --set simulation.duration_s=12 >"$TMP/sim.json"
close() {
  /usr/bin/python3 - "$TMP/live.json" "$TMP/sim.json" <<'EOF'
import json, sys
live, sim = (json.loads(open(p).readline()) for p in sys.argv[1:3])
ok = True
for k in ("rise_time_s", "puncture_overshoot_mps"):
    if live[k] is None or sim[k] is None or abs(live[k] - sim[k]) > 0.1 * abs(sim[k]):
        print(f"  {k}: live {live[k]} offline {sim[k]}"); ok = False
sys.exit(0 if ok else 1)
EOF
}
check "secure run: rise time and overshoot within 10 % of ffteleop sim" close
vfield() { sed -n "s/.* $1=\([0-9a-z]*\).*/\1/p" "$TMP/view.out"; }
check "the view identity: its command writer was refused, its readers were not" \
  grep -q 'writer=refused reader=ok .* command_reader=ok .* stats_reader=ok' "$TMP/view.out"
check "the view identity: it reads states" [ "$(vfield states_received)" -gt 100 ]
check "the view identity: it reads commands" [ "$(vfield commands_received)" -gt 100 ]
check "the view identity: it reads netem's statistics" [ "$(vfield netem_stats_received)" -ge 2 ]
echo "  view: $(tail -1 "$TMP/view.out")"

# 2. Who may command the slave and read its state.
# Master and slave on one domain: a PKI without netem.
D2=$((DOMAIN + 2))
"$PKI" --no-netem --master-domain "$D2" "$TMP/pki2" intruder >/dev/null 2>"$TMP/pki2.err" ||
  { cat "$TMP/pki2.err"; exit 1; }
probe() { # probe LABEL DOMAIN PKI PEER_ARGS... -> TMP/LABEL.{out,rec}
  label=$1 domain=$2 pki=$3
  shift 3
  "$BIN/ffteleop-slave" --controller tuning --domain "$domain" --secure "$pki" \
    --record "$TMP/$label.rec" >"$TMP/$label-slave.log" 2>&1 &
  slave=$!
  PIDS="$PIDS $slave"
  sleep 1
  "$PEER" --domain "$domain" --seconds 3 "$@" >"$TMP/$label.out" 2>"$TMP/$label.err"
  kill -TERM "$slave"
  wait "$slave" 2>/dev/null
  "$BIN/ffteleop" report --no-plot --no-html "$TMP/$label.rec" --out "$TMP/$label-report" \
    >"$TMP/$label.report" 2>&1
}
field() { sed -n "s/.*$2=\([0-9a-z]*\).*/\1/p" "$TMP/$1.out"; }
slave_received() { sed -n 's/.*records ([^)]*), \([0-9]*\) received.*/\1/p' "$TMP/$1.report"; }

probe unauthenticated "$D2" "$TMP/pki2"
check "unauthenticated: no state sample reached it" [ "$(field unauthenticated states_received)" = 0 ]
check "unauthenticated: the slave received no command" [ "$(slave_received unauthenticated)" = 0 ]

probe unauthorised "$D2" "$TMP/pki2" --secure "$TMP/pki2" --identity intruder
check "authenticated without permission: no state sample" [ "$(field unauthorised states_received)" = 0 ]
check "authenticated without permission: the slave received no command" \
  [ "$(slave_received unauthorised)" = 0 ]
check "authenticated without permission: its writer and reader were refused" \
  sh -c "grep -q 'writer=refused reader=refused' '$TMP/unauthorised.out'"

probe authorised "$D2" "$TMP/pki2" --secure "$TMP/pki2" --identity master
check "the master's identity: it reads states" [ "$(field authorised states_received)" -gt 100 ]
check "the master's identity: the slave received its commands" \
  [ "$(slave_received authorised)" -gt 100 ]

# 3. The slave-side domain of the PKI with netem: only netem may command there.
# (Fast DDS 2.9 lets the bypassing master create its endpoints; the slave
# refuses it.)
probe bypass "$D1" "$TMP/pki" --secure "$TMP/pki" --identity master
check "the master's identity on the slave-side domain: no state sample" \
  [ "$(field bypass states_received)" = 0 ]
check "the master's identity on the slave-side domain: the slave received no command" \
  [ "$(slave_received bypass)" = 0 ]
probe relay "$D1" "$TMP/pki" --secure "$TMP/pki" --identity netem
check "netem's identity on the slave-side domain: it reads states" \
  [ "$(field relay states_received)" -gt 100 ]
check "netem's identity on the slave-side domain: the slave received its commands" \
  [ "$(slave_received relay)" -gt 100 ]

for f in unauthenticated unauthorised authorised bypass relay; do echo "  $f: $(tail -1 "$TMP/$f.out"); slave received $(slave_received $f)"; done
[ $fail -eq 0 ] && echo "all security checks passed"
exit $fail
