#!/bin/sh
# Installs every Debian 12 package ffteleop needs to build, test and plot.
# Idempotent: does nothing (not even `apt-get update`) when all are present.
set -eu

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
"

missing=""
for p in $PACKAGES; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done

if [ -z "$missing" ]; then
  echo "install-deps: all packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing$missing"
$SUDO apt-get update -qq
# shellcheck disable=SC2086
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
