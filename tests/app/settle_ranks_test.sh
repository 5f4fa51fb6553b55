#!/usr/bin/env bash
# The README's example as a user types it: scenes/settle.yaml as shipped (eq. 7 friction, whose
# contacts read their partners' contact counts) on one rank, then on each of RANKS... ranks, ends
# in the same bits (sable compare of the last snapshot) and the same series.
# Usage: settle_ranks_test.sh SABLE MPIEXEC SCENE RANKS...
set -euo pipefail
sable=$1 mpiexec=$2 scene=$3
shift 3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$sable" run "$scene" --out "$dir/one" --no-progress > "$dir/one.log" 2>&1 || { cat "$dir/one.log"; exit 1; }
last=$(basename "$(ls "$dir/one/snapshots/"*.h5 | tail -1)")
for ranks in "$@"; do
  "$mpiexec" -np "$ranks" --oversubscribe --bind-to none -x OMP_NUM_THREADS -x OMP_WAIT_POLICY \
    "$sable" run "$scene" --out "$dir/np$ranks" --no-progress > "$dir/np$ranks.log" 2>&1 || { cat "$dir/np$ranks.log"; exit 1; }
  "$sable" compare "$dir/one/snapshots/$last" "$dir/np$ranks/snapshots/$last"
  # The series but the ranks' balance figures (columns 22 and 23).
  cmp <(cut -d, -f1-21,24- "$dir/one/series.csv") <(cut -d, -f1-21,24- "$dir/np$ranks/series.csv")
done
echo "settle: $* ranks give the bits of one ($last)"
