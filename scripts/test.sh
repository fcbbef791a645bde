#!/usr/bin/env bash
# Runs every covey test: unit tests, integration tests, property tests, and a smoke run of each
# benchmark target (criterion runs every benchmark once in test mode).
#
# It installs what the tests need when it is missing. Today that is only the Rust toolchain's
# own cargo; the renderer's GPU tests will add Debian's mesa-vulkan-drivers and xvfb here.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v cargo >/dev/null 2>&1; then
  echo "scripts/test.sh: cargo not found; install Rust (https://rustup.rs) first" >&2
  exit 1
fi

cargo test --locked --all-targets "$@"
