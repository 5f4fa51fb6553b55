#!/usr/bin/env python3
"""Strong and weak scaling of sable over ranks x threads, as CSV and a plot (docs/performance.md).

Strong: a fixed sample (the beads packing tiled --strong-tiles, default 3x3 = 32 400 grains) on
every configuration. Weak: --weak-tiles beads packings per core (default 1x1: 3600 grains), tiled side
by side along x. Each
configuration runs `mpirun -np R sable run` with OMP_NUM_THREADS=T on the case of bench/peers.py
(Hertz-Mindlin, floor shearing at 1 cm/s). Efficiency = throughput / (cores x the 1 x 1
throughput); weak runs compare per-core throughput with the 1 x 1 run of one core's --weak-tiles.
Configurations beyond the machine's cores run oversubscribed: they check that the run works and
gives the figures, their speed means nothing (marked in the CSV).

The machine's own ceiling (--copies, on by default with 2 cores): two independent 1 x 1 runs of the
same case started together, each pinned to its own core. Nothing is shared but the hardware (caches,
memory bandwidth, the host's other tenants), so (sum of their throughputs) / (2 x solo 1 x 1) bounds
what any parallel scheme can reach here; the CSV lists it as configuration "copies".

Each configuration runs --repeat times, interleaved with the others, and its best run counts (the
machine is shared: a single run can lose half its speed to a neighbour); a run is at least --steps
steps and at least --particle-steps (default 1e7), so that a 3600-grain run is not over in a tenth of a
second; more (3e7) shrinks the scatter of the weak points, whose steps take a quarter of a millisecond.
Every round runs the 1 x 1 reference pinned on each core (the best of all of them is the
"efficiency" column's yardstick, so that a core slowed for the hour by the host's other tenants
does not become it), then the other configurations. Each round first measures the cores' cache-line
round trip (bench/core_latency.cpp; --out/rounds.csv lists it with each round's paired efficiency): under
a virtual machine the host moves the two cores between places 100 and 455 ns apart, and threads that
share the grains pay that distance where ranks pay it once a message. Column "paired": each round's run over cores x
the mean of that round's one-core runs, as the median [least, most] over the rounds; it compares
runs taken within a minute of each other, where the best-of column can pair a quiet reference with
parallel runs in a neighbour's burst, or the reverse.

Usage: /usr/bin/python3 bench/scaling.py [--configs 1x1,1x2,2x1,2x2,4x1] [--steps 400] [--particle-steps 1e7]
       [--repeat 3] [--copies 1] [--strong-tiles 3x3] [--weak-tiles 1x1]
       [--out build/scaling] [--plot OUT/scaling.png]
"""
import argparse
import concurrent.futures
import csv
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402  (the case, its packing and its scene)

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--configs", default="1x1,1x2,2x1,2x2,4x1", help="ranks x threads")
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--particle-steps", type=float, default=1e7, help="least particles x steps of one run")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each configuration, interleaved; the best counts")
    ap.add_argument("--strong-tiles", default="3x3")
    ap.add_argument("--weak-tiles", default="1x1", help="beads packings per core (2x1: 7200 grains a core)")
    ap.add_argument("--copies", type=int, default=1, help="1: also measure two independent 1 x 1 runs side by side")
    ap.add_argument("--build", default=os.path.join(peers.ROOT, "build", "release"))
    ap.add_argument("--out", default=os.path.join(peers.ROOT, "build", "scaling"))
    ap.add_argument("--plot", default=None,
                    help="the figure (default: scaling.png in --out; a run never replaces the one in docs/ unless asked)")
    args = ap.parse_args()
    if args.plot is None:
        args.plot = os.path.join(args.out, "scaling.png")
    for flag, value, least in (("--steps", args.steps, 1), ("--particle-steps", args.particle_steps, 1),
                               ("--repeat", args.repeat, 1)):
        if not value >= least:
            ap.error(f"{flag} {value}: must be at least {least}")

    sx, sy = peers.two_counts(ap, args.strong_tiles, "--strong-tiles", "NXxNY")
    wx, wy = peers.two_counts(ap, args.weak_tiles, "--weak-tiles", "NXxNY")
    configs = [peers.two_counts(ap, c, "--configs", "RANKSxTHREADS") for c in args.configs.split(",")]
    cores_here = os.cpu_count() or 1
    sable = os.path.join(args.build, "sable")
    base = peers.packing(args.build)
    rows = []

    def scene_of(kind, grains, lx, ly):
        """The case's folder, step count and scene file."""
        work = os.path.join(args.out, f"{kind}-{len(grains)}")
        os.makedirs(work, exist_ok=True)
        steps = max(args.steps, -(-int(args.particle_steps) // len(grains)))
        return work, steps, peers.sable_scene(work, grains, steps, lx, ly)

    def run(kind, grains, lx, ly, ranks, threads, places="cores"):
        work, steps, scene = scene_of(kind, grains, lx, ly)
        pss, rss, _ = peers.run_sable(sable, scene, os.path.join(work, f"run-{ranks}x{threads}"), ranks * threads,
                                      ranks, steps, places)
        return pss, rss

    def copies(kind, grains, lx, ly):
        """Two independent 1 x 1 runs at once: their summed throughput and the larger peak memory."""
        work, steps, scene = scene_of(kind, grains, lx, ly)
        with concurrent.futures.ThreadPoolExecutor(2) as pool:
            runs = [pool.submit(peers.run_sable, sable, scene, os.path.join(work, f"run-copy{c}"), 1, 1, steps,
                                f"{{{c}}}") for c in range(2)]
            done = [r.result() for r in runs]
        return sum(d[0] for d in done), max(d[1] for d in done)

    strong = peers.tiled(base, sx, sy)
    round_rows = []  # every round's paired efficiency with the cores' round trip of that round
    spans = []
    print(f"{'kind':<6} {'ranks':>5} {'threads':>7} {'grains':>7} {'particle-steps/s':>17} {'efficiency':>10} "
          f"{'paired':>14} note")
    reference = {}
    solo_cores = min(cores_here, 2)
    for kind in ("strong", "weak"):
        def case(cores):
            if kind == "strong":
                return strong, sx * peers.SIDE, sy * peers.SIDE
            return peers.tiled(base, cores * wx, wy), cores * wx * peers.SIDE, wy * peers.SIDE
        best = {}
        trips = []  # per round: the cores' round trip, ns

        def keep(key, pss, rss):
            if key not in best or pss > best[key][0]:
                best[key] = (pss, rss)
        with_copies = args.copies == 1 and cores_here >= 2 and (1, 1) in configs
        for k in range(args.repeat):
            # The one-core reference runs pinned on each core, then the other configurations: the
            # best over all rounds is the classic reference, and each round's mean of the cores is
            # the yardstick of that round's parallel runs, taken minutes, not an hour, from them (on
            # a shared host a core can be the slower for an hour, and a neighbour's burst lasts
            # tens of seconds).
            trips.append(peers.core_round_trip(args.build))
            solo = []
            if (1, 1) in configs:
                grains, lx, ly = case(1)
                for core in range(solo_cores):
                    pss, rss = run(kind, grains, lx, ly, 1, 1, f"{{{core}}}" if cores_here >= 2 else "cores")
                    keep((1, 1), pss, rss)
                    solo.append(pss)
            round_ref = sum(solo) / len(solo) if solo else float("nan")
            for ranks, threads in configs:
                if (ranks, threads) == (1, 1):
                    continue
                grains, lx, ly = case(ranks * threads)
                pss, rss = run(kind, grains, lx, ly, ranks, threads)
                keep((ranks, threads), pss, rss)
                round_rows.append({"kind": kind, "round": k, "ranks": ranks, "threads": threads,
                                   "efficiency_paired": pss / (ranks * threads * round_ref),
                                   "core_round_trip_ns": trips[-1]})
            if with_copies:
                pss, rss = copies(kind, *case(1))
                keep("copies", pss, rss)
                round_rows.append({"kind": kind, "round": k, "ranks": "copies", "threads": 1,
                                   "efficiency_paired": pss / (2 * round_ref), "core_round_trip_ns": trips[-1]})
        reference[kind] = best[(1, 1)][0] if (1, 1) in best else float("nan")
        known = [t for t in trips if t == t]  # nan: not measured
        trip_lo, trip_hi = (min(known), max(known)) if known else (float("nan"), float("nan"))
        for key in configs + (["copies"] if with_copies else []):
            ranks, threads = key if key != "copies" else ("copies", 1)
            cores = ranks * threads if key != "copies" else 2
            grains, _, _ = case(cores if key != "copies" else 1)
            pss, rss = best[key]
            eff = pss / (cores * reference[kind])
            # Per round: the throughput over cores x that round's mean one-core throughput.
            per_round = sorted(r["efficiency_paired"] for r in round_rows
                               if r["kind"] == kind and (r["ranks"], r["threads"]) == (ranks, threads)) or [1.0]
            median = statistics.median(per_round)
            spread = f"{median:.2f} [{per_round[0]:.2f}, {per_round[-1]:.2f}]"
            note = "oversubscribed: correctness only" if cores > cores_here else ""
            if key == "copies":
                note = "two independent 1x1 runs at once: the machine's ceiling"
            print(f"{kind:<6} {ranks:>5} {threads:>7} {len(grains):>7} {pss:>17.4g} {eff:>10.2f} {spread:>14} {note}")
            rows.append({"kind": kind, "ranks": ranks, "threads": threads, "cores": cores, "grains": len(grains),
                         "particle_steps_per_s": pss, "efficiency": eff, "efficiency_paired_median": median,
                         "efficiency_paired_min": per_round[0], "efficiency_paired_max": per_round[-1],
                         "peak_rss_bytes": rss,
                         "oversubscribed": cores > cores_here,
                         "core_round_trip_ns_min": trip_lo, "core_round_trip_ns_max": trip_hi})
        if known:
            print(f"{kind:<6} the cores' round trip over the rounds: {trip_lo:.0f}-{trip_hi:.0f} ns")
            spans.append((trip_lo, trip_hi))
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "scaling.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    rounds_path = os.path.join(args.out, "rounds.csv")
    if round_rows:
        with open(rounds_path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(round_rows[0]))
            w.writeheader()
            w.writerows(round_rows)
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for ax, kind in zip(axes, ("strong", "weak")):
        pts = [r for r in rows if r["kind"] == kind]
        for r in pts:
            if r["ranks"] == "copies":
                ax.axhline(r["efficiency_paired_median"], ls=":", color="C2", lw=1.0)
                ax.annotate("two 1x1 copies at once", (1.0, r["efficiency_paired_median"]), textcoords="offset points",
                            xytext=(0, -10), fontsize=7, color="C2")
                continue
            color = "C0" if r["threads"] == 1 else "C1"
            # Filled with its bar: the paired median and its rounds' range; hollow: best of all rounds.
            x = r["cores"] + (0.06 if r["threads"] > 1 else -0.06) * (r["cores"] > 1)
            if r["oversubscribed"]:
                ax.plot(x, r["efficiency"], "x", color=color)
            else:
                med = r["efficiency_paired_median"]
                ax.errorbar(x, med, yerr=[[med - r["efficiency_paired_min"]], [r["efficiency_paired_max"] - med]],
                            fmt="o", color=color, ms=5, capsize=3)
                ax.plot(x, r["efficiency"], "o", mfc="none", color=color, ms=8)
            ax.annotate(f"{r['ranks']}x{r['threads']}", (x, r["efficiency"]), textcoords="offset points",
                        xytext=(5, 3), fontsize=8)
        ax.axhline(0.95, ls="--", color="gray", lw=0.8)
        ax.set_xlabel("cores (ranks x threads)")
        ax.set_ylabel("parallel efficiency")
        ax.set_title(f"{kind} scaling ({'%d grains' % len(strong) if kind == 'strong' else '%d grains per core' % (len(base) * wx * wy)})")
        top = max([r["efficiency"] for r in pts] + [r["efficiency_paired_max"] for r in pts])
        ax.set_ylim(0, max(1.2, top + 0.05))
        ax.grid(alpha=0.3)
    # Each round's paired efficiency against the cores' round trip measured just before it.
    ax = axes[2]
    for kind, marker in (("strong", "s"), ("weak", "o")):
        for key, color in (((1, 2), "C1"), ((2, 1), "C0"), (("copies", 1), "C2")):
            pts = [r for r in round_rows if r["kind"] == kind and (r["ranks"], r["threads"]) == key
                   and r["core_round_trip_ns"] == r["core_round_trip_ns"]]
            if pts:
                label = f"{kind} {key[0]}x{key[1]}" if key[0] != "copies" else f"{kind} copies"
                ax.plot([r["core_round_trip_ns"] for r in pts], [r["efficiency_paired"] for r in pts], marker,
                        color=color, mfc="none" if kind == "strong" else color, ms=5, ls="none", label=label)
    ax.axhline(0.95, ls="--", color="gray", lw=0.8)
    ax.set_xlabel("the cores' cache-line round trip before the round (ns)")
    ax.set_ylabel("paired efficiency of the round")
    ax.set_title("each round against the cores' distance")
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:  # some round's trip was measured
        ax.legend(fontsize=6, ncol=2)
    trip = (f"\nthe cores' cache-line round trip over the rounds: {min(a for a, _ in spans):.0f}-"
            f"{max(b for _, b in spans):.0f} ns" if spans else "")
    fig.suptitle("sable on this machine (2 cores). Filled: median of the rounds, each against its own one-core "
                 "runs, bar: their range; hollow: best of all rounds; x: oversubscribed, correctness only" + trip,
                 fontsize=7)
    fig.tight_layout()
    fig.savefig(args.plot, dpi=120)
    print(f"[scaling] {path}, {rounds_path if round_rows else '(no rounds)'}, {args.plot}")


if __name__ == "__main__":
    main()
