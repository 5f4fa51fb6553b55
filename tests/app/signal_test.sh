#!/usr/bin/env bash
# Signals during a run: SIGTERM and SIGINT stop it after the current step with a checkpoint and
# exit 128 + the signal's number; continuing from the checkpoint ends in the bits of a run never
# stopped. SIGKILL cannot be caught: every snapshot left behind is complete, and the newest
# continues to the same bits.
# Usage: signal_test.sh SABLE SCENE
set -uo pipefail
sable=$1 scene=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; for f in "$dir"/*.err; do echo "--- $f"; cat "$f"; done; exit 1; }
long=(--set stages.1.duration=0.03 --no-progress)  # 36 000 steps: seconds, with a snapshot every 1500

"$sable" run "$scene" "${long[@]}" --out "$dir/ref" > "$dir/ref.out" 2> "$dir/ref.err" || fail "reference run"
final=$(basename "$(ls "$dir/ref/snapshots/"*.h5 | tail -1)")

# shellcheck source=tests/support/start_run.sh
source "$(dirname "$0")/../support/start_run.sh"

for sig in TERM INT; do
  start_run "$sig" 1 "$scene" "${long[@]}"
  kill -s "$sig" "$pid"
  wait "$pid"
  rc=$?
  expected=$((128 + $(kill -l "$sig")))
  [ "$rc" -eq "$expected" ] || fail "SIG$sig: exit code $rc, expected $expected"
  grep -q "stopped by signal" "$dir/$sig.err" || fail "SIG$sig: no report"
  checkpoint=$(sed -n 's/^sable: continue with: sable run --restart //p' "$dir/$sig.err")
  [ -f "$checkpoint" ] || fail "SIG$sig: no checkpoint named ($checkpoint)"
  [ ! -f "$dir/$sig/snapshots/$final" ] || fail "SIG$sig: the run was not stopped"
  "$sable" run --restart "$checkpoint" --no-progress --out "$dir/$sig-cont" > "$dir/$sig-cont.out" 2> "$dir/$sig-cont.err" \
    || fail "SIG$sig: continuing from $checkpoint"
  "$sable" compare "$dir/ref/snapshots/$final" "$dir/$sig-cont/snapshots/$final" > /dev/null \
    || fail "SIG$sig: the continued run differs from the uninterrupted one"
  echo "SIG$sig: exit $rc, checkpoint $(basename "$checkpoint"), continued to the reference bits"
done

start_run KILL 3 "$scene" "${long[@]}"
kill -s KILL "$pid"
wait "$pid" 2> /dev/null
for f in "$dir"/KILL/snapshots/*.h5; do
  "$sable" compare "$f" "$f" > /dev/null || fail "SIGKILL left an unreadable snapshot $f"
done
newest=$(ls "$dir"/KILL/snapshots/*.h5 | tail -1)
"$sable" run --restart "$newest" --no-progress --out "$dir/KILL-cont" > "$dir/KILL-cont.out" 2> "$dir/KILL-cont.err" \
  || fail "SIGKILL: continuing from $newest"
"$sable" compare "$dir/ref/snapshots/$final" "$dir/KILL-cont/snapshots/$final" > /dev/null \
  || fail "SIGKILL: the continued run differs"
echo "SIGKILL: $(ls "$dir"/KILL/snapshots/*.h5 | wc -l) snapshots left, all readable; $(basename "$newest") continued to the reference bits"
