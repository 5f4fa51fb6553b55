#!/usr/bin/env bash
# `mpirun -np N sable run` as a user types it: the run on N ranks and a continuation on N ranks of
# a one-rank run's snapshot both end in the bits of the one-rank run (sable compare).
# Usage: mpi_cli_test.sh SABLE MPIEXEC SCENE RANKS
set -euo pipefail
sable=$1 mpiexec=$2 scene=$3 ranks=$4
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi() { "$mpiexec" -np "$ranks" --oversubscribe --bind-to none -x OMP_NUM_THREADS -x OMP_WAIT_POLICY "$@"; }
"$sable" run "$scene" --out "$dir/one" --no-progress > "$dir/one.log" 2>&1
mpi "$sable" run "$scene" --out "$dir/many" --no-progress > "$dir/many.log" 2>&1
mpi "$sable" run --restart "$dir/one/snapshots/step_0000007500.h5" --out "$dir/cont" --no-progress > "$dir/cont.log" 2>&1
"$sable" compare "$dir/one/snapshots/step_0000012000.h5" "$dir/many/snapshots/step_0000012000.h5"
"$sable" compare "$dir/one/snapshots/step_0000012000.h5" "$dir/cont/snapshots/step_0000012000.h5"
# Balancing by the ranks' speeds at any imbalance, every 300 steps: it repartitions at steps that
# depend on the host, and still gives the bits of one rank.
{ cat "$scene"; echo "parallel: {speed_balance_every: 300, speed_balance_threshold: 1}"; } > "$dir/speed.yaml"
mpi "$sable" run "$dir/speed.yaml" --out "$dir/speed" --no-progress > "$dir/speed.log" 2>&1
"$sable" compare "$dir/one/snapshots/step_0000012000.h5" "$dir/speed/snapshots/step_0000012000.h5"
grep -q "([1-9][0-9]* by the ranks' speeds)" "$dir/speed.log"
# The series (all but the last two columns, the rank balance figures) are the same too.
cut -d, -f1-21 "$dir/one/series.csv" > "$dir/a" && cut -d, -f1-21 "$dir/many/series.csv" > "$dir/b"
cmp "$dir/a" "$dir/b"
test -f "$dir/many/snapshots.xdmf"
# Stages whose lengths are no multiple of series_every end with a row of their last step (measured
# on every rank: a collective), on any rank count.
"$sable" run "$scene" --set output.series_every=700 --out "$dir/odd1" --no-progress > "$dir/odd1.log" 2>&1
mpi "$sable" run "$scene" --set output.series_every=700 --out "$dir/oddN" --no-progress > "$dir/oddN.log" 2>&1
cut -d, -f1-21 "$dir/odd1/series.csv" > "$dir/a" && cut -d, -f1-21 "$dir/oddN/series.csv" > "$dir/b"
cmp "$dir/a" "$dir/b"
grep -q "^12000," "$dir/b"
# The run's report gives each phase's time over the ranks (least/mean/most); one rank's has no such line.
grep -q "^stepping loop over $ranks ranks, least/mean/most s: integrate [0-9.e-]*/[0-9.e-]*/[0-9.e-]*, " "$dir/many.log"
! grep -q "least/mean/most" "$dir/one.log"
# And the partition's counts: repartitions (by work and by the ranks' speeds), imbalance, ghosts.
grep -q "^ranks: $ranks, repartitions [0-9]* ([0-9]* by the ranks' speeds), work imbalance [0-9.]*, ghosts [0-9.]* a grain" "$dir/many.log"
! grep -q "^ranks:" "$dir/one.log"
echo "mpi cli: $ranks ranks give the bits of one"
