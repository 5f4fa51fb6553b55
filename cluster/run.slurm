#!/bin/bash
# One hybrid MPI × OpenMP run of a scene. Edit the #SBATCH lines and the module line for your site.
# Submit: sbatch cluster/run.slurm scenes/settle.yaml
# Requeued (or resubmitted with the same RUN_DIR), it continues from the newest complete snapshot.
#SBATCH --job-name=sable
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=2          # one rank per socket
#SBATCH --cpus-per-task=16           # threads per rank: cores per socket
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --output=sable-%j.log
set -euo pipefail
# module load gcc/12 openmpi/4.1 hdf5-parallel/1.10 metis/5.1 yaml-cpp
SCENE=${1:?usage: sbatch cluster/run.slurm SCENE [RUN_DIR]}
RUN_DIR=${2:-results/$(basename "$SCENE" .yaml)-job}
SABLE=${SABLE:-./build/release/sable}

export OMP_NUM_THREADS=$SLURM_CPUS_PER_TASK OMP_PROC_BIND=close OMP_PLACES=cores
launch() { srun --cpu-bind=cores "$SABLE" "$@" --no-progress; }

latest=$(ls "$RUN_DIR"/snapshots/step_*.h5 2>/dev/null | sort | tail -1 || true)
if [ -z "$latest" ]; then
  launch run "$SCENE" --out "$RUN_DIR"
else
  # A continuation gets its own folder: results are never overwritten.
  launch run --restart "$latest" --out "$RUN_DIR-from-$(basename "$latest" .h5)"
fi
