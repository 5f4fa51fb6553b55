#!/usr/bin/env bash
# The whole test suite, from a fresh Debian 12 machine: installs what is missing, then builds and
# runs the tests in three builds: Release (all tests), ASan+UBSan (all tests), TSan (the threaded
# tests, with LLVM's OpenMP runtime and its Archer annotations so that TSan sees OpenMP's barriers).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

bash scripts/install-deps.sh

run_build() {  # preset, [targets...]
  local preset=$1; shift
  echo "[sable] === build: $preset"
  cmake --preset "$preset" > "build-$preset.configure.log" 2>&1 || { cat "build-$preset.configure.log"; exit 1; }
  if [ $# -gt 0 ]; then
    cmake --build "build/$preset" -j "$jobs" --target "$@"
  else
    cmake --build "build/$preset" -j "$jobs"
  fi
}

run_build release
ctest --preset release -j 2

run_build asan
ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 ctest --preset asan -j 2

run_build tsan core_tests neighbor_tests sim_tests
ctest --preset tsan -j 1

rm -f build-*.configure.log
echo "[sable] all three builds passed their tests"
