#!/bin/sh
# rerun_on_stall.sh [OPTIONS] -- TEST_COMMAND...
#
# Runs one live gtest case (ctest puts this script in front of each, see
# tests/support/CMakeLists.txt and docs/testing.md) and decides its verdict
# from evidence:
# - it passes: passed;
# - it fails and its recordings show a stall of a 1 kHz loop (stall_evidence
#   finds one above the threshold): prints "RERUN: ...", appends a line to the
#   log, and runs it once more; the rerun's result is the case's result;
# - it fails and they show none: failed at once, "not rerun".
# Each attempt runs with a fresh, empty TEST_TMPDIR (::testing::TempDir()),
# so the recordings judged are that attempt's only. The directory is removed
# when the attempt passes and kept when it fails.
#
# --gtest_list_tests (gtest_discover_tests) and --help pass through untouched.
#
# Options:
#   --evidence EXE        the stall_evidence tool (required to rerun)
#   --log FILE            where each rerun's summary line is appended
#   --tmp DIR             where attempts' TEST_TMPDIRs are made (${TMPDIR:-/tmp})
#   --attempt-timeout S   kills an attempt (and its process group) after S s; 0: none
#   --threshold-ms MS     stall threshold passed to stall_evidence (20)
set -u

evidence=
log=
tmp_base=${TMPDIR:-/tmp}
attempt_timeout=0
threshold_ms=20
while [ $# -gt 0 ]; do
  case $1 in
    --evidence) evidence=$2; shift 2 ;;
    --log) log=$2; shift 2 ;;
    --tmp) tmp_base=$2; shift 2 ;;
    --attempt-timeout) attempt_timeout=$2; shift 2 ;;
    --threshold-ms) threshold_ms=$2; shift 2 ;;
    --) shift; break ;;
    *) echo "rerun_on_stall: unknown option $1" >&2; exit 2 ;;
  esac
done
if [ $# -eq 0 ]; then
  echo "usage: rerun_on_stall.sh [--evidence EXE] [--log FILE] [--tmp DIR] [--attempt-timeout S] [--threshold-ms MS] -- COMMAND..." >&2
  exit 2
fi

name=
for arg in "$@"; do
  case $arg in
    --gtest_list_tests | --gtest_list_tests=* | --help | -h | -\?) exec "$@" ;;
    --gtest_filter=*) name=${arg#--gtest_filter=} ;;
  esac
done
[ -n "$name" ] || name=$(basename "$1")
safe_name=$(printf '%s' "$name" | tr -c 'A-Za-z0-9._-' '_')

mkdir -p "$tmp_base" || exit 2
if [ -n "$log" ]; then mkdir -p "$(dirname "$log")" || exit 2; fi

# attempt N: runs the command with a fresh TEST_TMPDIR (left in $dir), sets $rc.
attempt() {
  n=$1
  shift
  dir=$(mktemp -d "$tmp_base/$safe_name.$n.XXXXXX") || exit 2
  if [ "$attempt_timeout" -gt 0 ] 2>/dev/null; then
    # timeout(1) runs the case in a process group of its own and signals the
    # whole group, so the processes the case started go with it.
    TEST_TMPDIR=$dir timeout --kill-after=10 "$attempt_timeout" "$@"
    rc=$?
    if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
      echo "rerun_on_stall: $name: attempt $n timed out after $attempt_timeout s"
    fi
  else
    TEST_TMPDIR=$dir "$@"
    rc=$?
  fi
}

# The stall lines of $1's recordings in $stalls; status 0 if there are any.
find_evidence() {
  if [ -z "$evidence" ] || [ ! -x "$evidence" ]; then
    echo "rerun_on_stall: no stall_evidence tool (--evidence '$evidence')"
    return 1
  fi
  report=$("$evidence" --threshold-ms "$threshold_ms" "$1" 2>&1)
  erc=$?
  stalls=$(printf '%s\n' "$report" | sed -n 's/^stall: //p')
  if [ "$erc" -eq 0 ] && [ -n "$stalls" ]; then return 0; fi
  if [ "$erc" -gt 1 ]; then echo "rerun_on_stall: stall_evidence failed ($erc):"; fi
  printf '%s\n' "$report" | sed 's/^/  /'
  return 1
}

log_line() {
  if [ -n "$log" ]; then printf '%s\n' "$1" >>"$log"; fi
}

attempt 1 "$@"
if [ "$rc" -eq 0 ]; then
  rm -rf "$dir"
  exit 0
fi
first_dir=$dir
first_rc=$rc

echo
if ! find_evidence "$first_dir"; then
  echo "rerun_on_stall: $name failed (exit $first_rc); no stall in the recordings: not rerun."
  echo "rerun_on_stall: its recordings and logs are in $first_dir"
  exit "$first_rc"
fi

count=$(printf '%s\n' "$stalls" | wc -l)
first_stall=$(printf '%s\n' "$stalls" | head -n 1)
more=
if [ "$count" -gt 1 ]; then more=" (and $((count - 1)) more)"; fi
echo "================================================================================"
echo "RERUN: $name failed (exit $first_rc) while its recordings show a stall:"
printf '%s\n' "$stalls" | sed 's/^/  /'
echo "Its recordings and logs are kept in $first_dir."
echo "Running it once more, with a new TEST_TMPDIR; the rerun's result is the test's result."
echo "================================================================================"
echo

attempt 2 "$@"
echo
if [ "$rc" -eq 0 ]; then
  verdict="the rerun passed"
  rm -rf "$dir"
else
  verdict="the rerun failed too (exit $rc; kept in $dir): a failure"
  if find_evidence "$dir" >/dev/null; then
    echo "(for information: the rerun's recordings show a stall too:"
    printf '%s\n' "$stalls" | sed 's/^/  /'
    echo ")"
  fi
fi
echo "RERUN: $name: $verdict."
log_line "RERUN: $name failed while its recordings show a stall: $first_stall$more; $verdict (first attempt kept in $first_dir)"
exit "$rc"
