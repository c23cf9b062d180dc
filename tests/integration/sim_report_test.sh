#!/bin/sh
# `ffteleop sim --report`: the report, its claim table and every figure exist.
set -u
FF=$1
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
if ! /usr/bin/python3 -c 'import matplotlib, numpy, markdown' 2>/dev/null; then
  echo "skip: /usr/bin/python3 lacks matplotlib/numpy/markdown"; exit 77
fi
"$FF" sim --controller all --report "$TMP/r" >"$TMP/out" 2>"$TMP/err" || { cat "$TMP/err"; exit 1; }
fail=0
grep -q "report: $TMP/r/report.md" "$TMP/out" || { echo "FAIL: no report path printed"; fail=1; }
grep -q "report: $TMP/r/report.html" "$TMP/out" || { echo "FAIL: no HTML report path printed"; fail=1; }
grep -q "<img" "$TMP/r/report.html" || { echo "FAIL: report.html has no figure"; fail=1; }
grep -q "| puncture overshoot 50% less than A |" "$TMP/r/report.md" || { echo "FAIL: claim table"; fail=1; }
grep -q "not reproduced" "$TMP/r/report.md" || { echo "FAIL: verdicts"; fail=1; }
for config in paper paper-calibrated; do
  for fig in fig3_stiffness fig4_velocity fig4b_velocity_zoom fig5_measured_force fig5b_force_zoom fig6_control_force; do
    f="$TMP/r/$config/$fig.png"
    if [ ! -s "$f" ]; then echo "FAIL: $f missing or empty"; fail=1; fi
    grep -q "]($config/$fig.png)" "$TMP/r/report.md" || { echo "FAIL: $fig not linked"; fail=1; }
  done
done
[ $fail -eq 0 ] && echo "ok report with figures"
exit $fail
