#!/bin/bash
# One task of a Slurm job array renders one shard of a still:
#
#   sbatch --array=0-7 deploy/slurm/render-shards.sbatch SHARD_DIR TEXL_RENDER_ARGS...
#
# Task K of the N array tasks renders the bands of rows `texl render --shard
# auto/N` gives it (K from SLURM_ARRAY_TASK_ID, N from SLURM_ARRAY_TASK_COUNT)
# into SHARD_DIR/part_K.texlshard, written atomically: a requeued or re-run
# task replaces its own shard only, and a killed one leaves nothing that
# `texl merge` accepts. Indices must count from 0 (--array=0-N-1; a step such
# as 0-15:2 is not a full set of shards). Join them with merge.sbatch
# (submit.sh submits both, the merge with --dependency=afterok).
#
# TEXL names the binary (default: texl on PATH). Every node must see the
# scene, its scripts and images, and SHARD_DIR at the same paths.
#SBATCH --job-name=texl-shard
#SBATCH --cpus-per-task=1
#SBATCH --output=texl-shard-%A_%a.log
set -euo pipefail
shard_dir=${1:?usage: sbatch --array=0-N-1 render-shards.sbatch SHARD_DIR TEXL_RENDER_ARGS...}
shift
mkdir -p "$shard_dir"
exec "${TEXL:-texl}" render "$@" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "auto/${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task}" \
    -o "$shard_dir/part_%04d.texlshard"
