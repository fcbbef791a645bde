#!/usr/bin/env bash
# Runs every covey test: unit tests, integration tests, property tests, the renderer's GPU and
# window snapshot tests, a smoke run of each benchmark target (criterion runs every benchmark
# once in test mode), then the Python package's tests (scripts/test-python.sh: the wheel built
# into a virtual environment, pytest), then examples/slurm/ on a one-node Slurm cluster
# (scripts/test-slurm.sh). COVEY_SKIP_PYTHON_TESTS=1 and COVEY_SKIP_SLURM_TESTS=1 skip those
# explicitly.
#
# What the build and the tests need from the system is in one place, scripts/system-deps.sh
# (cmake and libclang for the bound's MILP solver; mesa-vulkan-drivers, xvfb and ffmpeg for the
# GPU, window and video tests; python3-venv; slurm-wlm and munge): as root on Debian it
# apt-get installs what is missing, otherwise it stops saying what to install.
# COVEY_SKIP_GPU_TESTS=1 skips the GPU tests explicitly instead (and their packages);
# COVEY_SKIP_NS3_TESTS=1 the comparison of covey's radio with ns-3 (libns3-dev).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v cargo >/dev/null 2>&1; then
  echo "scripts/test.sh: cargo not found; install Rust (https://rustup.rs) first" >&2
  exit 1
fi

groups=(build)
[ "${COVEY_SKIP_GPU_TESTS:-}" = "1" ] || groups+=(gpu)
[ "${COVEY_SKIP_PYTHON_TESTS:-}" = "1" ] || groups+=(python)
[ "${COVEY_SKIP_SLURM_TESTS:-}" = "1" ] || groups+=(slurm)
[ "${COVEY_SKIP_NS3_TESTS:-}" = "1" ] || groups+=(ns3)
if ! bash scripts/system-deps.sh "${groups[@]}"; then
  echo "scripts/test.sh: install the packages above, or skip a part explicitly:" >&2
  echo "  COVEY_SKIP_GPU_TESTS=1, COVEY_SKIP_PYTHON_TESTS=1, COVEY_SKIP_SLURM_TESTS=1," >&2
  echo "  COVEY_SKIP_NS3_TESTS=1" >&2
  exit 1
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
