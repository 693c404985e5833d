#!/usr/bin/env bash
# Slurm array job: one task per shard, then merge. Submit with: sbatch docs/jobs/bake-slurm.sh
#SBATCH --job-name=prtlight-bake
#SBATCH --array=0-15
#SBATCH --cpus-per-task=4
set -euo pipefail
N=16
prtlight bake scene.json --shard "${SLURM_ARRAY_TASK_ID}/${N}" -o "shards/volume.${SLURM_ARRAY_TASK_ID}.vol"
# After the array finishes (e.g. a dependent job: sbatch --dependency=afterok:<jobid> ...):
#   prtlight merge shards/volume.*.vol -o volume.vol
