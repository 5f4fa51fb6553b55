#!/usr/bin/env python3
"""Calibrates COH2 and COH3 from a COH1 run, as the study does (seed §3.3): F° is the average
cohesion force of the liquid bridges and D° the average rupture distance, over a few snapshots.

    python3 scripts/calibrate_cohesion.py RUN_DIR [--snapshots K] [--contact-angle THETA]

Reads the first K snapshots (default 3) of RUN_DIR/snapshots; the bridge volume V of each bridge
is the last column of its contact history; D_rupt = (1 + θ/2) V^(1/3) (Lian et al. 1993, as the
capillary law). Prints F° and D° and the interaction keys to put in a COH2 or COH3 scene.
"""
import argparse
import glob
import os
import sys

import h5py
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--snapshots", type=int, default=3)
    ap.add_argument("--contact-angle", type=float, default=0.0, help="θ in radians (default 0, clean glass)")
    a = ap.parse_args()
    files = sorted(glob.glob(os.path.join(a.run, "snapshots", "step_*.h5")))[: a.snapshots]
    if not files:
        sys.exit(f"{a.run}/snapshots: no snapshots")
    forces, distances = [], []
    for path in files:
        with h5py.File(path, "r") as f:
            laws = f.attrs["laws"]
            laws = laws.decode() if isinstance(laws, bytes) else str(laws)
            if "capillary" not in laws:
                sys.exit(f"{path}: laws {laws}, not a COH1 (capillary) run")
            c = f["contacts"]
            fc = c["cohesion_force"][:]
            hist = c["history"][:] if "history" in c else None
            if hist is None or hist.size == 0:
                sys.exit(f"{path}: no contact history (bridge volumes)")
            hist = hist.reshape(len(fc), -1)
            volume = hist[:, -1]
            alive = (fc > 0) & (volume > 0)
            forces.append(fc[alive])
            distances.append((1.0 + 0.5 * a.contact_angle) * np.cbrt(volume[alive]))
            print(f"{os.path.basename(path)}: {alive.sum()} bridges, mean force {fc[alive].mean():.6g} N, "
                  f"mean rupture distance {distances[-1].mean():.6g} m")
    f0 = float(np.concatenate(forces).mean())
    d0 = float(np.concatenate(distances).mean())
    print(f"F0 = {f0:.6g} N (cohesion_force), D0 = {d0:.6g} m (cohesion_distance), over {len(files)} snapshots")
    print(f"interactions: - {{materials: [glass, glass], cohesion_force: {f0:.6g}, cohesion_distance: {d0:.6g}}}")


if __name__ == "__main__":
    main()
