#!/usr/bin/env bash
# A wet direct shear run stopped in its shear (SIGTERM: a checkpoint; SIGKILL: the snapshots left
# behind) continues with `sable run --restart` on RANKS ranks to the bits of the run never
# stopped: the final snapshot, summary.json (but its wall time) and the series from the restart on.
# Usage: restart_shear_test.sh SABLE MPIEXEC SCENE RANKS
set -uo pipefail
sable=$1 mpiexec=$2 scene=$3 ranks=$4
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fail() { echo "FAIL: $*"; for f in "$dir"/*.err; do echo "--- $f"; tail -5 "$f"; done; exit 1; }
# The smoke-test sample of mpi_direct_shear_test.sh, sheared 3 mm: 60 000 steps, seconds.
sets=(--set direct_shear.sample.count=250 --set direct_shear.box.diameter=0.025 --set direct_shear.box.height=0.06
      --set direct_shear.shear.displacement=3e-3 --set direct_shear.shear.velocity=0.05
      --set direct_shear.equilibrium.kinetic_ratio=1.0e-3 --set direct_shear.preparation.compaction_speed=0.2
      --set direct_shear.preparation.target_solid_fraction=none --set direct_shear.preparation.friction=0.1
      --set direct_shear.wetting.water=1.5e-7 --set output.series_every=500 --set output.snapshot_every=3000 --no-progress)

cache=(--set direct_shear.preparation.cache="$dir/cache")
"$sable" run "$scene" "${sets[@]}" "${cache[@]}" --out "$dir/ref" > "$dir/ref.out" 2> "$dir/ref.err" || fail "reference run"
final=$(basename "$(ls "$dir/ref/snapshots/"*.h5 | tail -1)")

# shellcheck source=tests/support/start_run.sh
source "$(dirname "$0")/../support/start_run.sh"

# Continues from a snapshot on RANKS ranks and checks the bits against the reference.
continue_from() {
  local name=$1 snapshot=$2
  "$mpiexec" -np "$ranks" --oversubscribe --bind-to none -x OMP_NUM_THREADS -x OMP_WAIT_POLICY \
    "$sable" run --restart "$snapshot" --no-progress --out "$dir/$name" > "$dir/$name.out" 2> "$dir/$name.err" \
    || fail "$name: continuing from $snapshot"
  "$sable" compare "$dir/ref/snapshots/$final" "$dir/$name/snapshots/$final" > /dev/null \
    || fail "$name: the final snapshot differs from the uninterrupted run's"
  diff <(grep -v wall_seconds "$dir/ref/summary.json") <(grep -v wall_seconds "$dir/$name/summary.json") \
    || fail "$name: summary.json differs"
  local rows
  rows=$(($(wc -l < "$dir/$name/series.csv") - 1))
  [ "$rows" -gt 0 ] || fail "$name: no series rows"
  diff <(tail -n "$rows" "$dir/ref/series.csv") <(tail -n +2 "$dir/$name/series.csv") > /dev/null \
    || fail "$name: the series from the restart on differs"
  echo "$name: continued from $(basename "$snapshot") on $ranks ranks to the reference bits ($rows series rows)"
}

start_run TERM 1 "$scene" "${sets[@]}" "${cache[@]}"
kill -s TERM "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 143 ] || fail "SIGTERM: exit code $rc, expected 143"
checkpoint=$(sed -n 's/^sable: continue with: sable run --restart //p' "$dir/TERM.err")
[ -f "$checkpoint" ] || fail "SIGTERM: no checkpoint named ($checkpoint)"
[ ! -f "$dir/TERM/summary.json" ] || fail "SIGTERM: the run was not stopped"
continue_from TERM-cont "$checkpoint"

start_run KILL 2 "$scene" "${sets[@]}" "${cache[@]}"
kill -s KILL "$pid"
wait "$pid" 2> /dev/null
continue_from KILL-cont "$(ls "$dir"/KILL/snapshots/*.h5 | tail -1)"

# A scene other than the snapshot's is refused.
"$sable" run --restart "$dir/ref/snapshots/$final" "$scene" --no-progress --out "$dir/other" > /dev/null 2> "$dir/other.err"
rc=$?
[ "$rc" -eq 2 ] || fail "another scene: exit $rc, expected 2"
grep -q "another scene" "$dir/other.err" || fail "another scene: no reason given"
# Stopped in the preparation (nothing cached yet): out within a second with 143, no checkpoint,
# told to run the scene again.
"$sable" run "$scene" "${sets[@]}" --set direct_shear.preparation.cache="$dir/fresh" --out "$dir/prep" \
  > "$dir/prep.out" 2> "$dir/prep.err" &
pid=$!
for _ in $(seq 1 500); do grep -q "preparing the sample" "$dir/prep.err" 2> /dev/null && break; sleep 0.01; done
start=$(date +%s%N)
kill -s TERM "$pid"
wait "$pid"
rc=$?
ms=$((($(date +%s%N) - start) / 1000000))
[ "$rc" -eq 143 ] || fail "SIGTERM in the preparation: exit $rc, expected 143"
[ "$ms" -lt 1000 ] || fail "SIGTERM in the preparation: $ms ms to stop"
grep -q "stopped in the preparation" "$dir/prep.err" || fail "SIGTERM in the preparation: no advice"
[ ! -e "$dir/fresh" ] || [ -z "$(ls -A "$dir/fresh")" ] || fail "SIGTERM in the preparation: a sample was cached"
echo "SIGTERM in the preparation: exit 143 after $ms ms, nothing cached"
echo "restart of a direct shear run: bit-identical on $ranks ranks"
