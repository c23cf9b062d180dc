#!/bin/sh
# ffteleop-master --operator: bad choices and bad profiles exit 2 before any
# DDS or recording, with one line naming the place and what is allowed
# (docs/operator-sources.md). No DDS traffic: every case fails in parsing.
# Then ffteleop sim --operator profile:FILE offline: the trace's Fh is the
# profile's spline, and the live-only or bad choices are refused.
# Usage: operator_cli_test.sh PATH/TO/ffteleop-master PATH/TO/ffteleop
set -u
MASTER=$1
FF=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
. "$(dirname "$0")/../support/check.sh"

expect_error() {  # expect_error NAME EXPECTED-SUBSTRING ARGS...
  name=$1 want=$2
  shift 2
  (cd "$TMP" && "$MASTER" "$@" >"$TMP/out" 2>"$TMP/err")
  rc=$?
  check "$name exits 2" [ "$rc" -eq 2 ] || cat "$TMP/err"
  check "$name says why" grep -qF -- "$want" "$TMP/err" || cat "$TMP/err"
  check "$name writes no recording" [ ! -e "$TMP/master.rec" ]
}

"$MASTER" --help >"$TMP/help"
check "help describes --operator" grep -q -- "--operator arg (=model)" "$TMP/help"
check "help names the three sources" sh -c "grep -q 'model:' '$TMP/help' && grep -q 'profile:FILE:' '$TMP/help' && grep -q 'device:' '$TMP/help'"

expect_error "unknown source" "--operator 'joystick': unknown (allowed: model, profile:FILE, device)" \
  --operator joystick
expect_error "profile without file" "--operator profile:FILE: the FILE is missing" --operator profile:
expect_error "missing file" "$TMP/nope.csv: cannot open the force profile" --operator "profile:$TMP/nope.csv"
printf 't_s,force_n\n0,0\n0.5,nan\n' >"$TMP/nan.csv"
expect_error "non-finite value" "$TMP/nan.csv:3:5: column force_n = 'nan': not finite" \
  --operator "profile:$TMP/nan.csv"
printf '# c\nt_s,force_n\n0,0\n0,0.001\n' >"$TMP/order.csv"
expect_error "t not increasing" "$TMP/order.csv:4:1: column t_s = '0': not after line 3's t_s" \
  --operator "profile:$TMP/order.csv"
: >"$TMP/empty.csv"
expect_error "empty profile" "$TMP/empty.csv:1:1: empty force profile" --operator "profile:$TMP/empty.csv"
printf 't_s,force_n\n0,0\n1,2\n' >"$TMP/strong.csv"
expect_error "beyond the safety limits" \
  "the profile's peak |Fh| (N) 2 exceeds safety.max_abs_operator_force_n = 1" \
  --operator "profile:$TMP/strong.csv"

printf 't_s,force_n\n0,0\n1,0.002\n5,0.002\n' >"$TMP/corner.csv"
(cd "$TMP" && "$MASTER" --operator "profile:$TMP/corner.csv" --wait-for-slave-ms 1 --domain 231 \
  >/dev/null 2>"$TMP/err")
check "overshooting profile warned" grep -qF "the spline overshoots the samples: peak |Fh| 0.00342" "$TMP/err" ||
  cat "$TMP/err"
rm -f "$TMP/master.rec"

# Offline: a smoothstep 0 -> 2 mN from 0.2 s to 1.2 s, sampled every 50 ms;
# the clamped spline is exact on it. The trace's fh_n is the command the
# slave applied, 0.1 s (link.forward_delay_s) after the master made it:
# 1 mN at 0.8 s (the profile's middle, 0.7 s). --idealized: no start-up ramp.
awk 'BEGIN { print "t_s,force_n"; for (i = 0; i <= 20; i++) { u = i / 20;
  printf "%.17g,%.17g\n", 0.2 + u, 0.002 * (3 * u * u - 2 * u * u * u) } }' >"$TMP/smooth.csv"
"$FF" sim --controller tuning --operator "profile:$TMP/smooth.csv" --set simulation.duration_s=2 \
  --idealized --trace "$TMP/t.csv" >/dev/null 2>"$TMP/err"
check "sim with a profile exits 0" [ $? -eq 0 ] || cat "$TMP/err"
check "sim trace Fh is the profile" awk -F, '
  NR == 1 { for (i = 1; i <= NF; i++) if ($i == "fh_n") c = i; next }
  $1 + 0 == 0.1 { a = $c } $1 + 0 == 0.8 { b = $c } $1 + 0 == 1.9 { e = $c }
  END { d = b - 0.001; if (d < 0) d = -d; exit !(c > 0 && a == 0 && d < 1e-12 && e == 0.002) }' "$TMP/t.csv"
"$FF" sim --controller tuning --json --set simulation.duration_s=2 >"$TMP/model.json"
"$FF" sim --controller tuning --json --set simulation.duration_s=2 --operator model >"$TMP/model2.json"
check "sim --operator model is the default" cmp -s "$TMP/model.json" "$TMP/model2.json"
"$FF" sim --operator device >/dev/null 2>"$TMP/err"
check "sim --operator device refused" [ $? -eq 2 ]
check "sim says device is live only" grep -qF "(device is live only)" "$TMP/err"
"$FF" sim --operator "profile:$TMP/nan.csv" >/dev/null 2>"$TMP/err"
check "sim bad profile refused" [ $? -eq 2 ]
check "sim bad profile located" grep -qF "$TMP/nan.csv:3:5: column force_n = 'nan'" "$TMP/err"
"$FF" sim --operator "profile:$TMP/smooth.csv" --report "$TMP/r" >/dev/null 2>"$TMP/err"
check "sim --report with a profile refused" [ $? -eq 2 ]

[ "$fail" -eq 0 ] && echo "all passed"
exit "$fail"
