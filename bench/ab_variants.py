#!/usr/bin/env python3
"""Variants of one sable build on the peer cases, paired round by round: what a mechanism pays.

A variant is a name, then what it changes, after a colon: scene keys (--set KEY=VALUE),
environment variables (NAME=VALUE with an upper-case NAME) and another executable (binary=PATH),
separated by commas:
  base:                                   the build as it is
  no-team:parallel.thread_team=false      a scene key
  passive:OMP_WAIT_POLICY=passive         a variable of every rank
  old:binary=/tmp/old/build/release/sable another build of sable on the same scenes
Every round runs each case (beads: 3600 grains; large: beads tiled --tiles) on each configuration
(RxT: R ranks of T threads, `mpirun --bind-to core` beyond one rank) with every variant, in an
order rotated from round to round, and the first variant twice: the two runs of the first variant
in one round measure the noise of identical reruns. Printed per case and configuration, over the
rounds: each variant's particle-steps/s over the first variant's in the same round (median and
[least, most]), and the noise as the median |1 - rerun / run|. A mechanism pays where turning it
off loses more than 3 % beyond that noise (the project's rule, docs/performance.md).

Needs /usr/bin/python3 with nothing beyond the standard library; the runs use bench/peers.py's
scenes and settled packing (made once by sable_bench_throughput).
"""
import argparse
import os
import statistics

import peers


def variant(text):
    name, _, changes = text.partition(":")
    sets, env, binary = [], {}, None
    for item in filter(None, changes.split(",")):
        key, eq, value = item.partition("=")
        if not eq or not key:
            raise argparse.ArgumentTypeError(f"{text}: changes are KEY=VALUE, separated by commas")
        if key == "binary":
            if not os.access(value, os.X_OK):
                raise argparse.ArgumentTypeError(f"{text}: {value} is not an executable")
            binary = value
        elif key.isupper():
            env[key] = value
        else:
            sets += ["--set", f"{key}={value}"]
    if not name:
        raise argparse.ArgumentTypeError(f"{text}: a variant starts with its name")
    return name, sets, env, binary


def config(text):
    ranks, x, threads = text.partition("x")
    if not x or not ranks.isdigit() or not threads.isdigit() or int(ranks) < 1 or int(threads) < 1:
        raise argparse.ArgumentTypeError(f"{text}: a configuration is RxT (ranks x threads), e.g. 2x1")
    return int(ranks), int(threads)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("variants", nargs="+", type=variant, help="NAME[:KEY=VALUE,...]; the first is the reference")
    ap.add_argument("--cases", default="beads,large")
    ap.add_argument("--configs", type=lambda s: [config(c) for c in s.split(",")], default="1x1,1x2,2x1")
    ap.add_argument("--repeat", type=int, default=5, help="rounds")
    ap.add_argument("--particle-steps", type=float, default=3e7, help="least particles x steps of one run")
    ap.add_argument("--tiles", default="5x6", help="tiles of the beads packing in case large")
    ap.add_argument("--build", default=os.path.join(peers.ROOT, "build", "release"))
    ap.add_argument("--out", default=os.path.join(peers.ROOT, "build", "ab_variants"))
    args = ap.parse_args()
    if isinstance(args.configs, str):
        args.configs = [config(c) for c in args.configs.split(",")]
    tx, _, ty = args.tiles.partition("x")
    base = peers.packing(args.build)
    sable = os.path.join(args.build, "sable")
    cases = {}
    for case in args.cases.split(","):
        if case not in ("beads", "large"):
            ap.error(f"--cases: unknown case {case} (beads, large)")
        nx, ny = (1, 1) if case == "beads" else (int(tx), int(ty))
        grains = peers.tiled(base, nx, ny)
        work = os.path.join(args.out, case)
        os.makedirs(work, exist_ok=True)
        steps = peers.weak_steps(len(grains), args.particle_steps)
        cases[case] = (work, steps, peers.sable_scene(work, grains, steps, nx * peers.SIDE, ny * peers.SIDE))
    names = [v[0] for v in args.variants]
    runs = names + [names[0] + " (rerun)"]
    variants = list(args.variants) + [args.variants[0]]
    ratio = {(c, cf, n): [] for c in cases for cf in args.configs for n in runs}
    for k in range(args.repeat):
        for case, (work, steps, scene) in cases.items():
            for ranks, threads in args.configs:
                order = list(range(len(variants)))
                order = order[k % len(order):] + order[:k % len(order)]
                speed = {}
                for i in order:
                    name, sets, env, binary = variants[i]
                    out = os.path.join(work, f"run-{i}")
                    pss, _, _ = peers.run_sable(binary or sable, scene, out, ranks * threads, ranks, steps,
                                                extra=sets, env_extra=env)
                    speed[runs[i]] = pss
                for n in runs:
                    ratio[(case, (ranks, threads), n)].append(speed[n] / speed[runs[0]] if n != runs[0] else speed[n])
        print(f"[ab_variants] round {k + 1}/{args.repeat} done", flush=True)
    print("case,config,variant,median_vs_first,least,most,median_first_pss,noise_median")
    for case in cases:
        for cf in args.configs:
            first = ratio[(case, cf, runs[0])]
            rerun = ratio[(case, cf, runs[-1])]
            noise = statistics.median(abs(1 - r) for r in rerun)
            for n in runs[1:]:
                r = ratio[(case, cf, n)]
                print(f"{case},{cf[0]}x{cf[1]},{n},{statistics.median(r):.4f},{min(r):.4f},{max(r):.4f},"
                      f"{statistics.median(first):.4g},{noise:.4f}")


if __name__ == "__main__":
    main()
