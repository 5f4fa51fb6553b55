#!/usr/bin/env python3
"""How far apart a rank's threads worked, step by step, from `sable run --step-times` files.

For each step_times.rank<R>.csv given (a run with OMP_NUM_THREADS >= 2 on a scene large enough
to split its traversals), over the steps whose traversal the threads split:

  contact   the step's contact phase (the traversal, and the next kick-drift fused into it), µs
  busy      each thread's seconds of work in it (waits left out), the median over the steps, µs
  spread    the slowest thread's work minus the fastest's, median and mean over the steps, µs:
            what the shares (or the host) left unbalanced; the fastest thread waits about that
  idle      the mean over the steps of (slowest − mean) / contact: the share of the contact
            phase the threads spent waiting for the slowest (0 when perfectly balanced)

Figures: docs/performance.md, session 29.
    sable run SCENE --step-times --out D ; python3 bench/thread_spread.py D/step_times.rank0.csv
"""
import csv
import statistics
import sys


def read(path):
    with open(path) as f:
        rows = [line for line in f if not line.startswith("#")]
    table = list(csv.reader(rows))
    header, body = table[0], table[1:]
    threads = [k for k, name in enumerate(header) if name.startswith("thread_")]
    if not threads:
        raise SystemExit(f"{path}: no thread_<t> columns (one thread ran every traversal)")
    contact = header.index("contact_forces")
    steps = []
    for row in body:
        cells = [row[k] for k in threads]
        if any(c == "" for c in cells):
            continue
        steps.append((float(row[contact]), [float(c) for c in cells]))
    if not steps:
        raise SystemExit(f"{path}: no step with every thread's seconds")
    return len(threads), steps


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(sys.argv) >= 2 else 2
    print(f"{'file':40s} {'steps':>6s} {'contact':>8s} {'busy (median per thread)':>26s} {'spread med':>10s} {'mean':>6s} {'idle':>6s}")
    for path in sys.argv[1:]:
        n, steps = read(path)
        contact = statistics.median(c for c, _ in steps)
        busy = [statistics.median(b[t] for _, b in steps) for t in range(n)]
        spread = [max(b) - min(b) for _, b in steps]
        idle = statistics.fmean((max(b) - statistics.fmean(b)) / c for c, b in steps if c > 0)
        print(f"{path[-40:]:40s} {len(steps):6d} {1e6 * contact:8.1f} {' '.join(f'{1e6 * x:6.1f}' for x in busy):>26s} "
              f"{1e6 * statistics.median(spread):10.1f} {1e6 * statistics.fmean(spread):6.1f} {idle:6.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
