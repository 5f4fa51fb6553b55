#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs what is missing, builds sable and runs the
# packing-and-settling demo (3600 glass beads poured into a 60 mm cylinder and settled under
# gravity). Extra arguments go to `sable run`, e.g. --out DIR or --set stages.0.duration=0.1.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release > /dev/null
cmake --build build/release -j "$(nproc)" --target sable
exec ./build/release/sable run scenes/settle.yaml "$@"
