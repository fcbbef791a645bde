#!/usr/bin/env bash
# covey's radio against ns-3 3.37 on MODEL.md §8c's 50-broadcaster layout (tests/ns3/disk50.toml),
# both on this machine in one run: their wall-clock times and the ratio (issue 46: covey at least
# 20× faster), and the delivery ratios. Needs a release build and libns3-dev:
#   cargo build --release && bash scripts/bench-network.sh
set -euo pipefail
cd "$(dirname "$0")/.."
covey=target/release/covey
layout=tests/ns3/disk50.toml
bash scripts/ns3-reference.sh --build
delivery() { awk -F, 'NR > 1 { s += $4; r += $5 } END { printf "%.3f", r / s }' "$1"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$covey" network "$layout" --ns3-input > "$tmp/ns3-input"
t0=$(date +%s.%N)
"$covey" network "$layout" > "$tmp/covey.csv"
t1=$(date +%s.%N)
target/ns3-reference < "$tmp/ns3-input" > "$tmp/ns3.csv"
t2=$(date +%s.%N)
awk -v a="$t0" -v b="$t1" -v c="$t2" -v d="$(delivery "$tmp/covey.csv")" -v e="$(delivery "$tmp/ns3.csv")" 'BEGIN {
  printf "50 broadcasters, 10 s of traffic: covey %.2f s (delivery %s), ns-3 %.2f s (delivery %s): covey %.1fx faster\n", b - a, d, c - b, e, (c - b) / (b - a)
}'
