#!/bin/bash
# One hybrid MPI × OpenMP run of a scene. Edit the #SBATCH lines and the module line for your site.
# Submit: sbatch cluster/run.slurm scenes/settle.yaml
# Requeued (or resubmitted with the same RUN_DIR), it continues from the newest complete snapshot
# of the run and of its continuations. Five minutes before the time limit Slurm sends SIGTERM to
# the ranks (--signal): sable finishes its step, writes a checkpoint and exits 143.
#SBATCH --job-name=sable
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=2          # one rank per socket
#SBATCH --cpus-per-task=16           # threads per rank: cores per socket
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --signal=TERM@300
#SBATCH --output=sable-%j.log
set -euo pipefail
# module load gcc/12 openmpi/4.1 hdf5-parallel/1.10 metis/5.1 yaml-cpp
SCENE=${1:?usage: sbatch cluster/run.slurm SCENE [RUN_DIR]}
RUN_DIR=${2:-results/$(basename "$SCENE" .yaml)-job}
SABLE=${SABLE:-./build/release/sable}

export OMP_NUM_THREADS=$SLURM_CPUS_PER_TASK OMP_PROC_BIND=close OMP_PLACES=cores
# srun inherits no --cpus-per-task from the allocation since Slurm 22.05: without it, all the
# threads of a rank would share one core.
launch() { srun --cpus-per-task="$SLURM_CPUS_PER_TASK" --cpu-bind=cores "$SABLE" "$@" --no-progress; }

# The newest snapshot of the run and of its continuations (step numbers are zero-padded).
latest=$(ls "$RUN_DIR"/snapshots/step_*.h5 "$RUN_DIR"-from-*/snapshots/step_*.h5 2>/dev/null |
         awk -F/ '{print $NF "\t" $0}' | sort | tail -1 | cut -f2 || true)
if [ -z "$latest" ]; then
  launch run "$SCENE" --out "$RUN_DIR"
else
  # A continuation gets its own folder, named by its snapshot and the requeue count: results are
  # never overwritten, and a requeue that wrote no newer snapshot does not meet its own folder.
  launch run --restart "$latest" --out "$RUN_DIR-from-$(basename "$latest" .h5)-r${SLURM_RESTART_COUNT:-0}"
fi
