#!/bin/bash
# Submits a covey study as a Slurm job array of N slices and its merge, which waits for every
# slice (afterok), and prints both job ids.
#
#   examples/slurm/submit.sh STUDY OUT N [STUDY OPTIONS...]
#   examples/slurm/submit.sh collisions /shared/results/collisions 16 --sweep sweep.toml
#
# OUT must be on a filesystem every node shares; covey must be on every node's PATH (or set
# COVEY_BIN). SBATCH_ARGS adds options to both submissions (e.g. "--partition=long
# --cpus-per-task=8"); --no-merge (first) submits the array alone. Job logs go to OUT/logs/.
# The last line is machine-readable: `array=<id> merge=<id>` (merge=none with --no-merge).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
merge=1
if [ "${1:-}" = "--no-merge" ]; then
  merge=0
  shift
fi
if [ "$#" -lt 3 ]; then
  sed -n '2,11p' "$0" >&2
  exit 2
fi
study="$1" out="$2" n="$3"
shift 3
case "$n" in
  '' | *[!0-9]* | 0) echo "submit.sh: N must be a whole number ≥ 1, got '$n'" >&2; exit 2 ;;
esac
command -v sbatch >/dev/null || { echo "submit.sh: sbatch not found (is this a Slurm login node?)" >&2; exit 1; }
mkdir -p "$out/logs"
out="$(cd "$out" && pwd)"
export COVEY_STUDY="$study" COVEY_OUT="$out" COVEY_ARGS="$*" COVEY_SHARDS="$n"
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array="1-$n" --export=ALL \
  --output="$out/logs/%x-%A_%a.out" "$here/sweep.sbatch")
array="${array%%;*}"
echo "submitted the array job $array: $n slices of covey study $study into $out"
if [ "$merge" = 1 ]; then
  # shellcheck disable=SC2086
  merged=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    --export=ALL --output="$out/logs/%x-%j.out" "$here/merge.sbatch")
  merged="${merged%%;*}"
  echo "submitted the merge job $merged, after every slice of $array succeeds"
else
  merged=none
fi
echo "array=$array merge=$merged"
