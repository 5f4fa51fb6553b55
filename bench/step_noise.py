#!/usr/bin/env python3
"""Step by step: what the weak 2 x 1 (MPI) run pays, against one core, and for what.

The weak case of bench/scaling.py (the beads packing, --weak-tiles per core) runs, in each of
--repeat rounds: 1 x 1 pinned to each core in turn; two such copies at once, one per core
("copies": nothing shared but the hardware); and 2 x 1 (two ranks, one thread each). Every run
writes each step's seconds in each phase (`sable run --step-times`). Per run:

  work      a step's seconds in every phase but exchange (the rank's own computing): median, mean,
            90th percentile; tail = mean / median, what the host's bursts add to the average step;
  stalls    steps of over 4 x the median per 1000 steps: the core taken away (another process, the
            hypervisor), after which the caches refill over the next steps;
  exch      a step's seconds in the exchange phase: the ghost update and the two reductions, with
            the waiting for the other rank that they hold.

and for each 2 x 1 run its efficiency (throughput over 2 x the round's mean 1 x 1, as
bench/scaling.py's paired column) as the product of three factors, from the mean work per step:

  share     solo work / copies' work: what running both cores at once costs (caches, memory, the
            host's other tenants), which no parallel scheme avoids;
  ghosts    copies' work / the 2 x 1 ranks' work: the decomposition's own extra work (ghosts, their
            packing, a larger working set per core);
  meet      the ranks' work / the step's wall time: the exchange and the waiting at the meetings.
            lockstep = the slower rank's work over the mean, minus 1, step by step: ranks that meet
            every step move at the slower one's pace, so a burst on one core stalls both (corr: the
            correlation of the two ranks' per-step work; bursts that hit one core at a time give ~0).
            Two models from the same steps say what the remedies would leave of it: slack, the
            loss if a rank could run two thirds of a step ahead of the other (ranks decoupled but
            for the ghosts); orc500, the loss if every 500 steps the work had been dealt out to
            equal both ranks' work over the window (a free, clairvoyant balance by speed).

Each round first measures the cores' cache-line round trip (bench/core_latency.cpp), which a virtual
machine's host changes under the runs (docs/performance.md, session 24); it is in every row.
The figures go to docs/performance.md ("Where the weak 2 x 1 run loses"); every run's row to
--out/step_noise.csv.
"""
import argparse
import concurrent.futures
import csv
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402  (the case, its packing and its scene)


def read_steps(path):
    """The rows of a step_times.rank<R>.csv: per step, (work, exchange) seconds."""
    work, exchange = [], []
    with open(path) as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        for row in rows:
            seconds = {k: float(v) for k, v in row.items() if k != "step"}
            exchange.append(seconds["exchange"])
            work.append(sum(seconds.values()) - seconds["exchange"])
    return work, exchange


def with_slack(wa, wb, early=2.0 / 3.0):
    """The two ranks' time if each could run the first `early` of a step's work before the other
    rank's ghosts of that step are in (one step's slack, no other meeting): rank A's step n ends at
    max(its step n-1 end + early work, B's step n-1 end) + the rest. A model from the measured
    steps, for what decoupling the ranks would buy (docs/performance.md, session 20)."""
    ta = tb = 0.0
    for a, b in zip(wa, wb):
        ta, tb = max(ta + early * a, tb) + (1.0 - early) * a, max(tb + early * b, ta) + (1.0 - early) * b
    return max(ta, tb)


def with_oracle_balance(wa, wb, window):
    """The lockstep time if, every `window` steps, the work had been dealt out so that both ranks'
    work over the window were equal (each rank's steps scaled): a repartition by speed that knew
    the window in advance and cost nothing, the best balancing by repartition could do."""
    total = 0.0
    for s in range(0, len(wa), window):
        a, b = wa[s:s + window], wb[s:s + window]
        sa, sb = sum(a), sum(b)
        m = 0.5 * (sa + sb)
        total += sum(max(x * m / sa, y * m / sb) for x, y in zip(a, b))
    return total


def percentile(values, q):
    s = sorted(values)
    return s[min(len(s) - 1, int(q * len(s)))]


def correlation(a, b):
    ma, mb = statistics.fmean(a), statistics.fmean(b)
    sa = sum((x - ma) ** 2 for x in a) ** 0.5
    sb = sum((y - mb) ** 2 for y in b) ** 0.5
    return sum((x - ma) * (y - mb) for x, y in zip(a, b)) / (sa * sb) if sa > 0 and sb > 0 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3, help="rounds of (1 x 1 on each core, 2 x 1)")
    ap.add_argument("--particle-steps", type=float, default=3e7, help="least particles x steps of one run")
    ap.add_argument("--weak-tiles", default="1x1", help="beads packings per core (2x1: 7200 grains a core)")
    ap.add_argument("--skip", type=int, default=100, help="first steps left out (the lists' first builds)")
    ap.add_argument("--build", default=os.path.join(peers.ROOT, "build", "release"))
    ap.add_argument("--out", default=os.path.join(peers.ROOT, "build", "step_noise"))
    args = ap.parse_args()
    if args.skip < 0:
        ap.error(f"--skip {args.skip}: must be at least 0")
    wx, wy = peers.weak_args(ap, args, "step_noise")
    sable = os.path.join(args.build, "sable")
    base = peers.packing(args.build)
    for cores in (1, 2):  # before anything runs
        grains = cores * wx * wy * len(base)
        steps = peers.weak_steps(grains, args.particle_steps)
        if args.skip > steps - 100:
            ap.error(f"--skip {args.skip}: leaves fewer than 100 of the {steps} steps of the {grains}-grain run")
    os.makedirs(args.out, exist_ok=True)

    def run(cores, places, name):
        work, steps, path = peers.weak_scene(base, cores, wx, wy, args.out, args.particle_steps)
        out = os.path.join(work, name)
        pss, _, _ = peers.run_sable(sable, path, out, cores, cores, steps, places, extra=("--step-times",))
        ranks = [read_steps(os.path.join(out, f"step_times.rank{r}.csv")) for r in range(cores)]
        return pss, [(w[args.skip:], e[args.skip:]) for w, e in ranks]

    def stats(name, k, pss, w, e):
        r = {"round": k, "run": name, "particle_steps_per_second": pss, "work_median_us": 1e6 * statistics.median(w),
             "work_mean_us": 1e6 * statistics.fmean(w), "work_p90_us": 1e6 * percentile(w, 0.9),
             "exchange_mean_us": 1e6 * statistics.fmean(e)}
        r["tail"] = r["work_mean_us"] / r["work_median_us"]
        # Stalls: steps of over 4 x the median, a core taken away for a while (another process, the
        # hypervisor); per 1000 steps, and the share of the run's work they hold.
        med = statistics.median(w)
        stalled = [x for x in w if x > 4.0 * med]
        r["stalls_per_1000"] = 1000.0 * len(stalled) / len(w)
        r["stall_share"] = sum(stalled) / sum(w)
        return r

    print(f"{'round':>5} {'run':<10} {'work med':>8} {'mean':>7} {'p90':>7} {'tail':>5} {'stalls':>6} {'exch':>6}  |  "
          f"{'eff':>5} = {'share':>5} x {'ghosts':>6} x {'meet':>5}   {'lockstep':>8} {'slack':>6} {'orc500':>6} {'corr':>5}")
    rows = []
    for k in range(args.repeat):
        round_rows = []
        trip = peers.core_round_trip(args.build)  # the host's placement of the cores, this round
        print(f"{k:>5} the cores' cache-line round trip: {trip:.0f} ns", flush=True)
        for core in range(2):
            pss, ranks = run(1, f"{{{core}}}", f"solo{core}-{k}")
            round_rows.append(stats(f"1x1 core{core}", k, pss, *ranks[0]))
        with concurrent.futures.ThreadPoolExecutor(2) as pool:
            both = [pool.submit(run, 1, f"{{{c}}}", f"copy{c}-{k}") for c in range(2)]
            copies = [b.result() for b in both]
        copy_w = [x for _, ranks in copies for x in ranks[0][0]]
        copy_e = [x for _, ranks in copies for x in ranks[0][1]]
        round_rows.append(stats("copies", k, sum(p for p, _ in copies), copy_w, copy_e))
        pss, ranks = run(2, "cores", f"mpi2x1-{k}")
        (wa, ea), (wb, eb) = ranks
        n = min(len(wa), len(wb))
        r = stats("2x1", k, pss, wa[:n] + wb[:n], ea[:n] + eb[:n])
        mean_work = statistics.fmean(0.5 * (wa[s] + wb[s]) for s in range(n))
        slower = statistics.fmean(max(wa[s], wb[s]) for s in range(n))
        step = statistics.fmean(0.5 * (wa[s] + ea[s] + wb[s] + eb[s]) for s in range(n))  # a step's wall time
        solo_work = statistics.fmean(1e-6 * x["work_mean_us"] for x in round_rows[:2])
        solo_pss = statistics.fmean(x["particle_steps_per_second"] for x in round_rows[:2])
        r.update({"efficiency": pss / (2.0 * solo_pss),
                  "share": solo_work / (1e-6 * round_rows[2]["work_mean_us"]),
                  "ghosts": (1e-6 * round_rows[2]["work_mean_us"]) / mean_work,
                  "meet": mean_work / step,
                  "lockstep": slower / mean_work - 1.0,
                  "slack": with_slack(wa[:n], wb[:n]) / (n * mean_work) - 1.0,
                  "oracle500": with_oracle_balance(wa[:n], wb[:n], 500) / (n * mean_work) - 1.0,
                  "correlation": correlation(wa[:n], wb[:n])})
        round_rows.append(r)
        for x in round_rows:
            x["core_round_trip_ns"] = trip
            tail = (f"  |  {x['efficiency']:5.2f} = {x['share']:5.2f} x {x['ghosts']:6.2f} x {x['meet']:5.2f}   "
                    f"{x['lockstep']:8.3f} {x['slack']:6.3f} {x['oracle500']:6.3f} {x['correlation']:5.2f}") if x["run"] == "2x1" else ""
            print(f"{k:>5} {x['run']:<10} {x['work_median_us']:8.1f} {x['work_mean_us']:7.1f} {x['work_p90_us']:7.1f} "
                  f"{x['tail']:5.2f} {x['stalls_per_1000']:6.1f} {x['exchange_mean_us']:6.1f}{tail}", flush=True)
        rows += round_rows
    mpi = [x for x in rows if x["run"] == "2x1"]
    if len(mpi) > 1:
        print("median over rounds: " + ", ".join(
            f"{key} {statistics.median(x[key] for x in mpi):.3f}"
            for key in ("efficiency", "share", "ghosts", "meet", "lockstep", "slack", "oracle500")))
    path = os.path.join(args.out, "step_noise.csv")
    keys = ["round", "run", "particle_steps_per_second", "work_median_us", "work_mean_us", "work_p90_us", "tail",
            "stalls_per_1000", "stall_share", "exchange_mean_us", "efficiency", "share", "ghosts", "meet", "lockstep",
            "slack", "oracle500", "correlation", "core_round_trip_ns"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in keys})
    print(f"[step_noise] {path}")


if __name__ == "__main__":
    main()
