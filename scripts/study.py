#!/usr/bin/env python3
"""Runs a study of direct shear tests: independent `sable run` processes, several at a time,
resumable, ending in plots.

    python3 scripts/study.py STUDY [--jobs N] [--root results/studies] [--sable build/release/sable]
    python3 scripts/study.py --list

A run is finished when its folder holds summary.json (written last by sable). Rerunning a study
skips finished runs; an unfinished folder (an interrupted run) is kept, renamed
<run>.interrupted-<k>, and the run starts again. Runs that share a preparation (same laws,
solid fraction, seed, normal stress) are ordered so that the first prepares the sample and the
others read it from the cache; runs that take a calibration or a preparation friction from another
run wait for it; every other run starts as soon as a process slot is free. Each process gets one OpenMP thread; --jobs defaults to the cores.
"""
import argparse
import json
import os
import subprocess
import sys
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

SCENE = "scenes/casagrande.yaml"
LAWS = {"CTC1": ["laws.normal=hertz"], "CTC2": ["laws.normal=linear"]}


def run(name, sets, prep, scene=SCENE, calibrate_from=None, friction_from=None):
    """prep: runs of the same prep share a prepared sample (the first prepares it, the others read
    it from the cache). calibrate_from: a COH1 run whose calibrated F0 and D0 this run takes (COH2,
    COH3). friction_from: a run whose preparation friction this run prepares with, without a
    search (the same protocol under another normal stress)."""
    return {"name": name, "sets": sets, "prep": prep, "scene": scene, "calibrate_from": calibrate_from,
            "friction_from": friction_from}


# First tries of the friction search for each target solid fraction: the response of the shipped
# preparation (docs/validation.md, part 2); the search brackets and refines from there.
FIRST_TRY = {"0.590": 0.06, "0.595": 0.04, "0.605": 0.008}


def studies():
    s = {}
    # Figures 2-4 of the study: both contact laws, dry and with COH1, COH2, COH3; sigma = 120 kPa,
    # c = 0.60. Samples are prepared dry: the four runs of a contact law share one. COH2 and COH3
    # take F0 and D0 calibrated from the COH1 run of the same contact law. One more run: eq. 7 as
    # the study wrote it, prepared with the real friction (it cannot reach c = 0.60, part 2).
    s["figures-2-4"] = []
    for law in ("CTC1", "CTC2"):
        s["figures-2-4"] += [
            run(f"{law}-dry", LAWS[law], f"{law}-c0.600"),
            run(f"{law}-COH1", LAWS[law], f"{law}-c0.600", "scenes/casagrande-coh1.yaml"),
            run(f"{law}-COH2", LAWS[law], f"{law}-c0.600", "scenes/casagrande-coh2.yaml", f"{law}-COH1"),
            run(f"{law}-COH3", LAWS[law], f"{law}-c0.600", "scenes/casagrande-coh3.yaml", f"{law}-COH1")]
    s["figures-2-4"].append(run("CTC2-dry-eq7", LAWS["CTC2"] + EQ7, "eq7"))
    # Figures 5-6: CTC2 dry at four solid fractions.
    s["figures-5-6"] = [run(f"CTC2-dry-c{c}", LAWS["CTC2"] + target(c), f"CTC2-c{c}")
                        for c in ("0.590", "0.595", "0.600", "0.605")]
    # Mohr-Coulomb envelope: four normal stresses, dry and wet. At 120 kPa the sample of c = 0.60;
    # at the others the same protocol (its preparation friction) consolidated under that stress.
    s["mohr-coulomb"] = []
    for k in (30, 60, 120, 240):
        sig = [f"direct_shear.normal_stress={k}.0e3"]
        base = None if k == 120 else "CTC2-dry-s120kPa"
        prep = "CTC2-c0.600" if k == 120 else f"s{k}"
        s["mohr-coulomb"] += [
            run(f"CTC2-dry-s{k}kPa", LAWS["CTC2"] + sig, prep, friction_from=base),
            run(f"CTC2-COH1-s{k}kPa", LAWS["CTC2"] + sig, prep, "scenes/casagrande-coh1.yaml", friction_from=base)]
    # Convergence: halve V_shear and the shear's time step on the same sample; three seeds for the
    # scatter between samples of the same solid fraction.
    s["convergence"] = ([run("base", LAWS["CTC2"], "CTC2-c0.600"),
                         run("half-velocity", LAWS["CTC2"] + ["direct_shear.shear.velocity=0.01"], "CTC2-c0.600"),
                         run("half-dt", LAWS["CTC2"] + ["direct_shear.shear.time_step=0.5e-6"], "CTC2-c0.600")] +
                        [run(f"seed{k}", LAWS["CTC2"] + [f"direct_shear.sample.seed={k}"], f"seed{k}")
                         for k in (2, 3)])
    # Speed against error (issue 5): the shear's time step, the shear velocity and the contact law,
    # each run on its law's cached sample, against that law's run at dt = 0.25e-6 s (the reference).
    # CTC2-noise differs from CTC2-dt1 by 5e-9 of the shear velocity: the chaos floor under which
    # no difference means anything. Table and Pareto plot: scripts/plot_speed_error_shear.py.
    def shear(dt=None, v=None, skin=None):
        out = []
        if dt:
            out.append(f"direct_shear.shear.time_step={dt}")
        if v:
            out.append(f"direct_shear.shear.velocity={v}")
        if skin:
            out.append(f"direct_shear.shear.skin={skin}")
        return out
    # Listed so that two process slots stay busy: a short run first for each sample (the others wait
    # for it to load the cache), then the longest.
    points = [("CTC2", "v0.1", shear(v="0.1")), ("CTC1", "v0.05", shear(v="0.05")),
              ("CTC2", "dt0.25", shear(dt="0.25e-6")), ("CTC1", "dt0.25", shear(dt="0.25e-6")),
              ("CTC2", "dt0.5", shear(dt="0.5e-6")), ("CTC1", "dt0.5", shear(dt="0.5e-6")), ("CTC1", "dt1", []),
              ("CTC2", "dt1", []), ("CTC2", "noise", shear(v="0.0200000001")), ("CTC2", "dt2", shear(dt="2.0e-6")),
              ("CTC2", "v0.05", shear(v="0.05")), ("CTC2", "dt4", shear(dt="4.0e-6")),
              ("CTC2", "dt2-v0.05", shear(dt="2.0e-6", v="0.05")),
              # The skin (the scene's is 0.3 mm): list length against rebuild frequency, same physics.
              # skin0.3 is CTC2-dt1's scene again (the same bits from one build), timed beside the other skins.
              ("CTC2", "skin0.1", shear(skin="0.1e-3")), ("CTC2", "skin1", shear(skin="1.0e-3")),
              ("CTC2", "skin0.3", shear(skin="0.3e-3")),
              ("CTC2", "dt2-v0.05-skin0.1", shear(dt="2.0e-6", v="0.05", skin="0.1e-3"))]
    s["speed-error"] = [run(f"{law}-{name}", LAWS[law] + sets, f"{law}-c0.600") for law, name, sets in points]
    for k, runs in s.items():
        for r in runs:
            r["study"] = k
    # Every batch at once, the most runs in flight; each run still lands in its own study's folder.
    s["all"] = [r for k in ("figures-2-4", "figures-5-6", "convergence", "mohr-coulomb") for r in s[k]]
    return s


EQ7 = ["laws.tangential=regularized", "direct_shear.preparation.target_solid_fraction=none",
       "direct_shear.preparation.friction=0.3"]


def target(c):
    sets = [f"direct_shear.preparation.target_solid_fraction={c}"]
    if c in FIRST_TRY:
        sets.append(f"direct_shear.preparation.friction={FIRST_TRY[c]}")
    return sets


def dependencies(runs):
    """What each run waits for: the run that prepares its sample, the run it is calibrated from
    and the run whose preparation friction it takes."""
    first = {}
    for r in runs:
        first.setdefault(r["prep"], r["name"])
    return {r["name"]: [d for d in (first[r["prep"]], r["calibrate_from"], r["friction_from"])
                        if d and d != r["name"]] for r in runs}


def schedule(runs, jobs, execute):
    """Runs each run as soon as what it waits for has finished, at most `jobs` at a time; a run
    whose dependency failed fails without running. Yields (name, status) as runs end."""
    deps = dependencies(runs)
    status = {}
    pending = list(runs)
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        running = {}
        while pending or running:
            for r in list(pending):
                if len(running) >= max(1, jobs):
                    break
                failed = [d for d in deps[r["name"]] if status.get(d, "").startswith("FAILED")]
                if failed:
                    pending.remove(r)
                    status[r["name"]] = f"FAILED (waits for {failed[0]}, which failed)"
                    yield r["name"], status[r["name"]]
                elif all(d in status for d in deps[r["name"]]):
                    pending.remove(r)
                    running[pool.submit(execute, r)] = r["name"]
            if not running:
                for r in pending:  # what they wait for is not in this study
                    status[r["name"]] = "FAILED (waits for a run outside this study)"
                    yield r["name"], status[r["name"]]
                pending = []
                continue
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for f in done:
                name = running.pop(f)
                status[name] = f.result()[1]
                yield name, status[name]


def preparation_friction(root, source):
    """The preparation friction of a finished run, as --set values for a run without a search."""
    try:
        with open(os.path.join(root, source, "summary.json")) as j:
            mu = json.load(j)["preparation_friction"]
    except (OSError, KeyError, ValueError):
        return None
    return ["direct_shear.preparation.target_solid_fraction=none", f"direct_shear.preparation.friction={mu!r}"]


def calibration(root, source):
    """F° and D° from a finished COH1 run (scripts/calibrate_cohesion.py), as --set values."""
    here = os.path.dirname(os.path.abspath(__file__))
    p = subprocess.run([sys.executable, os.path.join(here, "calibrate_cohesion.py"), os.path.join(root, source)],
                       capture_output=True, text=True)
    for line in p.stdout.splitlines():
        if line.startswith("F0 = "):
            f0 = line.split()[2]
            d0 = line.split("D0 = ")[1].split()[0]
            return [f"interactions.0.cohesion_force={f0}", f"interactions.0.cohesion_distance={d0}"]
    return None


def execute(r, root, sable):
    root = os.path.join(root, r["study"])
    out = os.path.join(root, r["name"])
    if os.path.exists(os.path.join(out, "summary.json")):
        return r["name"], "finished earlier"
    if os.path.exists(out):
        k = 1
        while os.path.exists(f"{out}.interrupted-{k}"):
            k += 1
        os.rename(out, f"{out}.interrupted-{k}")
    sets = list(r["sets"])
    if r["calibrate_from"]:
        cal = calibration(root, r["calibrate_from"])
        if cal is None:
            return r["name"], f"FAILED (no calibration from {r['calibrate_from']})"
        sets += cal
    if r["friction_from"]:
        mu = preparation_friction(root, r["friction_from"])
        if mu is None:
            return r["name"], f"FAILED (no preparation friction from {r['friction_from']})"
        sets += mu
    cmd = [sable, "run", r["scene"], "--out", out, "--no-progress"]
    for s in sets:
        cmd += ["--set", s]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    os.makedirs(root, exist_ok=True)
    with open(os.path.join(root, r["name"] + ".log"), "w") as log:
        p = subprocess.run(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
    return r["name"], "done" if p.returncode == 0 else f"FAILED (exit {p.returncode}, see {r['name']}.log)"


def fit_line(x, y):
    """Least squares y = a x + b, with the coefficient of determination R²."""
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((xi - mx) ** 2 for xi in x)
    a = sum((xi - mx) * (yi - my) for xi, yi in zip(x, y)) / sxx
    b = my - a * mx
    ss_res = sum((yi - (a * xi + b)) ** 2 for xi, yi in zip(x, y))
    ss_tot = sum((yi - my) ** 2 for yi in y)
    return a, b, 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0


def mohr_coulomb(done, root):
    """tau = tan(phi) sigma + C for the peak and the residual strength, dry and wet apart."""
    import math

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    groups = {}
    for r in done:
        with open(os.path.join(r, "summary.json")) as j:
            s = json.load(j)
        kind = "dry" if s["laws"].endswith("/none") else "wet (" + s["laws"].split("/")[-1] + ")"
        groups.setdefault(kind, []).append((s["normal_stress"], s["peak_shear_stress"], s["residual_shear_stress"]))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    lines = ["sample,strength,phi [deg],C [Pa],R2 [-],points"]
    for kind, pts in sorted(groups.items()):
        if len(pts) < 2:
            continue
        pts.sort()
        sig = [p[0] for p in pts]
        for k, label in ((1, "peak"), (2, "residual")):
            tau = [p[k] for p in pts]
            a, b, r2 = fit_line(sig, tau)
            phi = math.degrees(math.atan(a))
            lines.append(f"{kind},{label},{phi:.6g},{b:.6g},{r2:.6g},{len(pts)}")
            h = ax.plot([1e-3 * x for x in sig], [1e-3 * t for t in tau], "o" if k == 1 else "s", mfc="none")
            xs = [0.0, max(sig)]
            ax.plot([1e-3 * x for x in xs], [1e-3 * (a * x + b) for x in xs], "--", color=h[0].get_color(),
                    label=f"{kind} {label}: φ = {phi:.1f}°, C = {1e-3 * b:.2f} kPa, R² = {r2:.3f}")
            print(f"[study] Mohr-Coulomb {kind} {label}: phi = {phi:.2f} deg, C = {b:.1f} Pa, R2 = {r2:.4f}")
    ax.set_xlabel("normal stress σ (kPa)")
    ax.set_ylabel("shear strength τ (kPa)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(root, f"mohr_coulomb.{ext}"))
    with open(os.path.join(root, "mohr_coulomb.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")


def report(study, runs, root):
    """Plots, summary.csv and (Mohr-Coulomb) the envelope of a study's finished runs."""
    runs = [os.path.join(root, r["name"]) for r in runs]
    done = [r for r in runs if os.path.exists(os.path.join(r, "summary.json"))]
    if not done:
        return
    here = os.path.dirname(os.path.abspath(__file__))
    subprocess.run([sys.executable, os.path.join(here, "plot_shear.py"), *done, "--out", root], check=False)
    table = os.path.join(root, "summary.csv")
    with open(table, "w") as f:
        keys = ["run", "laws", "normal_stress", "solid_fraction", "preparation_friction", "peak_shear_stress",
                "residual_shear_stress", "final_height_change", "shear_velocity", "time_step", "seed", "wall_seconds"]
        f.write(",".join(keys) + "\n")
        for r in done:
            with open(os.path.join(r, "summary.json")) as j:
                s = json.load(j)
            s["run"] = os.path.basename(r)
            f.write(",".join(str(s[k]) for k in keys) + "\n")
    print(f"[study] summary: {table}")
    if study == "mohr-coulomb" and len(done) >= 2:
        mohr_coulomb(done, root)
    if study == "speed-error":
        subprocess.run([sys.executable, os.path.join(here, "plot_speed_error_shear.py"), root], check=False)


def main():
    all_studies = studies()
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("study", nargs="?", choices=sorted(all_studies))
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--root", default="results/studies")
    ap.add_argument("--sable", default="build/release/sable")
    a = ap.parse_args()
    if a.list or not a.study:
        for k, v in sorted(all_studies.items()):
            print(f"{k}: " + ", ".join(r["name"] for r in v))
        return
    if not os.path.exists(a.sable):
        sys.exit(f"{a.sable}: not built (cmake --preset release && cmake --build build/release)")
    failed = False
    for name, status in schedule(all_studies[a.study], a.jobs, lambda r: execute(r, a.root, a.sable)):
        print(f"[study] {name}: {status}", flush=True)
        failed = failed or status.startswith("FAILED")
    for study in sorted({r["study"] for r in all_studies[a.study]}):
        report(study, [r for r in all_studies[a.study] if r["study"] == study], os.path.join(a.root, study))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
