#!/usr/bin/env python3
"""Variants of the weak 2 x 1 (MPI) run side by side, paired round by round.

A variant is a sable binary, optionally with variables for every rank after an @:
  build/release/sable
  /tmp/old/sable@OMPI_MCA_btl_vader_eager_limit=32768,OMPI_MCA_btl_vader_single_copy_mechanism=none
Each of --repeat rounds runs the one-core reference (the first variant's binary, 1 x 1 pinned to
core r % 2), then every variant's 2 x 1 (two ranks, one thread each, bound to the cores) on the
weak case of bench/scaling.py (--weak-tiles beads packings a core). Per variant, over the rounds:

  eff       throughput / (2 x the round's reference), bench/scaling.py's paired efficiency;
  vs first  its 2 x 1 throughput over the first variant's in the same round: runs seconds apart,
            so most of what a noisy host does to both cancels in the ratio.

--hog keeps a busy loop on core 1 for the whole round (rank 1 shares its core in time slices with
another process, as on an oversubscribed node). Figures: docs/performance.md, session 20.
"""
import argparse
import os
import statistics
import subprocess

import peers


def variant(text):
    path, _, settings = text.partition("@")
    env = {}
    for item in filter(None, settings.split(",")):
        key, eq, value = item.partition("=")
        if not eq or not key:
            raise argparse.ArgumentTypeError(f"{text}: settings are NAME=VALUE, separated by commas")
        env[key] = value
    if not os.access(path, os.X_OK):
        raise argparse.ArgumentTypeError(f"{path}: not an executable")
    return text, path, env


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("variants", nargs="+", type=variant, help="sable binaries, each [@NAME=VALUE,...]")
    ap.add_argument("--repeat", type=int, default=10, help="rounds")
    ap.add_argument("--particle-steps", type=float, default=3e7, help="least particles x steps of one run")
    ap.add_argument("--weak-tiles", default="1x1", help="beads packings per core")
    ap.add_argument("--hog", action="store_true", help="a busy loop shares core 1 during every round")
    ap.add_argument("--build", default=os.path.join(peers.ROOT, "build", "release"), help="for the packing")
    ap.add_argument("--out", default=os.path.join(peers.ROOT, "build", "ab_weak"))
    args = ap.parse_args()
    wx, wy = peers.weak_args(ap, args, "ab_weak")
    base = peers.packing(args.build)
    os.makedirs(args.out, exist_ok=True)
    solo, duo = (peers.weak_scene(base, cores, wx, wy, args.out, args.particle_steps) for cores in (1, 2))
    names = [v[0] for v in args.variants]
    eff = {n: [] for n in names}
    rel = {n: [] for n in names}
    for k in range(args.repeat):
        hog = subprocess.Popen(["taskset", "-c", "1", "sh", "-c", "while :; do :; done"]) if args.hog else None
        try:
            work, steps, path = solo
            ref, _, _ = peers.run_sable(args.variants[0][1], path, os.path.join(work, "ref"), 1, 1, steps, f"{{{k % 2}}}")
            line = [f"round {k}: 1x1 {ref:.3g}"]
            first = None
            for name, binary, env in args.variants:
                work, steps, path = duo
                pss, _, _ = peers.run_sable(binary, path, os.path.join(work, "mpi"), 2, 2, steps, env_extra=env)
                first = pss if first is None else first
                eff[name].append(pss / (2.0 * ref))
                rel[name].append(pss / first)
                line.append(f"{os.path.basename(name)} {pss:.3g} (eff {pss / (2.0 * ref):.3f})")
            print(", ".join(line), flush=True)
        finally:
            if hog:
                hog.kill()
                hog.wait()

    def spread(v):
        return f"{statistics.median(v):.3f} [{min(v):.3f}, {max(v):.3f}]"
    for name in names:
        print(f"{name}: eff {spread(eff[name])}, vs first {spread(rel[name])} ({args.repeat} rounds)")


if __name__ == "__main__":
    main()
