#!/bin/bash
# One MPI job: the frames of an animation split over the ranks (srun starts
# them; build/caustab-mpi needs Open MPI built with Slurm support, as
# Debian's is). Each rank builds a contiguous block of frames with
# --threads = its CPUs; rank 0 checks every frame and writes one list per
# output. Per-frame outputs only (.vdb, .exr, .png): a still, .npy or .df3
# runs on rank 0 alone.
#SBATCH --job-name=caustab
#SBATCH --ntasks=8
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=caustab-%j.log
set -euo pipefail
srun --cpu-bind=cores build/caustab-mpi build --size 2048 --tile 8 --preset sea \
  --depths 0.05:6:256 --loop 10 --frames 240 --threads "$SLURM_CPUS_PER_TASK" \
  -o out/sea.vdb -o out/sea.exr --exr-half
# Killed or out of time? Submit the same script with --resume added: the
# frames already complete (sizes and CRC-32s checked) are kept, with any
# number of ranks.
