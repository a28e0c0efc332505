#!/usr/bin/env bash
# Installs the heavy benchmark peers the test build does without: PCL (libpcl-dev, for the
# capture benchmark's OrganizedMultiPlaneSegmentation; about 300 Debian packages with VTK and
# Qt). Then: cmake -S . -B build -DHG_WITH_PCL=ON && cmake --build build --target hullgraph_bench
set -euo pipefail
if dpkg-query -W -f='${Status}' libpcl-dev 2>/dev/null | grep -q "install ok installed"; then
  exit 0
fi
SUDO=""
[[ $(id -u) -ne 0 ]] && SUDO=sudo
$SUDO apt-get update -q
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get install -y -q --no-install-recommends libpcl-dev
