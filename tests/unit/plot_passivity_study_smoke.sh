#!/usr/bin/env bash
# Smoke test for lab/scripts/plot_passivity_study.py: on small made-up sweep
# results (the columns `ffteleop sweep` writes) it draws its figures and computes
# the stability table from the `diverged` column: last stable round trip before
# the first diverged one, "none diverged" otherwise; the best layer per metric is
# the lowest among stable runs. Exit 77 (skipped) without Debian's matplotlib.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
script="$here/../../lab/scripts/plot_passivity_study.py"
python=/usr/bin/python3
fail() { echo "plot_passivity_study_smoke: FAIL: $*" >&2; exit 1; }
if ! "$python" -c 'import matplotlib, numpy' 2>/dev/null; then
    echo "plot_passivity_study_smoke: SKIP: $python lacks matplotlib or numpy" >&2
    exit 77
fi
tmp="$(mktemp -d "${TMPDIR:-/tmp}/plot_passivity_study_smoke.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
cols="index,key,digest,controller,round_trip_delay_s,passivity,diverged,rise_time_s,impact_force_n,max_abs_velocity_mps,force_error_rms_n,max_abs_position_drift_m,dissipated_energy_j,passivity.method"
{
    echo "$cols"
    i=0
    for t in 0 0.2 0.4 0.6; do
        for m in none tdpa wave; do
            d=false
            [[ $m == none && $t != 0 && $t != 0.2 ]] && d=true   # none diverges from 0.4 s
            # tdpa has the lowest force error; wave the lowest impact force.
            fe=0.002; [[ $m == tdpa ]] && fe=0.001
            imp=0.01; [[ $m == wave ]] && imp=0.005
            echo "$i,k$i,d$i,direct,$t,$m,$d,1.5,$imp,0.003,$fe,0.001,0,$m"
            i=$((i + 1))
        done
    done
} > "$tmp/delay.csv"
"$python" "$script" --delay "$tmp/delay.csv" --at 0.2 --out "$tmp/fig" > "$tmp/md" 2> "$tmp/err" ||
    fail "exited $?: $(cat "$tmp/err")"
for f in passivity-stability.png passivity-transparency.png; do
    [[ "$(head -c 4 "$tmp/fig/$f" | od -An -c | tr -d ' ')" == '211PNG' ]] || fail "$f is not a PNG"
done
grep -qF '| direct force (A) | 0.2 s (diverged at 0.4 s) | ≥ 0.6 s (none diverged) | ≥ 0.6 s (none diverged) |' "$tmp/md" ||
    fail "stability table: $(grep 'direct force (A) |' "$tmp/md" | head -1)"
grep -qE '^\| 0.4 \| tdpa, wave \| `tdpa` 1 \| ' "$tmp/md" || fail "best layer at 0.4 s: $(grep '^| 0.4 |' "$tmp/md")"
grep -qE '^\| 0.4 \| tdpa, wave \|.*\| `wave` 5 \|' "$tmp/md" || fail "best impact force at 0.4 s"
echo "plot_passivity_study_smoke: ok"
