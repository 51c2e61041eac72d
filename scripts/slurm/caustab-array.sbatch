#!/bin/bash
# The farm path, no MPI: a job array, each task an ordinary caustab build of
# a --frame-range (each writes its own list NAME.ext.frames.AAAA-BBBB; a
# later run with --resume, or any task's rerun, reads them all). Frames are
# independent, so tasks may run anywhere, in any order, and be retried.
#SBATCH --job-name=caustab-frames
#SBATCH --array=0-23
#SBATCH --cpus-per-task=4
#SBATCH --time=00:30:00
#SBATCH --output=caustab-%A_%a.log
set -euo pipefail
frames=240 per=10
first=$((SLURM_ARRAY_TASK_ID * per + 1)) last=$(((SLURM_ARRAY_TASK_ID + 1) * per))
[ "$last" -le "$frames" ] || last=$frames
build/caustab build --size 2048 --tile 8 --preset sea --depths 0.05:6:256 --loop 10 --frames $frames \
  --frame-range "$first:$last" --threads "$SLURM_CPUS_PER_TASK" --resume -o out/sea.vdb -o out/sea.exr --exr-half
