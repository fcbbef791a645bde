#!/usr/bin/env bash
# Runs every covey test: unit tests, integration tests, property tests, the renderer's GPU and
# window snapshot tests, a smoke run of each benchmark target (criterion runs every benchmark
# once in test mode), then the Python package's tests (scripts/test-python.sh: the wheel built
# into a virtual environment, pytest), then examples/slurm/ on a one-node Slurm cluster
# (scripts/test-slurm.sh). COVEY_SKIP_PYTHON_TESTS=1 and COVEY_SKIP_SLURM_TESTS=1 skip those
# explicitly.
#
# It installs what the tests need when it is missing: the GPU tests need a Vulkan driver (Debian's
# mesa-vulkan-drivers: the lavapipe software rasteriser, no GPU needed), the window test needs
# Xvfb (Debian's xvfb) and the MP4/WebM test of `covey render --video` needs Debian's ffmpeg.
# As root they are apt-get installed; otherwise the script stops saying what
# to install. COVEY_SKIP_GPU_TESTS=1 skips the GPU tests explicitly instead.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v cargo >/dev/null 2>&1; then
  echo "scripts/test.sh: cargo not found; install Rust (https://rustup.rs) first" >&2
  exit 1
fi

if [ "${COVEY_SKIP_GPU_TESTS:-}" != "1" ]; then
  missing=()
  if ! ls /usr/share/vulkan/icd.d/*.json >/dev/null 2>&1; then missing+=(mesa-vulkan-drivers); fi
  if ! command -v xvfb-run >/dev/null 2>&1; then missing+=(xvfb); fi
  if ! command -v ffmpeg >/dev/null 2>&1; then missing+=(ffmpeg); fi
  if [ "${#missing[@]}" -gt 0 ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
      echo "scripts/test.sh: installing ${missing[*]}" >&2
      apt-get update -qq
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
    else
      echo "scripts/test.sh: the GPU tests need ${missing[*]}:" >&2
      echo "  sudo apt-get install -y ${missing[*]}" >&2
      echo "  (or run with COVEY_SKIP_GPU_TESTS=1 to skip the GPU tests explicitly)" >&2
      exit 1
    fi
  fi
fi

cargo test --locked --all-targets "$@"

if [ "${COVEY_SKIP_PYTHON_TESTS:-}" = "1" ]; then
  echo "scripts/test.sh: COVEY_SKIP_PYTHON_TESTS=1: the Python tests are skipped on request" >&2
else
  bash scripts/test-python.sh
fi

if [ "${COVEY_SKIP_SLURM_TESTS:-}" = "1" ]; then
  echo "scripts/test.sh: COVEY_SKIP_SLURM_TESTS=1: the Slurm test is skipped on request" >&2
else
  bash scripts/test-slurm.sh
fi
