#!/usr/bin/env bash
# The wet direct shear test (preparation search, wetting, shear) on RANKS ranks gives the series,
# the prepared sample and the final snapshot of the one-rank run, bit for bit.
# Usage: mpi_direct_shear_test.sh SABLE MPIEXEC SCENE RANKS
set -euo pipefail
sable=$1 mpiexec=$2 scene=$3 ranks=$4
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# The smoke-test size of tests/shear/direct_shear_test.cpp, with water for its ~500 contacts.
sets=(--set direct_shear.sample.count=250 --set direct_shear.box.diameter=0.025 --set direct_shear.box.height=0.06
      --set direct_shear.shear.displacement=0.6e-3 --set direct_shear.shear.velocity=0.05
      --set direct_shear.equilibrium.kinetic_ratio=1.0e-3 --set direct_shear.preparation.compaction_speed=0.2
      --set direct_shear.preparation.target_solid_fraction=none --set direct_shear.preparation.friction=0.1
      --set output.series_every=500 --set direct_shear.wetting.water=1.5e-7)
"$sable" run "$scene" "${sets[@]}" --set direct_shear.preparation.cache="$dir/c1" --out "$dir/one" --no-progress > "$dir/one.log" 2>&1
"$mpiexec" -np "$ranks" --oversubscribe --bind-to none -x OMP_NUM_THREADS -x OMP_WAIT_POLICY \
  "$sable" run "$scene" "${sets[@]}" --set direct_shear.preparation.cache="$dir/c2" --out "$dir/many" --no-progress > "$dir/many.log" 2>&1
cmp "$dir/one/series.csv" "$dir/many/series.csv"
cmp "$dir/one/summary.json" <(sed 's/"wall_seconds": .*/X/' "$dir/many/summary.json") 2>/dev/null ||
  diff <(grep -v wall_seconds "$dir/one/summary.json") <(grep -v wall_seconds "$dir/many/summary.json")
"$sable" compare "$dir"/one/snapshots/*.h5 "$dir"/many/snapshots/*.h5
# The end of the run reports the shear's stepping loop and each named phase's share of it.
grep -Eq "^shear stepping loop on rank 0: integrate [0-9.]+%, guard .*contact_forces [0-9.]+%" "$dir/one.log" ||
  { echo "no phase report in:"; cat "$dir/one.log"; exit 1; }
echo "mpi direct shear: $ranks ranks give the bits of one"
