# Sourced by the signal tests. start_run NAME N ARGS...: starts `$sable run ARGS... --out $dir/NAME`
# in the background (its pid in $pid, its output in $dir/NAME.out and .err) and returns once it
# has written N snapshots; calls the test's fail() if it ends first or writes none in a minute.
# shellcheck shell=bash disable=SC2154  # sable and dir are the sourcing test's
start_run() {
  local name=$1 n=$2
  shift 2
  "$sable" run "$@" --out "$dir/$name" > "$dir/$name.out" 2> "$dir/$name.err" &
  pid=$!
  for _ in $(seq 1 3000); do
    [ "$(find "$dir/$name/snapshots" -name '*.h5' 2> /dev/null | wc -l)" -ge "$n" ] && return 0
    kill -0 "$pid" 2> /dev/null || fail "$name ended before it could be stopped"
    sleep 0.02
  done
  fail "$name wrote no snapshot"
}
