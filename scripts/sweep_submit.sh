#!/usr/bin/env bash
# Submits a softleg sweep to Slurm in one go: a job array of N shards (scripts/sweep.sbatch, one
# shard of the grid per task) and a merge job that Slurm starts once every task has succeeded
# (--dependency=afterok). Extra arguments go to both sbatch calls (a partition, an account,
# --cpus-per-task, ...). softleg must be on the PATH the jobs inherit.
#
#   bash scripts/sweep_submit.sh SWEEP.toml OUT_DIR N [SBATCH_OPTION...]
#
# The merged table is OUT_DIR/all/results.csv; each task's log is OUT_DIR/logs/shard_K.log and
# the merge's OUT_DIR/logs/merge.log.
set -euo pipefail
usage="usage: bash scripts/sweep_submit.sh SWEEP.toml OUT_DIR N [SBATCH_OPTION...]"
here=$(dirname "$0")
sweep=${1:?$usage}
out=${2:?$usage}
shards=${3:?$usage}
shift 3
case "$shards" in
    ''|*[!0-9]*|0) echo "N must be a whole number of shards, at least 1 (got '$shards')" >&2; exit 2 ;;
esac
mkdir -p "$out/logs"
array=$(sbatch --parsable --array="0-$((shards - 1))" --output="$out/logs/shard_%a.log" "$@" \
    "$here/sweep.sbatch" "$sweep" "$out")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --job-name=softleg-merge \
    --output="$out/logs/merge.log" "$@" \
    --wrap "softleg sweep-merge '$out'/shard_* --out '$out/all'")
echo "array job $array: $shards shards of $sweep into $out/shard_*"
echo "merge job ${merge%%;*}: after every shard succeeds, into $out/all"
