#!/bin/sh
# `ffteleop sim` end to end: JSON, trace columns, config round trip, bad input.
# Usage: sim_cli_test.sh PATH/TO/ffteleop
set -u
FF=$1
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
check() {  # check NAME CONDITION-EXIT-STATUS
  if [ "$2" -eq 0 ]; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi
}

# --json: one object per controller, in order.
"$FF" sim --controller all --json --set simulation.duration_s=20 >"$TMP/json" 2>"$TMP/err"
check "json exits 0" $?
[ "$(wc -l <"$TMP/json")" -eq 3 ]; check "json has three lines" $?
for c in direct backstepping tuning; do
  grep -q "^{\"controller\": \"$c\", \"rise_time_s\": " "$TMP/json"; check "json has $c" $?
done
for key in puncture_overshoot_mps impact_force_n collision_settling_s control_tv_n max_abs_fc_dot_nps; do
  [ "$(grep -c "\"$key\": " "$TMP/json")" -eq 3 ]; check "json key $key" $?
done

# --trace: the public columns first, one row per step (0 .. 20 s at 1 ms).
"$FF" sim --controller tuning --trace "$TMP/t.csv" --set simulation.duration_s=20 >/dev/null
check "trace exits 0" $?
head -1 "$TMP/t.csv" | grep -q '^t_s,x_m,xdot_mps,fm_n,fc_n,fd_n,fh_n'; check "trace header" $?
[ "$(wc -l <"$TMP/t.csv")" -eq 20002 ]; check "trace rows" $?
"$FF" sim --controller all --trace "$TMP/all.csv" --set simulation.duration_s=1 >/dev/null
[ -s "$TMP/all-direct.csv" ] && [ -s "$TMP/all-backstepping.csv" ] && [ -s "$TMP/all-tuning.csv" ]
check "trace per controller" $?

# --print-config round trip: the printed scenario, read back, gives the same metrics.
"$FF" sim --print-config --preset paper-calibrated >"$TMP/cal.pbtxt"; check "print-config" $?
"$FF" sim --controller tuning --json --set simulation.duration_s=20 --preset paper-calibrated >"$TMP/a"
"$FF" sim --controller tuning --json --set simulation.duration_s=20 --config "$TMP/cal.pbtxt" >"$TMP/b"
cmp -s "$TMP/a" "$TMP/b"; check "print-config round trip" $?

# Bad input: non-zero exit, one line naming the field and the value.
expect_error() {  # expect_error NAME EXPECTED-SUBSTRING ARGS...
  name=$1 want=$2
  shift 2
  "$FF" sim "$@" >/dev/null 2>"$TMP/err"
  status=$?
  if [ $status -ne 0 ] && grep -qF -- "$want" "$TMP/err" && [ "$(wc -l <"$TMP/err")" -eq 1 ]; then
    echo "ok   $name"
  else
    echo "FAIL $name (exit $status): $(cat "$TMP/err")"
    fail=1
  fi
}
printf 'plant { mass_kg: -0.5 }\n' >"$TMP/neg.pbtxt"
printf 'plant {\n  mass_kilograms: 1\n}\n' >"$TMP/unknown.pbtxt"
printf 'environment { wall_stiffness_n_per_m: nan }\n' >"$TMP/nan.pbtxt"
expect_error "negative mass in file" "neg.pbtxt:1:9: plant.mass_kg = -0.5: must be > 0" --config "$TMP/neg.pbtxt"
expect_error "unknown field in file" "no field named \"mass_kilograms\"" --config "$TMP/unknown.pbtxt"
expect_error "unknown field names its line" "unknown.pbtxt:2:" --config "$TMP/unknown.pbtxt"
expect_error "NaN in file" "environment.wall_stiffness_n_per_m" --config "$TMP/nan.pbtxt"
expect_error "missing file" "$TMP/none.pbtxt" --config "$TMP/none.pbtxt"
expect_error "negative mass via --set" "plant.mass_kg = -1" --set plant.mass_kg=-1
expect_error "unknown --set path" "plant.mas_kg" --set plant.mas_kg=1
expect_error "unknown controller" "unknown controller 'pid' (registered: direct, backstepping, tuning" --controller pid
expect_error "report needs all" "--report compares every registered controller" --controller direct --report "$TMP/r"
expect_error "unknown preset" "paper-calibrated" --preset nope
expect_error "unknown option" "unrecognised option" --frobnicate

"$FF" sim --help | grep -q -- "--controller"; check "--help" $?
"$FF" --version | grep -q "^ffteleop "; check "--version" $?
exit $fail
