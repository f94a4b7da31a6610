#!/bin/bash
# Joins the shards of render-shards.sbatch into the image, byte-identical
# to `texl render` of the same arguments on one machine:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID deploy/slurm/merge.sbatch SHARD_DIR OUTPUT.png|exr
#
# afterok: the merge runs only once every array task succeeded. `texl merge`
# still checks the shards (all of one render, each once, none damaged) and
# exits 1 naming the file at fault.
#SBATCH --job-name=texl-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=texl-merge-%j.log
set -euo pipefail
shard_dir=${1:?usage: sbatch merge.sbatch SHARD_DIR OUTPUT}
output=${2:?usage: sbatch merge.sbatch SHARD_DIR OUTPUT}
exec "${TEXL:-texl}" merge "$shard_dir" -o "$output"
