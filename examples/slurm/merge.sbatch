#!/bin/bash
# Puts the slices of a covey study together once every array task is done: submit it with
# `--dependency=afterok:<array job id>` (submit.sh does). It writes the study's final outputs
# into COVEY_OUT, byte for byte what the unsharded study writes. A slice that did not finish makes
# it fail, naming the missing shard indices; run those (`--shard K/N` into the same folder
# resumes) and merge again.
#
# Environment: COVEY_OUT (the shared output folder, required), COVEY_BIN (default `covey`).
#SBATCH --job-name=covey-merge
#SBATCH --open-mode=append
set -euo pipefail
: "${COVEY_OUT:?set COVEY_OUT to the shared output folder}"
exec "${COVEY_BIN:-covey}" study merge "$COVEY_OUT" --out "$COVEY_OUT" --threads "${SLURM_CPUS_PER_TASK:-1}"
