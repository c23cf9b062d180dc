#!/bin/sh
# `ffteleop report` on recordings: report.md and report.html with the metrics
# table, the claim table, the delay statistics and histograms, every figure a
# real PNG, the command lines and the scenarios; --no-plot; a truncated
# recording (a report with a warning); a file that is not a recording (an
# error). The recordings come from make_test_recordings (no DDS).
# Usage: recording_report_test.sh FFTELEOP MAKE_TEST_RECORDINGS
# Exit 0 on success, 1 on failure, 77 (skipped) without matplotlib/markdown.
set -u
absolute() { (cd "$(dirname "$1")" && echo "$(pwd)/$(basename "$1")"); }
FF=$(absolute "$1")
MAKE=$(absolute "$2")
if ! /usr/bin/python3 -c 'import matplotlib, numpy, markdown' 2>/dev/null; then
  echo "skip: /usr/bin/python3 lacks matplotlib, numpy or markdown"; exit 77
fi
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
bad() { echo "FAIL: $*"; fail=1; }
# The file starts with the 8-byte PNG signature (\211 P N G \r \n \032 \n).
is_png() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }

cd "$TMP" || exit 1
"$MAKE" rec >make.out 2>make.err || { cat make.err; echo "FAIL: make_test_recordings"; exit 1; }
set -- rec/backstepping/master.rec rec/backstepping/slave.rec rec/direct/master.rec \
  rec/direct/slave.rec rec/tuning/master.rec rec/tuning/slave.rec
for f in "$@"; do [ -s "$f" ] || { echo "FAIL: $f not written"; exit 1; }; done

# ----------------------------------------------------------------- the full report
# --plot is a no-op kept for compatibility: the figures are drawn by default.
"$FF" report "$@" --out "$TMP/r" --plot >out 2>err || { cat err; echo "FAIL: report exited $?"; exit 1; }
MD=$TMP/r/report.md
HTML=$TMP/r/report.html
[ -s "$MD" ] || { echo "FAIL: report.md missing or empty"; exit 1; }
[ -s "$HTML" ] || { echo "FAIL: report.html missing or empty"; exit 1; }
grep -qxF "report: $MD" out || bad "report.md path not printed"
grep -qxF "html: $HTML" out || bad "report.html path not printed"
[ -s err ] && bad "warnings for clean recordings: $(cat err)"

# Metrics: one row per slave recording, a number in the rise-time column.
grep -q '^| run | recording | `rise_time_s` (s) |' "$MD" || bad "metrics table header"
for c in direct backstepping tuning; do
  grep -Eq "^\| \`$c\` \| \`rec/$c/slave.rec\` \| [0-9.]+ \|" "$MD" || bad "metrics row for $c"
done
rows=$(grep -Ec '^\| `(direct|backstepping|tuning)` \| `rec/' "$MD")
[ "$rows" -eq 3 ] || bad "$rows metrics rows, expected 3"
# The claim table, with a verdict in every row.
grep -q "^| claim (paper §V) | metric | paper's figure | measured: \`short run live\` |" "$MD" ||
  bad "claim table header"
grep -Eq '^\| puncture overshoot 50% less than A \| `puncture_overshoot_mps` \| 0.50 \| [0-9.]+ — \*\*' "$MD" ||
  bad "claim row with a measured ratio"
[ "$(grep -Ec '— \*\*(reproduced|direction only|not reproduced|undefined)\*\* \|$' "$MD")" -eq 9 ] ||
  bad "not 9 claim verdicts"
grep -qF -- '- `simulation.duration_s: 60 -> 16`' "$MD" || bad "changes from the literal configuration"

# Delays: the table's count is the CSV's, the statistics lie where the helper put them.
for c in direct backstepping tuning; do
  csv=$TMP/r/delays-$c.csv
  [ "$(head -n 1 "$csv")" = "path,seq,t_s,delay_ms,accepted" ] || bad "$csv header"
  n=$(grep -c '^forward,' "$csv")
  [ "$n" -gt 15000 ] || bad "$csv: only $n forward samples"
  grep -q "^| forward: master → slave (commands) | $n | 99\.[0-9]* | 99\.[0-9]* | 99\.[0-9]* | 99\.[0-9]* | 100\.000 |$" "$MD" ||
    bad "forward delay row for $c (n = $n)"
  grep -Eq '^\| backward: slave → master \(states\) \| 16001 \| 100\.[0-9]+ \| 100\.[0-9]+ \| 100\.[0-9]+ \| 100\.[0-9]+ \| 100\.[0-9]+ \|$' "$MD" ||
    bad "backward delay row"
  grep -Eq '^\| round trip \(echoed command stamp\) \| [0-9]+ \| 200\.[0-9]+ \|' "$MD" || bad "round trip row"
done

# Reproduction: this command line, the recorded ones (argv re-quoted), the scenario.
grep -qxF "ffteleop report $* --out $TMP/r --plot" "$MD" || bad "report command line"
grep -qF "working directory \`$TMP\`" "$MD" || bad "working directory"
grep -qxF "ffteleop-slave --controller tuning --record rec/tuning/slave.rec --config rec/tuning/scenario.pbtxt --domain 1 --set 'name=short run'" "$MD" ||
  bad "the slave's recorded command line"
grep -q "^ffteleop-master --record rec/tuning/master.rec " "$MD" || bad "the master's recorded command line"
[ "$(grep -c '^```pbtxt$' "$MD")" -eq 3 ] || bad "not 3 fenced scenarios"
awk '/^```pbtxt$/ { inside = 1; next } /^```$/ { inside = 0 }
     inside && /^  duration_s: 16$/ { d = 1 } inside && /^  tissue_depth_m: 0.005$/ { t = 1 }
     END { exit !(d && t) }' "$MD" || bad "the scenario block lacks the recorded values"

# Every figure linked from report.md exists, is a PNG, and is an <img> in the HTML.
grep -o '!\[[^]]*\]([^)]*)' "$MD" | sed 's/.*](\(.*\))/\1/' >links
[ "$(wc -l <links)" -eq 9 ] || bad "$(wc -l <links) figures linked, expected 6 + 3 histograms"
for fig in fig3_stiffness fig4_velocity fig4b_velocity_zoom fig5_measured_force fig5b_force_zoom \
  fig6_control_force delays-direct delays-backstepping delays-tuning; do
  grep -qxF "$fig.png" links || bad "$fig.png not linked"
done
while read -r link; do
  f=$TMP/r/$link
  if [ ! -s "$f" ]; then bad "$link missing or empty"; continue; fi
  is_png "$f" || bad "$link is not a PNG"
  grep -qF "src=\"$link\"" "$HTML" || bad "$link is no <img> in the HTML"
done <links
[ "$(grep -o '<img ' "$HTML" | wc -l)" -eq 9 ] || bad "the HTML has not 9 <img>"
grep -q '<table>' "$HTML" || bad "no <table> in the HTML"
grep -qF '<title>ffteleop report: live recordings</title>' "$HTML" || bad "HTML title"
grep -qF '<code class="language-pbtxt">name: &quot;short run&quot;' "$HTML" || bad "HTML scenario block"

# ------------------------------------------------------------------------- --no-plot
"$FF" report "$@" --out "$TMP/np" --no-plot >out 2>err || { cat err; bad "--no-plot exited $?"; }
[ -s "$TMP/np/report.md" ] && [ -s "$TMP/np/report.html" ] || bad "--no-plot: no report"
grep -q '!\[' "$TMP/np/report.md" && bad "--no-plot: report.md links figures"
grep -qF 'None: not drawn (`--no-plot`).' "$TMP/np/report.md" || bad "--no-plot: no note"
ls "$TMP/np" | grep -q '\.png$' && bad "--no-plot: PNGs written"
grep -q '<img' "$TMP/np/report.html" && bad "--no-plot: <img> in the HTML"
grep -q '<table>' "$TMP/np/report.html" || bad "--no-plot: no <table> in the HTML"
grep -q '^| claim (paper §V)' "$TMP/np/report.md" || bad "--no-plot: no claim table"
[ -s "$TMP/np/delays-tuning.csv" ] || bad "--no-plot: no delay CSV"

# ------------------------------------------------- a recording cut short by a crash
mkdir cut
head -c $(($(wc -c <rec/tuning/slave.rec) - 1000)) rec/tuning/slave.rec >cut/slave.rec
"$FF" report cut/slave.rec rec/tuning/master.rec --out "$TMP/cut" >out 2>err ||
  { cat err; bad "truncated recording: exited $?"; }
grep -q "warning: cut/slave.rec: truncated" err || bad "truncated: no warning on stderr: $(cat err)"
grep -q '^## Warnings$' "$TMP/cut/report.md" || bad "truncated: no warnings in report.md"
grep -q '^- cut/slave.rec: truncated, read [0-9]* records' "$TMP/cut/report.md" ||
  bad "truncated: warning not in report.md"
grep -qF 'No claim table: ' "$TMP/cut/report.md" || bad "one controller: claim table not explained"
grep -qF 'these recordings lack `direct` and `backstepping`' "$TMP/cut/report.md" ||
  bad "one controller: the missing ones are not named"
grep -Eq '^\| `tuning` \| `cut/slave.rec` \| [0-9.]+ \|' "$TMP/cut/report.md" || bad "truncated: no metrics"
[ -s "$TMP/cut/report.html" ] || bad "truncated: no report.html"
is_png "$TMP/cut/delays-tuning.png" || bad "truncated: no delay histogram"

# ------------------------------------------------------------- not a recording at all
echo "not a recording" >junk.rec
if "$FF" report junk.rec --out "$TMP/junk" >out 2>err; then bad "a text file was accepted"; fi
grep -q "not an ffteleop recording" err || bad "junk: message: $(cat err)"
[ "$(wc -l <err)" -eq 1 ] || bad "junk: the error is not one line"
[ -e "$TMP/junk/report.md" ] && bad "junk: a report was written"

[ $fail -eq 0 ] && echo "ok: report.md, report.html, figures, --no-plot, truncated, junk"
exit $fail
