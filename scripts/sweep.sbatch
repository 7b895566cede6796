#!/usr/bin/env bash
# A softleg sweep as a Slurm job array: each array task runs one shard of the grid into its own
# directory; a last step merges them.
#
#   sbatch --array=0-7 scripts/sweep.sbatch scenarios/sweep_payload_pressure.toml out/sweep
#   # when every task is done:
#   softleg sweep-merge out/sweep/shard_* --out out/sweep/all
#
# SLURM_ARRAY_TASK_COUNT is the number of tasks in --array (8 above). Each task uses the cores
# Slurm gives it (--cpus-per-task). A task that is killed or preempted can be resubmitted: it
# skips the runs whose rows are already in its results.csv.
#SBATCH --job-name=softleg-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=00:30:00
#SBATCH --output=softleg-sweep-%A_%a.log
set -euo pipefail

sweep_file=${1:?usage: sbatch --array=0-(N-1) scripts/sweep.sbatch SWEEP.toml OUT_DIR}
out=${2:?usage: sbatch --array=0-(N-1) scripts/sweep.sbatch SWEEP.toml OUT_DIR}
shard="${SLURM_ARRAY_TASK_ID:?not in a Slurm job array}/${SLURM_ARRAY_TASK_COUNT:?}"

softleg sweep "$sweep_file" --out "$out/shard_${SLURM_ARRAY_TASK_ID}" \
    --shard "$shard" --threads "${SLURM_CPUS_PER_TASK:-0}"
