#!/bin/sh
# `cmake --install` (issue #6): the layout, and that the installed programs
# find their profiles, scripts and experiment files without the source tree:
# an installed `ffteleop run --no-netem` of a 1 s scenario (master and slave
# from <prefix>/bin, profiles from <prefix>/share/ffteleop/dds) and an installed
# `ffteleop sweep --list`. The systemd units point at the installed programs.
# Usage: install_test.sh BUILD_DIR DOMAIN
set -u
BUILD=$1
DOMAIN=${2:-80}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT INT TERM
. "$(dirname "$0")/../support/check.sh"
P="$TMP/prefix"
cmake --install "$BUILD" --prefix "$P" >"$TMP/install.log" 2>&1
check "cmake --install exits 0" [ $? -eq 0 ] || tail -5 "$TMP/install.log"
for f in bin/ffteleop bin/ffteleop-master bin/ffteleop-slave bin/ffteleop-netem \
  share/ffteleop/dds/ffteleop_profiles.xml share/ffteleop/plot_figures.py \
  share/ffteleop/plot_sweep.py share/ffteleop/markdown_to_html.py \
  share/ffteleop/experiments/paper.pbtxt share/ffteleop/experiments/delay-sweep.pbtxt \
  share/ffteleop/security/make-pki.sh lib/systemd/system/ffteleop-slave@.service \
  lib/systemd/system/ffteleop-master@.service lib/systemd/system/ffteleop-netem@.service \
  etc/ffteleop/slave.env.example share/doc/ffteleop/README.md; do
  check "installed $f" [ -s "$P/$f" ]
done
check "the slave unit runs the installed slave with its environment file" \
  sh -c "grep -q 'exec $P/bin/ffteleop-slave' '$P/lib/systemd/system/ffteleop-slave@.service' &&
         grep -q 'EnvironmentFile=$P/etc/ffteleop/slave-%i.env' '$P/lib/systemd/system/ffteleop-slave@.service'"
if command -v systemd-analyze >/dev/null; then
  for role in slave master netem; do
    verify_clean() { [ -z "$(systemd-analyze verify "$1" 2>&1)" ]; }
    check "systemd-analyze verify ffteleop-$role@.service: no complaint" \
      verify_clean "$P/lib/systemd/system/ffteleop-$role@.service"
  done
fi
# From a directory without the source tree, the source path unreachable.
cd "$TMP" || exit 1
"$P/bin/ffteleop" sweep "$P/share/ffteleop/experiments/delay-sweep.pbtxt" --list >"$TMP/list" 2>&1
check "installed ffteleop sweep --list: 153 points" [ "$(wc -l <"$TMP/list")" -eq 153 ]
"$P/bin/ffteleop" run --no-netem --controller direct --set simulation.duration_s=1 \
  --domain "$DOMAIN" --out "$TMP/run" >"$TMP/run.log" 2>&1
check "installed ffteleop run (master and slave over DDS) exits 0" [ $? -eq 0 ] || tail -5 "$TMP/run.log"
check "installed run wrote its report with figures" \
  sh -c "[ -s '$TMP/run/report.md' ] && ls '$TMP/run/'*.png >/dev/null 2>&1 || ls '$TMP/run/figures/'*.png >/dev/null 2>&1"
[ $fail -eq 0 ] && echo "all install checks passed"
exit $fail
