#!/bin/bash
# Submits a texl render to Slurm: a job array and the job that joins its
# results, which waits for every array task to succeed (--dependency=afterok).
#
#   deploy/slurm/submit.sh still N WORK_DIR OUTPUT.png|exr TEXL_RENDER_ARGS...
#   deploy/slurm/submit.sh animation N WORK_DIR OUTPUT.gif FPS TEXL_ANIMATE_ARGS...
#
# `still` splits the image into N shards (N array tasks), `animation`
# renders N frames (one per array task) at FPS frames per second. WORK_DIR
# (shared by every node) receives the shards or frames. Extra sbatch options
# (a partition, --array throttling with %M, ...) go in SBATCH_EXTRA. Prints
# the two job ids.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
kind=${1:?usage: submit.sh still|animation N WORK_DIR OUTPUT ...}
count=${2:?N}
work_dir=${3:?WORK_DIR}
output=${4:?OUTPUT}
shift 4
read -r -a extra <<< "${SBATCH_EXTRA:-}"
case "$kind" in
    still)
        array=$(sbatch --parsable "${extra[@]}" --array="0-$((count - 1))" \
            "$here/render-shards.sbatch" "$work_dir" "$@")
        join=$(sbatch --parsable "${extra[@]}" --dependency="afterok:${array%%;*}" \
            "$here/merge.sbatch" "$work_dir" "$output")
        ;;
    animation)
        fps=${1:?FPS}
        shift
        array=$(sbatch --parsable "${extra[@]}" --array="0-$((count - 1))" \
            "$here/render-frames.sbatch" "$work_dir" --fps "$fps" "$@")
        join=$(sbatch --parsable "${extra[@]}" --dependency="afterok:${array%%;*}" \
            "$here/assemble.sbatch" "$work_dir" "$count" "$output" --fps "$fps")
        ;;
    *)
        echo "submit.sh: the first argument is still or animation, not $kind" >&2
        exit 2
        ;;
esac
echo "${array%%;*} ${join%%;*}"
