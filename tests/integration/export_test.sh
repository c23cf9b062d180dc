#!/bin/sh
# `ffteleop export` (docs/view.md "Export", "Tests"): recordings from
# make_test_recordings exported as MCAP and CSV; the MCAP file read back with
# the official @mcap/core readers (indexed and streaming) and every message
# decoded with protobufjs from its FileDescriptorSet schema
# (tests/clients/mcap_read_test.mjs), against counts from count_records (the
# RecordingReader, not the export code), and every CSV cell compared with the
# decoded message; several recordings of one role; a truncated recording (a
# warning, what is readable exported); the same input twice gives the same
# bytes; errors (missing file, not a recording, unwritable output, no output
# chosen): one clear line, non-zero exit, no file left behind.
# Usage: export_test.sh FFTELEOP MAKE_TEST_RECORDINGS COUNT_RECORDS
# Exit 0 on success, 1 on failure, 77 (skipped) without node or
# tests/clients/node_modules (after running every check that needs neither).
set -u
absolute() { (cd "$(dirname "$1")" && echo "$(pwd)/$(basename "$1")"); }
FF=$(absolute "$1")
MAKE=$(absolute "$2")
COUNT=$(absolute "$3")
CLIENTS=$(cd "$(dirname "$0")/../clients" && pwd)
READ="$CLIENTS/mcap_read_test.mjs"
node_ok=1
if ! command -v node >/dev/null 2>&1; then
  node_ok=0; why="node is not installed"
elif [ ! -d "$CLIENTS/node_modules/@mcap/core" ] || [ ! -d "$CLIENTS/node_modules/protobufjs" ]; then
  node_ok=0; why="$CLIENTS/node_modules is missing (run: cd $CLIENTS && npm ci --no-audit --no-fund)"
fi
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
bad() { echo "FAIL: $*"; fail=1; }
read_back() {  # FILE EXPECTED [CSV_DIR]
  [ "$node_ok" -eq 1 ] || return 0
  node "$READ" "$@" >"$TMP/read.out" 2>&1 || { cat "$TMP/read.out"; bad "mcap_read_test $*"; return 0; }
  sed 's/^/  /' "$TMP/read.out"
}

cd "$TMP" || exit 1
"$MAKE" rec >make.out 2>make.err || { cat make.err; echo "FAIL: make_test_recordings"; exit 1; }
M=rec/tuning/master.rec
S=rec/tuning/slave.rec

# ------------------------------------------------------------- one run pair
"$FF" export "$M" "$S" --mcap run.mcap --csv csv >out 2>err || { cat err; echo "FAIL: export exited $?"; exit 1; }
[ -s err ] && bad "warnings for clean recordings: $(cat err)"
[ -s run.mcap ] || bad "run.mcap not written"
[ -e run.mcap.tmp ] && bad "run.mcap.tmp left behind"
grep -Eq '^mcap: run\.mcap \([0-9]+ messages, [0-9]+ bytes\)$' out || bad "no mcap summary line: $(cat out)"
grep -Eq '^csv: csv \([0-9]+ rows\)$' out || bad "no csv summary line"
"$COUNT" master="$M" slave="$S" >expected.json || bad "count_records"
# The printed counts are the independent ones.
for topic in /master/command_sent /master/state_received /slave/command_received \
  /slave/state_sent /slave/slave_step /slave/event; do
  want=$(grep -o "\"$topic\": {\"count\": [0-9]*" expected.json | grep -o '[0-9]*$')
  [ -n "$want" ] || { bad "$topic not counted"; continue; }
  grep -Eq "^  $topic +$want\$" out || bad "printed count of $topic is not $want"
done
# CSV: one file per stream, its header row.
for f in master_header master_command_sent master_state_received master_event slave_header \
  slave_command_received slave_state_sent slave_slave_step slave_event; do
  [ -s "csv/$f.csv" ] || bad "csv/$f.csv missing"
done
ls csv | grep -q '\.tmp$' && bad "a .tmp file left in csv/"
[ "$(head -n 1 csv/master_command_sent.csv)" = "log_time_ns,command.seq,command.stamp_ns,command.force_n,command.force_dot_nps,command.force_ddot_nps2,command.phase,command.stream_id,command.energy_in_j,command.wave_sqrt_w,send_stamp_ns" ] ||
  bad "master_command_sent.csv header: $(head -n 1 csv/master_command_sent.csv)"
head -n 1 csv/slave_slave_step.csv | grep -q '^log_time_ns,stamp_ns,position_m,velocity_mps,' ||
  bad "slave_slave_step.csv header"
head -n 1 csv/slave_slave_step.csv | grep -q ',applied.seq,' || bad "nested fields not flattened with '.'"
head -n 1 csv/slave_slave_step.csv | grep -q ',diagnostic_values\.[a-z_]*,' || bad "no named diagnostic columns"
head -n 1 csv/slave_slave_step.csv | grep -q ',diagnostics\.' && bad "legacy diagnostics columns"
sed -n 2p csv/master_event.csv | grep -q ',EVENT_START,' || bad "event kinds not by name"
grep -q '^role,slave$' csv/slave_header.csv || bad "slave_header.csv role row"
read_back run.mcap expected.json csv

# The same input writes the same bytes.
"$FF" export "$M" "$S" --mcap again.mcap >/dev/null 2>&1 || bad "second export"
cmp -s run.mcap again.mcap || bad "two exports of the same recordings differ"

# ------------------------------------------- six recordings, roles repeated
# Same roles and stems: the channels are named by the recordings' folders.
"$FF" export rec/direct/master.rec rec/direct/slave.rec rec/tuning/master.rec rec/tuning/slave.rec \
  --mcap all.mcap >out 2>err || { cat err; bad "export of four recordings"; }
for n in master-direct slave-direct master-tuning slave-tuning; do
  grep -q "^  /$n/event " out || bad "no /$n/ channels: $(cat out)"
done
"$COUNT" master-direct=rec/direct/master.rec slave-direct=rec/direct/slave.rec \
  master-tuning=rec/tuning/master.rec slave-tuning=rec/tuning/slave.rec >all.json || bad "count_records"
read_back all.mcap all.json
# Different stems: the stems.
cp rec/direct/slave.rec run1.rec && cp rec/tuning/slave.rec run2.rec
"$FF" export run1.rec run2.rec --mcap stems.mcap >out 2>err || bad "export of two slaves"
grep -q '^  /slave-run1/slave_step ' out && grep -q '^  /slave-run2/slave_step ' out ||
  bad "stems not used: $(cat out)"

# ------------------------------------------------------ a truncated recording
size=$(wc -c <"$S")
head -c $((size / 2 + 7)) "$S" >cut.rec
"$FF" export cut.rec --mcap cut.mcap --csv cutcsv >out 2>err || { cat err; bad "export of a truncated recording exited non-zero"; }
grep -q '^ffteleop export: warning: cut\.rec: truncated at byte [0-9]* (.*): exported the [0-9]* records' err ||
  bad "no truncation warning: $(cat err)"
[ "$(grep -c 'warning' err)" -eq 1 ] || bad "the warning is not printed once: $(cat err)"
"$COUNT" slave=cut.rec >cut.json || bad "count_records on the truncated recording"
read_back cut.mcap cut.json cutcsv

# ------------------------------------------------------------------ errors
expect_error() {  # WHAT PATTERN COMMAND...
  what=$1; pattern=$2; shift 2
  if "$@" >eout 2>eerr; then bad "$what: exit 0"; return; fi
  [ "$(wc -l <eerr)" -eq 1 ] || bad "$what: not one line on stderr: $(cat eerr)"
  grep -q "$pattern" eerr || bad "$what: message '$(cat eerr)' lacks '$pattern'"
}
expect_error "missing file" "nope\.rec: cannot open recording: No such file" \
  "$FF" export nope.rec --mcap e1.mcap
[ -e e1.mcap ] || [ -e e1.mcap.tmp ] && bad "missing file: output left behind"
expect_error "not a recording" "scenario\.pbtxt: not an ffteleop recording" \
  "$FF" export rec/tuning/scenario.pbtxt --mcap e2.mcap --csv e2csv
ls e2.mcap e2.mcap.tmp e2csv >/dev/null 2>&1 && bad "not a recording: output left behind"
expect_error "unwritable MCAP" "x\.mcap\.tmp: cannot create: Not a directory" \
  "$FF" export "$M" --mcap "$M/x.mcap"
expect_error "unwritable CSV folder" "sub: cannot create the folder: Not a directory" \
  "$FF" export "$M" --csv "$M/sub"
expect_error "no output" "no output chosen" "$FF" export "$M"
expect_error "no recording" "no recordings given" "$FF" export --mcap e3.mcap
[ -e e3.mcap ] && bad "no recording: output left behind"
# A full disk mid-file: /dev/full behind the .tmp name fails every write.
if [ -w /dev/full ]; then
  ln -s /dev/full full.mcap.tmp
  expect_error "full disk" "full\.mcap\.tmp: write failed: No space left on device" \
    "$FF" export "$M" "$S" --mcap full.mcap
  [ -e full.mcap ] && bad "full disk: full.mcap left behind"
  [ -e full.mcap.tmp ] && bad "full disk: full.mcap.tmp left behind"
fi
"$FF" export --help >help.out 2>&1 || bad "--help exit"
grep -q -- '--mcap' help.out || bad "--help lacks --mcap"
"$FF" --help | grep -q '^  export ' || bad "ffteleop --help lacks export"

if [ "$fail" -ne 0 ]; then exit 1; fi
if [ "$node_ok" -eq 0 ]; then
  echo "################################################################"
  echo "SKIP: the MCAP files were NOT read back with @mcap/core: $why"
  echo "################################################################"
  exit 77
fi
echo "export: all checks passed"
