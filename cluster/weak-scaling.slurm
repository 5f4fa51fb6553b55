#!/bin/bash
# Weak scaling: GRAINS_PER_NODE grains per node on 1, 2, 4, 8 nodes, one job per size.
# The scene must generate its grains with `particles[0].generate.count` in a region whose size
# follows the count (edit the --set lines for your scene, e.g. the region's height).
# Submit: for n in 1 2 4 8; do GRAINS_PER_NODE=200000 sbatch --nodes=$n cluster/weak-scaling.slurm SCENE; done
#SBATCH --job-name=sable-weak
#SBATCH --ntasks-per-node=2
#SBATCH --cpus-per-task=16
#SBATCH --time=02:00:00
#SBATCH --output=sable-weak-%j.log
set -euo pipefail
SCENE=${1:?usage: sbatch --nodes=N cluster/weak-scaling.slurm SCENE}
SABLE=${SABLE:-./build/release/sable}
NODES=$SLURM_JOB_NUM_NODES
GRAINS=$((${GRAINS_PER_NODE:-200000} * NODES))
export OMP_NUM_THREADS=$SLURM_CPUS_PER_TASK OMP_PROC_BIND=close OMP_PLACES=cores
OUT=results/weak-${NODES}n-$SLURM_JOB_ID
# --step-times: each rank's per-step phase seconds in $OUT/step_times.rank<R>.csv, to see whether
# the ranks wait for one another step by step (docs/performance.md, session 19).
line=$(srun --ntasks=$((2 * NODES)) --cpus-per-task="$SLURM_CPUS_PER_TASK" --cpu-bind=cores "$SABLE" run "$SCENE" --out "$OUT" --no-progress \
         --step-times --set particles.0.generate.count=$GRAINS | grep '^done:')
read -r steps seconds rate grains < <(echo "$line" | sed -E 's/done: ([0-9]+) steps in [0-9.e+]+ s \(stepping loop ([0-9.e+]+) s\), ([0-9.e+]+) particle-steps\/s, ([0-9]+) grains/\1 \2 \3 \4/')
echo "$NODES,$((2 * NODES)),$OMP_NUM_THREADS,$grains,$steps,$seconds,$rate" >> scaling-weak.csv
