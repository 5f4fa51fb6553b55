#!/bin/bash
# Strong scaling: the same scene on 1, 2, 4, 8 nodes, 2 ranks per node; one job per size, the
# allocation's node count being the size.
# Submit: for n in 1 2 4 8; do sbatch --nodes=$n cluster/strong-scaling.slurm SCENE; done
# (SCENE: one of yours at the size to study, e.g. scenes/settle.yaml with a larger generate.count
# and region.)
# Each task appends "nodes,ranks,threads,grains,steps,loop_seconds,particle_steps_per_s" to scaling-strong.csv.
#SBATCH --job-name=sable-strong
#SBATCH --ntasks-per-node=2
#SBATCH --cpus-per-task=16
#SBATCH --time=02:00:00
#SBATCH --output=sable-strong-%j.log
set -euo pipefail
SCENE=${1:?usage: sbatch --nodes=N cluster/strong-scaling.slurm SCENE}
SABLE=${SABLE:-./build/release/sable}
NODES=$SLURM_JOB_NUM_NODES
export OMP_NUM_THREADS=$SLURM_CPUS_PER_TASK OMP_PROC_BIND=close OMP_PLACES=cores
OUT=results/strong-${NODES}n-$SLURM_JOB_ID
line=$(srun --ntasks=$((2 * NODES)) --cpus-per-task="$SLURM_CPUS_PER_TASK" --cpu-bind=cores "$SABLE" run "$SCENE" --out "$OUT" --no-progress | grep '^done:')
# done: S steps in T s (stepping loop L s), R particle-steps/s, N grains
read -r steps seconds rate grains < <(echo "$line" | sed -E 's/done: ([0-9]+) steps in [0-9.e+]+ s \(stepping loop ([0-9.e+]+) s\), ([0-9.e+]+) particle-steps\/s, ([0-9]+) grains/\1 \2 \3 \4/')
echo "$NODES,$((2 * NODES)),$OMP_NUM_THREADS,$grains,$steps,$seconds,$rate" >> scaling-strong.csv
