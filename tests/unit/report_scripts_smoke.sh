#!/usr/bin/env bash
# Smoke test for lab/scripts/plot_delays.py and lab/scripts/markdown_to_html.py: good input gives a PNG
# (an HTML page) and its path on stdout; bad input exits non-zero with one line on
# stderr naming the file and the reason.
# Exit 0 on success, 1 on failure, 77 (skipped) when Debian's python3 lacks matplotlib,
# numpy or markdown.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
delays="$here/../../lab/scripts/plot_delays.py"
to_html="$here/../../lab/scripts/markdown_to_html.py"
python=/usr/bin/python3

fail() { echo "report_scripts_smoke: FAIL: $*" >&2; exit 1; }

if ! "$python" -c 'import matplotlib, numpy, markdown' 2>/dev/null; then
    echo "report_scripts_smoke: SKIP: $python lacks matplotlib, numpy or markdown" >&2
    exit 77
fi
for s in "$delays" "$to_html"; do [[ -x "$s" ]] || fail "$s is missing or not executable"; done

tmp="$(mktemp -d "${TMPDIR:-/tmp}/report_scripts_smoke.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT

# expect_error WHAT WORD... -- COMMAND...: COMMAND fails with one stderr line holding every WORD.
expect_error() {
    local what=$1; shift
    local words=()
    while [[ $1 != -- ]]; do words+=("$1"); shift; done
    shift
    if "$@" > /dev/null 2> "$tmp/err"; then fail "$what: accepted"; fi
    [[ "$(wc -l < "$tmp/err")" -eq 1 ]] || fail "$what: not one line: $(cat "$tmp/err")"
    for w in "${words[@]}"; do
        grep -qF -- "$w" "$tmp/err" || fail "$what: no '$w' in: $(cat "$tmp/err")"
    done
}

# ------------------------------------------------------------------ plot_delays.py
{
    echo "path,seq,t_s,delay_ms,accepted"
    for i in $(seq 1 300); do
        echo "forward,$i,$i.0,$((100 + i % 7)).25,1"
        echo "backward,$i,$i.0,$((50 + i % 3)).5,1"
    done
} > "$tmp/run.csv"   # no round_trip: an empty panel
"$delays" --out "$tmp/png" --delays run-1="$tmp/run.csv" > "$tmp/out" 2> "$tmp/err" ||
    fail "plot_delays exited $?: $(cat "$tmp/err")"
png="$tmp/png/delays-run-1.png"
[[ "$(cat "$tmp/out")" == "$png" ]] || fail "stdout is not the PNG's path: $(cat "$tmp/out")"
[[ "$(head -c 4 "$png" | od -An -c | tr -d ' ')" == '211PNG' ]] || fail "$png is not a PNG"

expect_error "a missing CSV" absent.csv "no such file" -- \
    "$delays" --out "$tmp/png" --delays x="$tmp/absent.csv"
printf 'path,seq\nforward,1\n' > "$tmp/no_delay.csv"
expect_error "no delay_ms column" no_delay.csv delay_ms -- \
    "$delays" --out "$tmp/png" --delays x="$tmp/no_delay.csv"
printf 'path,delay_ms\nforward,1\nsideways,2\n' > "$tmp/bad_path.csv"
expect_error "an unknown path" "bad_path.csv:3" sideways -- \
    "$delays" --out "$tmp/png" --delays x="$tmp/bad_path.csv"
printf 'path,delay_ms\nforward,fast\n' > "$tmp/bad_number.csv"
expect_error "a delay that is no number" "bad_number.csv:2" fast -- \
    "$delays" --out "$tmp/png" --delays x="$tmp/bad_number.csv"
printf 'path,delay_ms\nforward,nan\n' > "$tmp/nan.csv"
expect_error "a non-finite delay" "nan.csv:2" "not finite" -- \
    "$delays" --out "$tmp/png" --delays x="$tmp/nan.csv"
# Bad arguments: argparse's usage line, then the reason.
if "$delays" --out "$tmp/png" --delays a/b="$tmp/run.csv" > /dev/null 2> "$tmp/err"; then
    fail "a label with a slash: accepted"
fi
grep -qF "label 'a/b'" "$tmp/err" || fail "a label with a slash: $(cat "$tmp/err")"

# ------------------------------------------------------------- markdown_to_html.py
printf '# Report `x`\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n![f](png/delays-run-1.png)\n\n```sh\nls\n```\n' \
    > "$tmp/r.md"
"$to_html" "$tmp/r.md" > "$tmp/out" 2> "$tmp/err" || fail "markdown_to_html exited $?"
[[ "$(cat "$tmp/out")" == "$tmp/r.html" ]] || fail "stdout is not the HTML's path"
[[ ! -s "$tmp/err" ]] || fail "warnings for a good report: $(cat "$tmp/err")"
for want in '<title>Report x</title>' '<table>' '<img alt="f" src="png/delays-run-1.png"' \
    '<pre><code class="language-sh">ls'; do
    grep -qF "$want" "$tmp/r.html" || fail "r.html lacks $want"
done
printf '# Broken\n\n![gone](gone.png)\n' > "$tmp/gone.md"
"$to_html" "$tmp/gone.md" > /dev/null 2> "$tmp/err" || fail "a missing image is an error"
grep -qF "warning: $tmp/gone.md: image gone.png does not exist" "$tmp/err" ||
    fail "no warning for a missing image: $(cat "$tmp/err")"
expect_error "a missing Markdown file" absent.md "no such file" -- "$to_html" "$tmp/absent.md"
printf '\xff\xfe' > "$tmp/binary.md"
expect_error "a file that is not UTF-8" binary.md "not UTF-8" -- "$to_html" "$tmp/binary.md"

echo "report_scripts_smoke: OK"
