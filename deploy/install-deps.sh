#!/bin/sh
# Installs every Debian 12 package ffteleop needs to build, test and plot,
# then the npm packages of the view's page and of the test clients from their
# committed lock files (docs/view.md, "Tests").
# Idempotent: does nothing (not even `apt-get update`) when all are present,
# and runs `npm ci` in a folder only when its node_modules is missing or was
# not installed from the lock file as it is now.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)

PACKAGES="
  cmake ninja-build g++ pkg-config
  libeigen3-dev
  libboost-dev libboost-program-options-dev libboost-filesystem-dev
  libprotobuf-dev protobuf-compiler
  libgtest-dev libgmock-dev libbenchmark-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  cyclonedds-dev cyclonedds-tools
  python3-matplotlib python3-numpy python3-markdown
  clang libclang-rt-dev clang-format
  chromium
  libnlopt-cxx-dev
  slurm-wlm munge
"
# Node.js and npm for the page's and the test clients' packages: any node on
# PATH will do (20 or later); without npm, Debian's.
if ! command -v npm >/dev/null 2>&1; then PACKAGES="$PACKAGES nodejs npm"; fi

missing=""
for p in $PACKAGES; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done

if [ -z "$missing" ]; then
  echo "install-deps: all packages present"
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "install-deps: installing$missing"
  $SUDO apt-get update -qq
  # shellcheck disable=SC2086
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi

# npm packages, only from the committed lock files (no registry address is
# written in the repository: npm's own configuration says where from). The
# stamp node_modules/.ffteleop-lock-sha is the SHA-256 of the lock file the
# folder was installed from. A folder without the stamp whose installed tree
# (npm's node_modules/.package-lock.json) is the lock's, package for package,
# is stamped without a download.
tree_is_lock() { # DIR
  [ -f "$1/node_modules/.package-lock.json" ] || return 1
  node -e '
    const fs = require("fs");
    const want = JSON.parse(fs.readFileSync(process.argv[1] + "/package-lock.json", "utf8")).packages || {};
    const have = JSON.parse(fs.readFileSync(process.argv[1] + "/node_modules/.package-lock.json", "utf8")).packages || {};
    const keys = Object.keys(want).filter((k) => k !== "");
    const same = keys.length === Object.keys(have).length && keys.every((k) => have[k] &&
      have[k].version === want[k].version && have[k].integrity === want[k].integrity &&
      fs.existsSync(process.argv[1] + "/" + k + "/package.json"));
    process.exit(same ? 0 : 1);' "$1"
}
npm_ci() { # DIR
  lock="$1/package-lock.json"
  stamp="$1/node_modules/.ffteleop-lock-sha"
  sha=$(sha256sum "$lock" | cut -d' ' -f1)
  if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$sha" ]; then
    echo "install-deps: ${1#"$ROOT"/}/node_modules up to date"
    return 0
  fi
  if [ ! -f "$stamp" ] && tree_is_lock "$1"; then
    echo "install-deps: ${1#"$ROOT"/}/node_modules matches its lock file"
  else
    echo "install-deps: npm ci in ${1#"$ROOT"/}"
    (cd "$1" && npm ci --no-audit --no-fund --ignore-scripts)
  fi
  echo "$sha" >"$stamp"
}
for dir in "$ROOT/view/web" "$ROOT/tests/clients"; do
  npm_ci "$dir"
done
