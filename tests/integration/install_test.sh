#!/bin/sh
# `cmake --install` (issue #6): the layout, and that the installed programs
# find their profiles, scripts and experiment files without the source tree:
# an installed `ffteleop run --no-netem` of a 1 s scenario (master and slave
# from <prefix>/bin, profiles from <prefix>/share/ffteleop/dds) and an installed
# `ffteleop sweep --list`. The systemd units point at the installed programs
# and run them as the ffteleop user, sandboxed.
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
  etc/ffteleop/slave.env.example share/doc/ffteleop/README.md lib/sysusers.d/ffteleop.conf; do
  check "installed $f" [ -s "$P/$f" ]
done
check "the slave unit runs the installed slave with its environment file" \
  sh -c "grep -q 'exec $P/bin/ffteleop-slave' '$P/lib/systemd/system/ffteleop-slave@.service' &&
         grep -q 'EnvironmentFile=$P/etc/ffteleop/slave-%i.env' '$P/lib/systemd/system/ffteleop-slave@.service'"
# The units run as the ffteleop user with systemd's sandboxing (docs/deployment.md).
has() { grep -qx -- "$2" "$P/lib/systemd/system/ffteleop-$1@.service"; }
for role in slave master netem; do
  for line in User=ffteleop NoNewPrivileges=yes ProtectSystem=strict ProtectHome=yes \
    PrivateTmp=yes PrivateDevices=yes ReadWritePaths=/var/lib/ffteleop \
    "CapabilityBoundingSet=CAP_SYS_NICE CAP_IPC_LOCK" "AmbientCapabilities=CAP_SYS_NICE CAP_IPC_LOCK" \
    "RestrictAddressFamilies=AF_INET AF_INET6 AF_UNIX AF_NETLINK" MemoryDenyWriteExecute=yes; do
    check "ffteleop-$role@.service: $line" has "$role" "$line"
  done
done
check "the sysusers.d file creates the ffteleop user" \
  grep -q '^u ffteleop ' "$P/lib/sysusers.d/ffteleop.conf"
check "systemctl reload of netem sends SIGUSR1" has netem 'ExecReload=/bin/kill -USR1 $MAINPID'
if command -v systemd-analyze >/dev/null; then
  for role in slave master netem; do
    verify_clean() { [ -z "$(systemd-analyze verify "$1" 2>&1)" ]; }
    check "systemd-analyze verify ffteleop-$role@.service: no complaint" \
      verify_clean "$P/lib/systemd/system/ffteleop-$role@.service"
    # Exposure on systemd's 0-10 scale (10: no sandbox); --threshold is in tenths.
    exposed_at_most() {
      systemd-analyze security --offline=true --threshold="$1" --no-pager "$2" >"$TMP/security" 2>&1 ||
        { tail -1 "$TMP/security"; return 1; }
    }
    check "systemd-analyze security ffteleop-$role@.service: exposure at most 2.0" \
      exposed_at_most 20 "$P/lib/systemd/system/ffteleop-$role@.service"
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
