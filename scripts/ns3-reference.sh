#!/usr/bin/env bash
# Builds the ns-3 reference of covey's radio (tests/ns3/reference.cc, MODEL.md §8c) into
# target/ns3-reference, installing Debian's libns3-dev (ns-3 3.37) when it is missing and this
# runs as root; then runs it on stdin (`scripts/ns3-reference.sh < layout.txt`), unless given
# `--build` (tests/network_ns3.rs builds it so).
# Its .pc files are broken, so the libraries are named.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -e /usr/include/ns3/wifi-module.h ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q libns3-dev >/dev/null
  else
    echo "scripts/ns3-reference.sh: needs ns-3 3.37: sudo apt-get install -y libns3-dev" >&2
    exit 1
  fi
fi
mkdir -p target
if [ ! -x target/ns3-reference ] || [ tests/ns3/reference.cc -nt target/ns3-reference ]; then
  g++ -O2 -std=c++17 tests/ns3/reference.cc -o target/ns3-reference \
    -lns3-core -lns3-network -lns3-internet -lns3-wifi -lns3-mobility -lns3-propagation
fi
if [ "${1:-}" != "--build" ]; then
  exec target/ns3-reference
fi
