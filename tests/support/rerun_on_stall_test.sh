#!/bin/sh
# rerun_on_stall_test.sh WRAPPER STALL_EVIDENCE WRITER FAKE: the live tests'
# rerun rule (docs/testing.md) on a fake gtest case (fake_live_case.sh) whose
# recordings are written by write_test_recording:
# - fails once with a stall in its recordings: rerun, passes, logged;
# - fails with no stall, a stall at or under the threshold, no recordings or
#   an unreadable one, or a stall the test caused itself: fails at once;
# - fails twice with a stall: fails after one rerun;
# - a recording cut short still gives its evidence; an attempt that hangs
#   is killed at --attempt-timeout, judged, and rerun;
# - --gtest_list_tests passes through; a passing case leaves no directory.
# Also stall_evidence's exit status and lines on those recordings.
set -u
wrapper=$1
evidence=$2
writer=$3
fake=$4
. "$(dirname "$0")/check.sh"

work=$(mktemp -d "${TMPDIR:-/tmp}/rerun_on_stall_test.XXXXXX")
trap 'rm -rf "$work"' EXIT

# run MODE [EXTRA_WRAPPER_OPTIONS...]: the wrapper on the fake case; sets
# $rc, $out (its output), $attempts, $log (the rerun log) and $tmp.
run() {
  mode=$1
  shift
  case_dir=$work/$mode
  rm -rf "$case_dir"
  mkdir -p "$case_dir"
  tmp=$case_dir/tmp
  log=$case_dir/reruns.log
  out=$("$wrapper" --evidence "$evidence" --log "$log" --tmp "$tmp" "$@" -- \
    "$fake" "$writer" "$case_dir/state" "$mode" --gtest_filter=Fake.Case 2>&1)
  rc=$?
  attempts=$(cat "$case_dir/state" 2>/dev/null || echo 0)
  printf '%s\n' "$out" >"$case_dir/out"
  echo "--- $mode: exit $rc, $attempts attempt(s)"
}
is() { [ "$rc" -eq "$1" ] && [ "$attempts" -eq "$2" ]; }  # is EXIT ATTEMPTS
has() { printf '%s\n' "$out" | grep -qF -- "$1"; }
logged() { [ -s "$log" ] && grep -qF -- "$1" "$log"; }
no_log() { [ ! -s "$log" ]; }
dirs_left() { find "$tmp" -mindepth 1 -maxdepth 1 -type d | wc -l; }
show() { printf '%s\n' "$out" | sed 's/^/    | /'; }

run pass
check "pass: passes" [ "$rc" -eq 0 ] || show
check "pass: one attempt" [ "$attempts" -eq 1 ]
check "pass: its TEST_TMPDIR is removed" [ "$(dirs_left)" -eq 0 ]
check "pass: nothing logged" no_log

run fail-once-stall
check "fail-once-stall: passes on the rerun" [ "$rc" -eq 0 ] || show
check "fail-once-stall: two attempts" [ "$attempts" -eq 2 ]
check "fail-once-stall: says RERUN with the stall" \
  has "RERUN: Fake.Case failed (exit 1) while its recordings show a stall:" || show
check "fail-once-stall: names the recording, the process and the length" \
  has "slave.rec: slave pid " || show
check "fail-once-stall: stall of 35 ms" has "stall of 35.0 ms" || show
check "fail-once-stall: says the rerun passed" has "RERUN: Fake.Case: the rerun passed." || show
check "fail-once-stall: logged" logged "RERUN: Fake.Case failed while its recordings show a stall: "
check "fail-once-stall: log says the rerun passed" logged "the rerun passed"
check "fail-once-stall: the log has one line" [ "$(wc -l <"$log")" -eq 1 ]
check "fail-once-stall: each attempt had its own TEST_TMPDIR" \
  [ "$(sort -u "$case_dir/state.dirs" | wc -l)" -eq 2 ]
check "fail-once-stall: the failed attempt's directory is kept, the passed one's removed" \
  [ "$(dirs_left)" -eq 1 ]
check "fail-once-stall: the kept one is the first" \
  [ -d "$(head -n 1 "$case_dir/state.dirs")" ]

run fail-no-stall
check "fail-no-stall: fails" [ "$rc" -eq 1 ] || show
check "fail-no-stall: at once" [ "$attempts" -eq 1 ]
check "fail-no-stall: says not rerun" has "no stall in the recordings: not rerun" || show
check "fail-no-stall: no RERUN" sh -c '! grep -q "^RERUN" "$1"' sh "$case_dir/out"
check "fail-no-stall: nothing logged" no_log
check "fail-no-stall: its directory is kept" [ "$(dirs_left)" -eq 1 ]

run fail-short-stall
check "fail-short-stall (15 ms): fails at once" is 1 1 || show
run fail-short-stall --threshold-ms 10
check "fail-short-stall with --threshold-ms 10: rerun" [ "$attempts" -eq 2 ] || show

run fail-twice-stall
check "fail-twice-stall: fails" [ "$rc" -eq 1 ] || show
check "fail-twice-stall: after exactly one rerun" [ "$attempts" -eq 2 ]
check "fail-twice-stall: says RERUN" has "RERUN: Fake.Case failed (exit 1) while its recordings show a stall:"
check "fail-twice-stall: says the rerun failed" has "RERUN: Fake.Case: the rerun failed too" || show
check "fail-twice-stall: logged as failed" logged "the rerun failed too"
check "fail-twice-stall: both directories kept" [ "$(dirs_left)" -eq 2 ]

run fail-no-recordings
check "fail-no-recordings: fails at once" is 1 1 || show
check "fail-no-recordings: not rerun" has "not rerun"

run unreadable
check "unreadable: fails at once" is 1 1 || show
check "unreadable: reports the recording" has "unreadable: " || show

run injected
check "injected: a pause the test caused is not evidence" is 1 1 || show
check "injected: says so" has "overlaps a pause the test caused: not evidence" || show

run cut-stall
check "cut-stall: a cut recording's stall is evidence" is 0 2 || show
check "cut-stall: rerun logged" logged "RERUN: Fake.Case"

run hang-once-stall --attempt-timeout 3
check "hang-once-stall: timed out" has "attempt 1 timed out after 3 s" || show
check "hang-once-stall: rerun and passed" is 0 2 || show
sleeper=$(cat "$work/hang-once-stall/state.sleeper" 2>/dev/null || echo)
# Gone, or a zombie waiting for init to reap it.
gone() { [ -n "$1" ] && { [ ! -r "/proc/$1/stat" ] || grep -q ') Z ' "/proc/$1/stat"; }; }
check "hang-once-stall: the hung attempt's children were killed" gone "$sleeper"

# Discovery: gtest_discover_tests runs the wrapper with --gtest_list_tests.
list=$("$wrapper" --evidence "$evidence" --log "$work/list.log" --tmp "$work/list-tmp" -- \
  "$fake" "$writer" "$work/list-state" pass --gtest_list_tests)
check "--gtest_list_tests passes through" [ "$list" = "$(printf 'Fake.\n  Case')" ]
check "--gtest_list_tests runs no case" [ ! -e "$work/list-state" ]
check "--gtest_list_tests makes no directory" [ ! -e "$work/list-tmp" ]

# stall_evidence itself on these recordings.
"$evidence" "$work/fail-twice-stall/tmp" >"$work/ev.out" 2>&1
check "stall_evidence: 0 with evidence" [ $? -eq 0 ]
check "stall_evidence: one line per stall (two attempts)" [ "$(grep -c '^stall: ' "$work/ev.out")" -eq 2 ]
check "stall_evidence: 35 ms no longer counts at --threshold-ms 40" \
  sh -c '"$1" --threshold-ms 40 "$2" >/dev/null; [ $? -eq 1 ]' sh "$evidence" "$work/fail-twice-stall/tmp"
"$evidence" "$work/fail-no-stall/tmp" >/dev/null 2>&1
check "stall_evidence: 1 without" [ $? -eq 1 ]
"$evidence" "$work/no-such-dir" >/dev/null 2>&1
check "stall_evidence: 2 for a missing directory" [ $? -eq 2 ]
"$evidence" --threshold-ms x "$work" >/dev/null 2>&1
check "stall_evidence: 2 for a bad threshold" [ $? -eq 2 ]
mkdir -p "$work/bad-pauses"
cp "$(find "$work/fail-twice-stall/tmp" -name slave.rec | head -n 1)" "$work/bad-pauses/"
echo "slave.rec later" >"$work/bad-pauses/injected_pauses.txt"
"$evidence" "$work/bad-pauses" >/dev/null 2>&1
check "stall_evidence: 2 for a bad injected_pauses.txt" [ $? -eq 2 ]

if [ "$fail" -ne 0 ]; then
  echo "rerun_on_stall_test: FAILED (outputs in $work, kept)"
  trap - EXIT
  exit 1
fi
echo "rerun_on_stall_test: all passed"
