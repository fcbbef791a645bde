#!/usr/bin/env bash
# Builds covey's Python wheel with maturin into target/wheels/: abi3 (one wheel per platform
# serves CPython >= 3.10), the root Cargo.toml's `wheel` profile (no debug info, stripped), its
# platform tag the manylinux policy this machine's glibc meets (maturin audits it). The wheel
# installs with `pip install target/wheels/covey-*.whl` on a machine without Rust.
#
#   bash scripts/build-wheels.sh                    # without rendering (covey.render raises)
#   COVEY_WHEEL_FEATURES=render bash scripts/build-wheels.sh
#
# For wheels that older Linux distributions accept, build in the manylinux container
# (`docker run --rm -v "$PWD":/io ghcr.io/pyo3/maturin build ...`) or with `--zig`; extra
# arguments are passed to `maturin build`.
set -euo pipefail
cd "$(dirname "$0")/.."

python="${PYTHON:-python3}"
if ! "$python" -m maturin --version >/dev/null 2>&1; then
  echo "scripts/build-wheels.sh: maturin not found for $python: $python -m pip install 'maturin>=1.16,<2'" >&2
  exit 1
fi
args=(build --profile wheel --locked -m python/Cargo.toml --out target/wheels)
if [ -n "${COVEY_WHEEL_FEATURES:-}" ]; then
  args+=(--features "$COVEY_WHEEL_FEATURES")
fi
rm -f target/wheels/covey-*.whl
"$python" -m maturin "${args[@]}" "$@"
ls target/wheels/covey-*.whl
