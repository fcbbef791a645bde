#!/usr/bin/env bash
# Builds the Python package (python/, PyO3 + maturin) into a virtual environment and runs its
# pytest suite (python/tests) against the `covey` binary that `cargo test` built. Called by
# scripts/test.sh after `cargo test`; COVEY_SKIP_PYTHON_TESTS=1 skips it there, explicitly.
#
# Needs CPython >= 3.10 with venv and pip. When venv is missing it asks scripts/system-deps.sh
# (group python), which installs python3-venv as root on Debian and otherwise says how. The environment lives in
# target/python-venv and is reused; the wheel is built in the dev profile (dependencies optimised,
# as for the tests), sharing target/ with cargo.
set -euo pipefail
cd "$(dirname "$0")/.."

python=""
for p in python3 python3.13 python3.12 python3.11 python3.10 python; do
  if command -v "$p" >/dev/null 2>&1 &&
     "$p" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 10) else 1)' 2>/dev/null; then
    python="$p"
    break
  fi
done
if [ -z "$python" ]; then
  echo "scripts/test-python.sh: the Python tests need CPython >= 3.10 with venv and pip:" >&2
  echo "  sudo apt-get install -y python3 python3-venv python3-pip" >&2
  echo "  (or run scripts/test.sh with COVEY_SKIP_PYTHON_TESTS=1 to skip them explicitly)" >&2
  exit 1
fi
if ! "$python" -c 'import venv, ensurepip' >/dev/null 2>&1; then
  # python3-venv: scripts/system-deps.sh installs it as root on Debian, or says how.
  bash scripts/system-deps.sh python || exit 1
  if ! "$python" -c 'import venv, ensurepip' >/dev/null 2>&1; then
    echo "scripts/test-python.sh: $python has no venv/ensurepip: sudo apt-get install -y python3-venv" >&2
    exit 1
  fi
fi

venv=target/python-venv
if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
fi
export PATH="$PWD/$venv/bin:$PATH"
python -m pip install -q --disable-pip-version-check -r python/requirements-test.txt

bin=target/debug/covey
[ -x "$bin" ] || cargo build --locked --bin covey
echo "scripts/test-python.sh: building the wheel (maturin, dev profile)" >&2
MATURIN_PEP517_ARGS="--profile dev --locked --features render,bound" \
  python -m pip install -q --disable-pip-version-check --no-build-isolation --no-deps \
  --force-reinstall ./python
# From the repository root, so `import covey` is the installed package, not python/covey.
COVEY_BIN="$PWD/$bin" python -m pytest -q -p no:cacheprovider python/tests
# The docs' calls type-check under `mypy --strict` and pyright against the installed package,
# and run.
python -m mypy --strict --no-incremental python/examples/typed_calls.py
python -m pyright python/examples/typed_calls.py
python python/examples/typed_calls.py >/dev/null
echo "scripts/test-python.sh: python/examples/typed_calls.py passes mypy --strict and pyright, and runs" >&2

# A built wheel installs into a clean venv with no Rust on its path and runs the example
# (scripts/build-wheels.sh; COVEY_SKIP_WHEEL_TEST=1 skips it explicitly).
if [ "${COVEY_SKIP_WHEEL_TEST:-}" = "1" ]; then
  echo "scripts/test-python.sh: COVEY_SKIP_WHEEL_TEST=1: the wheel install test is skipped on request" >&2
else
  echo "scripts/test-python.sh: building a wheel and installing it into a clean venv" >&2
  PYTHON=python bash scripts/build-wheels.sh >/dev/null
  wheel=$(ls target/wheels/covey-*.whl)
  clean=target/wheel-venv
  rm -rf "$clean"
  "$python" -m venv "$clean"
  "$clean/bin/pip" install -q --disable-pip-version-check --no-index "$wheel"
  size=$(stat -c %s "$clean"/lib/python3*/site-packages/covey/_native*.so)
  echo "scripts/test-python.sh: $(basename "$wheel") installed; _native is $((size / 1000000)) MB" >&2
  (cd "$clean" && env -i PATH=/usr/bin:/bin HOME="$HOME" ./bin/python "$OLDPWD/python/examples/greedy_coverage.py" >/dev/null)
  echo "scripts/test-python.sh: the example ran from the installed wheel" >&2
fi

