#!/usr/bin/env bash
# Compares covey's ports of the 2024 coalition-formation methods (`switch`, `matching`) with the
# reference code they were ported from, houhuawei23/swarm-uav-task-assignment (`solvers/`), on
# the same instances: the baselines study's 50 UAVs × 20 tasks (study seed 1, 20 instances).
# Prints one table (method, completion, wins–losses of covey's port); docs/formation.md, "The
# ports against the reference code", records the numbers and the reference commit.
#
#   scripts/compare-reference.sh PATH_TO_REFERENCE_CHECKOUT [--seeds N]
#
# Without a checkout it says it skipped and why, and exits 0: it needs the network to get the
# reference (git clone https://github.com/houhuawei23/swarm-uav-task-assignment) and Python with
# numpy, scipy, matplotlib and pandas (the reference's requirements.txt), so scripts/test.sh does
# not call it. COVEY_REFERENCE_PYTHON names the interpreter (default python3).
set -euo pipefail
cd "$(dirname "$0")/.."

ref="${1:-}"
skip() {
  echo "scripts/compare-reference.sh: skipped: $1" >&2
  echo "  usage: scripts/compare-reference.sh PATH_TO_REFERENCE_CHECKOUT [--seeds N]" >&2
  echo "  (a checkout of https://github.com/houhuawei23/swarm-uav-task-assignment)" >&2
  exit 0
}
[ -n "$ref" ] || skip "no reference checkout given"
[ -f "$ref/solvers/csci2024.py" ] && [ -f "$ref/solvers/iros2024.py" ] \
  && [ -f "$ref/framework/coalition_manager.py" ] \
  || skip "'$ref' is not a checkout of swarm-uav-task-assignment (no solvers/csci2024.py, solvers/iros2024.py, framework/)"
shift
seeds=20
if [ "${1:-}" = "--seeds" ]; then seeds="$2"; fi

python="${COVEY_REFERENCE_PYTHON:-python3}"
"$python" -c "import numpy, scipy, matplotlib, pandas" 2>/dev/null \
  || skip "$python lacks numpy, scipy, matplotlib or pandas (pip install -r '$ref/requirements.txt', or set COVEY_REFERENCE_PYTHON)"

commit="$(git -C "$ref" rev-parse HEAD 2>/dev/null || echo "unknown (not a git work tree)")"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cargo run --quiet --no-default-features --example compare_reference -- \
  "$out" --seeds "$seeds"
echo
echo "reference commit: $commit"
MPLBACKEND=Agg "$python" scripts/compare_reference.py "$ref" "$out"
