#!/usr/bin/env bash
# Smoke test for lab/scripts/plot_figures.py: two small synthetic traces in, six non-empty PNGs
# out, and a one-line error naming the column when a trace lacks one.
# Exit 0 on success, 1 on failure, 77 (the usual "skipped" code) when Debian's python3
# has no matplotlib/numpy.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
script="${PLOT_FIGURES:-$here/../../lab/scripts/plot_figures.py}"
python=/usr/bin/python3

fail() { echo "plot_figures_smoke: FAIL: $*" >&2; exit 1; }

if ! "$python" -c 'import matplotlib, numpy' 2>/dev/null; then
    echo "plot_figures_smoke: SKIP: $python lacks matplotlib or numpy" >&2
    exit 77
fi
[[ -x "$script" ]] || fail "$script is missing or not executable"

tmp="$(mktemp -d "${TMPDIR:-/tmp}/plot_figures_smoke.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT

# 20 s at 10 ms: creep through the tissue at ~1 mm/s, a velocity spike at the puncture
# (x = 7.5 mm), then a damped bounce on the wall (x = 15 mm). Not physics, just shapes.
# $1 = amplitude of the bounce; $2 = 1 to add a column and reorder (select-by-name check).
make_trace() {
    awk -v amp="$1" -v shuffle="$2" 'BEGIN {
        pi = 3.141592653589793
        if (shuffle) print "fd_n,t_s,phat,xdot_mps,x_m,fh_n,fm_n,fc_n"
        else         print "t_s,x_m,xdot_mps,fm_n,fc_n,fd_n,fh_n"
        x = 0
        for (i = 0; i <= 2000; i++) {
            t = i * 0.01
            v = 0.001 * (1 - exp(-t / 0.5))
            if (t > 7 && t < 15) v += 0.0015 * exp(-(t - 7)) * sin(pi * (t - 7) / 2)
            if (t >= 15) v = 0.001 * exp(-(t - 15) / amp) * cos(2 * pi * (t - 15))
            x += v * 0.01
            if (x < 0.0075)     fm = (0.05 + 0.2 * (x / 0.0075)^2) * x + 0.5 * v
            else if (x < 0.015) fm = 0
            else                fm = 150 * (x - 0.015)
            fh = 0.001 + 0.0005 * sin(t); fd = 3 * fh; fc = fd - 0.1 * v
            if (shuffle) printf "%.9g,%.9g,2,%.9g,%.9g,%.9g,%.9g,%.9g\n", fd, t, v, x, fh, fm, fc
            else         printf "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", t, x, v, fm, fc, fd, fh
        }
    }'
}
make_trace 2.0 0 > "$tmp/direct.csv"
make_trace 0.7 1 > "$tmp/tuning.csv"

out="$tmp/figs"
"$script" --out "$out" --title-suffix smoke \
    --trace direct="$tmp/direct.csv" --trace tuning="$tmp/tuning.csv" \
    > "$tmp/stdout" 2> "$tmp/stderr" || fail "plot run exited $?: $(cat "$tmp/stderr")"

expected=(fig3_stiffness.png fig4_velocity.png fig5_measured_force.png
          fig6_control_force.png fig4b_velocity_zoom.png fig5b_force_zoom.png)
for name in "${expected[@]}"; do
    png="$out/$name"
    [[ -s "$png" ]] || fail "$name missing or empty"
    [[ "$(head -c 4 "$png" | od -An -c | tr -d ' ')" == '211PNG' ]] || fail "$name is not a PNG"
    grep -qxF "$png" "$tmp/stdout" || fail "$name not listed on stdout"
done
[[ "$(wc -l < "$tmp/stdout")" -eq "${#expected[@]}" ]] || fail "stdout lists other lines"

# A trace without fc_n: non-zero exit, a one-line message naming the file and column.
awk -F, -v OFS=, '{ $5 = ""; sub(/,,/, ","); print }' "$tmp/direct.csv" > "$tmp/no_fc.csv"
if "$script" --out "$tmp/bad" --trace direct="$tmp/no_fc.csv" > /dev/null 2> "$tmp/err"; then
    fail "a trace without fc_n was accepted"
fi
grep -q 'fc_n' "$tmp/err" || fail "error does not name the column: $(cat "$tmp/err")"
grep -q 'no_fc.csv' "$tmp/err" || fail "error does not name the file: $(cat "$tmp/err")"
[[ "$(wc -l < "$tmp/err")" -eq 1 ]] || fail "error is not one line: $(cat "$tmp/err")"

# A missing trace file: non-zero exit too.
if "$script" --out "$tmp/bad" --trace direct="$tmp/absent.csv" > /dev/null 2>&1; then
    fail "a missing trace was accepted"
fi

echo "plot_figures_smoke: OK"
