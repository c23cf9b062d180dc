#!/bin/sh
# fake_live_case.sh WRITER STATE MODE [GTEST_ARGS...]: a stand-in for one live
# gtest case, for rerun_on_stall_test.sh. Like LiveFixture it writes its
# recordings under $TEST_TMPDIR (which must be set, and empty), and how it
# ends depends on MODE and on the attempt (counted in the file STATE; the
# TEST_TMPDIR of each attempt is appended to STATE.dirs). WRITER is
# write_test_recording. --gtest_list_tests lists the one case, Fake.Case.
set -u
writer=$1
state=$2
mode=$3
shift 3
for arg in "$@"; do
  case $arg in
    --gtest_list_tests) printf 'Fake.\n  Case\n'; exit 0 ;;
  esac
done
n=$(($(cat "$state" 2>/dev/null || echo 0) + 1))
echo "$n" >"$state"
if [ -z "${TEST_TMPDIR:-}" ] || [ ! -d "$TEST_TMPDIR" ]; then
  echo "fake: no TEST_TMPDIR"
  exit 3
fi
if [ -n "$(ls -A "$TEST_TMPDIR")" ]; then
  echo "fake: TEST_TMPDIR $TEST_TMPDIR is not empty"
  exit 3
fi
echo "$TEST_TMPDIR" >>"$state.dirs"
dir=$TEST_TMPDIR/ffteleop_fake_$$_Case
mkdir -p "$dir"

# record STALL_MS: a slave recording stalling STALL_MS halfway (0: none) and a steady master one.
record() {
  "$writer" "$dir/slave.rec" slave 300 "$1" && "$writer" "$dir/master.rec" master 300
}
fail() {
  echo "[  FAILED  ] Fake.Case (attempt $n, mode $mode)"
  exit 1
}
echo "[ RUN      ] Fake.Case (attempt $n)"
case $mode in
  pass) record 0 && exit 0 ;;
  fail-once-stall) if [ "$n" -eq 1 ]; then record 35; fail; else record 0 && exit 0; fi ;;
  fail-no-stall) record 0; fail ;;
  fail-short-stall) record 15; fail ;;
  fail-twice-stall) record 35; fail ;;
  fail-no-recordings) fail ;;
  unreadable) printf 'not a recording' >"$dir/slave.rec"; fail ;;
  cut-stall)
    # Killed mid-write: the last record is cut; the stall before it still reads.
    if [ "$n" -eq 1 ]; then
      record 35
      size=$(stat -c %s "$dir/slave.rec")
      head -c $((size - 5)) "$dir/slave.rec" >"$dir/cut" && mv "$dir/cut" "$dir/slave.rec"
      fail
    else
      record 0 && exit 0
    fi
    ;;
  injected)
    # The stall is a pause the test caused itself: not evidence.
    record 35
    echo "slave.rec 0 9000000000000000000 SIGSTOP slave (fake)" >"$dir/injected_pauses.txt"
    fail
    ;;
  hang-once-stall)
    if [ "$n" -eq 1 ]; then
      record 35
      sleep 60 &
      echo $! >"$state.sleeper"
      wait
      fail
    else
      record 0 && exit 0
    fi
    ;;
  *) echo "fake: unknown mode $mode"; exit 3 ;;
esac
echo "fake: could not write recordings"
exit 3
