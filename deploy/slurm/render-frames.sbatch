#!/bin/bash
# One task of a Slurm job array renders one frame of an animation:
#
#   sbatch --array=0-23 deploy/slurm/render-frames.sbatch FRAME_DIR TEXL_ANIMATE_ARGS...
#
# Task K of N renders frame K of N (`texl animate --frames auto/N`) at time
# start + K / fps into FRAME_DIR/frame_K.png (atomically, under its own
# number). Join them with assemble.sbatch (submit.sh submits both).
#SBATCH --job-name=texl-frame
#SBATCH --cpus-per-task=1
#SBATCH --output=texl-frame-%A_%a.log
set -euo pipefail
frame_dir=${1:?usage: sbatch --array=0-N-1 render-frames.sbatch FRAME_DIR TEXL_ANIMATE_ARGS...}
shift
mkdir -p "$frame_dir"
exec "${TEXL:-texl}" animate "$@" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --frames "auto/${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task}" \
    -o "$frame_dir/frame_%04d.png"
