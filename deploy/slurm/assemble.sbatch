#!/bin/bash
# Joins the N frames of render-frames.sbatch into an animated GIF, the one
# `texl animate --frames N` writes on one machine, byte for byte:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID deploy/slurm/assemble.sbatch FRAME_DIR N OUTPUT.gif [--fps F]
#
# A missing frame fails the job (exit 1) and is named.
#SBATCH --job-name=texl-assemble
#SBATCH --cpus-per-task=1
#SBATCH --output=texl-assemble-%j.log
set -euo pipefail
frame_dir=${1:?usage: sbatch assemble.sbatch FRAME_DIR N OUTPUT [--fps F]}
frames=${2:?usage: sbatch assemble.sbatch FRAME_DIR N OUTPUT [--fps F]}
output=${3:?usage: sbatch assemble.sbatch FRAME_DIR N OUTPUT [--fps F]}
shift 3
exec "${TEXL:-texl}" animate --assemble "$frame_dir" --frames "$frames" -o "$output" "$@"
