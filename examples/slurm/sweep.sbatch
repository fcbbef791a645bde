#!/bin/bash
# One slice of a covey study, as one task of a Slurm job array: task K of N runs
# `covey study STUDY ... --shard K/N` into the shared output folder. Submit with submit.sh, or:
#
#   COVEY_STUDY=collisions COVEY_OUT=/shared/results/collisions \
#   COVEY_ARGS="--sweep sweep.toml" sbatch --array=1-16 --cpus-per-task=8 sweep.sbatch
#
# Environment (exported to the job by sbatch):
#   COVEY_STUDY   the study: collisions, sweep, selfish, optimality, scale, paper   (required)
#   COVEY_OUT     the output folder, on a filesystem every node shares              (required)
#   COVEY_ARGS    the study's own options, e.g. "--sizes 2,4 --replicates 2" or "--sweep f.toml"
#                 (split at spaces: no spaces inside one option's value)
#   COVEY_SHARDS  N, the number of slices (default: the array's task count)
#   COVEY_BIN     the covey binary (default: `covey` on the node's PATH)
# Threads: SLURM_CPUS_PER_TASK (--cpus-per-task), 1 when unset; results do not depend on it.
#
# Requeue-safe: a slice resumes from the run files it already wrote under COVEY_OUT/runs/, so a
# preempted, cancelled-and-requeued or resubmitted task finishes with the same bytes.
#SBATCH --job-name=covey-sweep
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail
: "${COVEY_STUDY:?set COVEY_STUDY to the study (collisions, sweep, ...)}"
: "${COVEY_OUT:?set COVEY_OUT to the shared output folder}"
: "${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=1-N sweep.sbatch}"
shards="${COVEY_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?}}"
threads="${SLURM_CPUS_PER_TASK:-1}"
# shellcheck disable=SC2086 # COVEY_ARGS is a list of options, split on purpose
exec "${COVEY_BIN:-covey}" study "$COVEY_STUDY" ${COVEY_ARGS:-} --out "$COVEY_OUT" \
  --shard "${SLURM_ARRAY_TASK_ID}/${shards}" --threads "$threads" --quiet
