#!/bin/sh
# A recording that cannot be written to the end, and one that exists already,
# with the real ffteleop-slave:
# 1. a file size limit (ulimit -f, SIGXFSZ ignored: EFBIG) hit in the middle
#    of a run: one line on stderr naming the file and the reason when it
#    happens, the summary says the recording is incomplete, the exit status is
#    not 0, and the file reads back up to its last complete record;
# 2. --record naming an existing file: refused at once (exit 1) with a message
#    naming the file and --overwrite, the file unchanged; a symbolic link is
#    refused even with --overwrite, its target unchanged.
# Usage: recording_failure_test.sh BIN_DIR DOMAIN
set -u
BIN=$1
DOMAIN=${2:-226}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
. "$(dirname "$0")/../support/check.sh"

# ------------------------------------------------------------ a full disk, in effect
REC=$TMP/slave.rec
(
  ulimit -f 100 # blocks of 1024 bytes; the slave writes about 100 kB/s on its own
  trap '' XFSZ
  exec timeout -s KILL 30 "$BIN/ffteleop-slave" --duration 2 --domain "$DOMAIN" --record "$REC"
) >"$TMP/slave.log" 2>&1
rc=$?
check "write failure: exit status not 0 ($rc)" [ "$rc" -ne 0 ] && [ "$rc" -ne 137 ]
check "write failure: one line names the file and the reason when it happens" \
  grep -qxF "ffteleop-slave: $REC: writing the recording failed: write: File too large; nothing more is recorded" \
  "$TMP/slave.log" || cat "$TMP/slave.log"
check "write failure: the summary says the recording is incomplete" \
  grep -qF "ffteleop-slave: recording $REC is incomplete: writing it failed: write: File too large" \
  "$TMP/slave.log"
"$BIN/ffteleop" report --no-plot --no-html "$REC" --out "$TMP/report" >/dev/null 2>&1
check "write failure: the file ends at a complete record, not closed" \
  grep -q '"stop": "end_of_file", "closed": false' "$TMP/report/delays.json" ||
  cat "$TMP/report/delays.json"

# ------------------------------------------------------------ no overwrite
printf 'precious' >"$TMP/existing.rec"
"$BIN/ffteleop-slave" --duration 1 --domain "$DOMAIN" --record "$TMP/existing.rec" \
  >"$TMP/existing.log" 2>&1
rc=$?
check "an existing --record file: refused (exit $rc)" [ "$rc" -eq 1 ]
check "an existing --record file: the message names it and --overwrite" \
  grep -qF "$TMP/existing.rec: already exists; a recording is never overwritten unless asked (pass --overwrite" \
  "$TMP/existing.log" || cat "$TMP/existing.log"
check "an existing --record file: left as it was" [ "$(cat "$TMP/existing.rec")" = precious ]
ln -s "$TMP/existing.rec" "$TMP/link.rec"
"$BIN/ffteleop-slave" --duration 1 --domain "$DOMAIN" --record "$TMP/link.rec" --overwrite \
  >"$TMP/link.log" 2>&1
check "a symbolic link: refused even with --overwrite" grep -qF "$TMP/link.rec: is a symbolic link" \
  "$TMP/link.log"
check "a symbolic link: its target left as it was" [ "$(cat "$TMP/existing.rec")" = precious ]

[ $fail -eq 0 ] && echo "all recording failure checks passed"
exit $fail
