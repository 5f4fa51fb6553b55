#!/usr/bin/env python3
"""Throughput of one core against sample size: where the fields stop fitting the caches.

The peer case of bench/peers.py (Hertz-Mindlin, floor shearing at 1 cm/s, 3600-bead packing tiled
nx x ny) at growing sizes on one thread; each size runs --repeat times, interleaved with the
others, and its best run counts (the machine is shared). Prints grains, the fields' footprint
(sable's peak memory per grain) and particle-steps/s of the stepping loop; the CSV goes to
build/size_sweep/size_sweep.csv. docs/performance.md, "One core against sample size", reads it.

Usage: /usr/bin/python3 bench/size_sweep.py [--tiles 1x1,2x1,2x2,3x3,4x4,5x6] [--repeat 3]
"""
import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402  (the case, its packing and its scene)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tiles", default="1x1,2x1,2x2,3x3,4x4,5x6", help="tilings of the beads packing")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--build", default=os.path.join(peers.ROOT, "build", "release"))
    ap.add_argument("--out", default=os.path.join(peers.ROOT, "build", "size_sweep"))
    args = ap.parse_args()
    try:
        tilings = [tuple(int(v) for v in t.split("x")) for t in args.tiles.split(",")]
    except ValueError:
        ap.error(f"--tiles {args.tiles!r}: expected tilings like 1x1,2x2 (positive integers)")
    if any(nx < 1 or ny < 1 for nx, ny in tilings) or args.repeat < 1:
        ap.error("--tiles: each tiling needs at least 1 x 1; --repeat: at least 1")
    sable = os.path.join(args.build, "sable")
    base = peers.packing(args.build)
    cases = []
    for nx, ny in tilings:
        grains = peers.tiled(base, nx, ny)
        work = os.path.join(args.out, f"{nx}x{ny}")
        os.makedirs(work, exist_ok=True)
        steps = max(200, -(-10_000_000 // len(grains)))
        cases.append((nx, ny, grains, steps, peers.sable_scene(work, grains, steps, nx * peers.SIDE, ny * peers.SIDE)))
    best = {}
    for _ in range(args.repeat):
        for nx, ny, grains, steps, scene in cases:
            pss, rss, _ = peers.run_sable(sable, scene, os.path.join(args.out, f"{nx}x{ny}", "run"), 1, 1, steps)
            if (nx, ny) not in best or pss > best[(nx, ny)][0]:
                best[(nx, ny)] = (pss, rss)
    rows = []
    print(f"{'tiles':>6} {'grains':>7} {'peak MB':>8} {'particle-steps/s':>17} {'x smallest':>10}")
    first = None
    for nx, ny, grains, steps, _ in cases:
        pss, rss = best[(nx, ny)]
        first = first or pss
        print(f"{nx}x{ny:<4} {len(grains):>7} {rss / 1e6:>8.1f} {pss:>17.4g} {pss / first:>10.2f}")
        rows.append({"tiles": f"{nx}x{ny}", "grains": len(grains), "steps": steps, "peak_rss_bytes": rss,
                     "particle_steps_per_s": pss})
    path = os.path.join(args.out, "size_sweep.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"[size_sweep] {path}")


if __name__ == "__main__":
    main()
