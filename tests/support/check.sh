# Sourced by the integration test scripts (POSIX sh).
# check DESCRIPTION COMMAND...: runs COMMAND, prints "ok   DESCRIPTION" or
# "FAIL DESCRIPTION" and sets fail=1. Returns COMMAND's status, so that
# `check ... || show-the-log` prints diagnostics only on failure.
fail=0
check() {
  what=$1
  shift
  if "$@"; then
    echo "ok   $what"
  else
    echo "FAIL $what"
    fail=1
    return 1
  fi
}
