#!/bin/sh
# ffteleop-master --operator: bad choices and bad profiles exit 2 before any
# DDS or recording, with one line naming the place and what is allowed
# (docs/operator-sources.md). No DDS traffic: every case fails in parsing.
# Usage: operator_cli_test.sh PATH/TO/ffteleop-master
set -u
MASTER=$1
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

[ "$fail" -eq 0 ] && echo "all passed"
exit "$fail"
