#!/usr/bin/env bash
# The scaling model refuses a bad flag before it measures anything: exit code 2 and a message
# naming the flag and what it accepts, for each of these.
set -u
model="$1"
fail=0
check() {
  local expect="$1"; shift
  local out code
  out=$("$model" "$@" 2>&1); code=$?
  if [[ $code -ne 2 ]]; then echo "FAIL: $* exited $code, 2 expected"; fail=1; fi
  if ! grep -qF -- "$expect" <<<"$out"; then echo "FAIL: $*: no '$expect' in: $out"; fail=1; fi
}
check "--reductions: an integer in [1, 2] expected, got '3'" --reductions 3
check "--reductions: an integer in [1, 2] expected, got '1.5'" --reductions 1.5
check "--latency: a number in [0, 1] expected, got 'abc'" --latency abc
check "--tiles: NXxNY with NX, NY >= 1 expected, got '5y6'" --tiles 5y6
check "--steps: a value expected" --steps
check "unknown flag '--bogus'" --bogus 1
exit $fail
