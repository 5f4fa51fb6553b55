#!/usr/bin/env python3
"""Speed against error for the Casagrande test: the finished runs of `scripts/study.py speed-error`
against their law's reference (its finest time step at V = 0.02 m/s), as a table and a Pareto plot.

    /usr/bin/python3 scripts/plot_speed_error_shear.py results/studies/speed-error [--figure PATH]

Errors: |x - x_ref| / |x_ref| for the peak shear stress, the residual shear stress (mean over the
last fifth of the shear) and the height change at the end (6 mm). Time to solution: the shear
stage's wall time of the run (summary.json, one OpenMP thread per run, two runs at a time on the
2-core machine). The time step is given as a fraction of `sable check`'s stable limit for the law.
The run CTC2-noise differs from CTC2-dt1 by 5e-9 of the shear velocity: their difference is the
chaotic scatter of one sample, the floor below which no error is meaningful.
"""
import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QUANTITIES = (("peak_shear_stress", "peak τ"), ("residual_shear_stress", "residual τ"),
              ("final_height_change", "Δh at 6 mm"))


def stable_limit(sable, normal):
    out = subprocess.run([sable, "check", os.path.join(ROOT, "scenes", "casagrande.yaml"), "--set",
                          f"laws.normal={normal}"], capture_output=True, text=True).stdout
    for line in out.splitlines():
        if line.startswith("stable limit"):
            return float(line.split()[2])
    sys.exit(f"sable check gave no stable limit for laws.normal={normal}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("root")
    ap.add_argument("--figure", help="Pareto plot (default: ROOT/speed_error_shear.png)")
    ap.add_argument("--sable", default=os.path.join(ROOT, "build", "release", "sable"))
    a = ap.parse_args()
    runs = {}
    for name in sorted(os.listdir(a.root)):
        path = os.path.join(a.root, name, "summary.json")
        if os.path.exists(path):
            with open(path) as f:
                runs[name] = json.load(f)
    if not runs:
        sys.exit(f"{a.root}: no finished runs")
    # Each law's reference: its finest time step at the study's shear velocity.
    refs = {}
    for name, s in runs.items():
        law = name.split("-")[0]
        if "noise" in name or abs(s["shear_velocity"] - 0.02) > 1e-12:
            continue
        if law not in refs or s["time_step"] < runs[refs[law]]["time_step"]:
            refs[law] = name
    limits = {}
    rows = []
    for name, s in runs.items():
        law = name.split("-")[0]
        if law not in refs:
            continue
        ref = runs[refs[law]]
        normal = s["laws"].split("/")[0]
        if normal not in limits:
            limits[normal] = stable_limit(a.sable, normal)
        errs = [abs(s[k] - ref[k]) / abs(ref[k]) for k, _ in QUANTITIES]
        packing = s.get("packing_step")  # runs before it was recorded lack it
        rows.append({"run": name, "law": law, "dt": s["time_step"], "fraction": s["time_step"] / limits[normal],
                     "packing": s["time_step"] / packing if packing else None,
                     # older summaries lack the skin: theirs was the scene's 0.3 mm
                     "v": s["shear_velocity"], "skin": s.get("skin", 0.3e-3), "steps": s["steps"], "seconds": s["wall_seconds"],
                     "values": [s[k] for k, _ in QUANTITIES], "errors": errs, "reference": name == refs[law]})
    rows.sort(key=lambda r: (r["law"], -r["seconds"]))
    floor = None
    if "CTC2-noise" in runs and "CTC2-dt1" in runs:
        floor = [abs(runs["CTC2-noise"][k] - runs["CTC2-dt1"][k]) / abs(runs["CTC2-dt1"][k]) for k, _ in QUANTITIES]

    head = ("| run | dt (s) | dt / stable limit | dt / packing step | V (m/s) | skin (mm) | steps | time to solution (s) | "
            "peak τ (kPa) | residual τ (kPa) | Δh (mm) | error peak | error residual | error Δh |")
    lines = [head, "|" + "---|" * 14]
    csv = ["run,law,time_step,fraction_of_stable_limit,shear_velocity,skin,steps,wall_seconds,peak,residual,height_change,"
           "error_peak,error_residual,error_height_change"]
    for r in rows:
        v = r["values"]
        e = ["reference"] * 3 if r["reference"] else [f"{100 * x:.1f} %" for x in r["errors"]]
        packing = f"{r['packing']:.2f}" if r["packing"] else "—"
        lines.append(f"| {r['run']} | {r['dt']:.2g} | {r['fraction']:.2f} | {packing} | {r['v']:g} | {1e3 * r['skin']:g} | {r['steps']} | "
                     f"{r['seconds']:.0f} | {1e-3 * v[0]:.1f} | {1e-3 * v[1]:.1f} | {1e3 * v[2]:.3f} | "
                     f"{e[0]} | {e[1]} | {e[2]} |")
        csv.append(",".join(str(x) for x in [r["run"], r["law"], r["dt"], r["fraction"], r["v"], r["skin"],
                                             r["steps"], r["seconds"], *v, *r["errors"]]))
    if floor:
        lines.append(f"\nChaos floor (CTC2-noise against CTC2-dt1): peak {100 * floor[0]:.1f} %, residual "
                     f"{100 * floor[1]:.1f} %, Δh {100 * floor[2]:.1f} %.")
    print("\n".join(lines))
    with open(os.path.join(a.root, "speed_error_shear.csv"), "w") as f:
        f.write("\n".join(csv) + "\n")
    with open(os.path.join(a.root, "speed_error_shear.md"), "w") as f:
        f.write("\n".join(lines) + "\n")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for law, marker in (("CTC1", "s"), ("CTC2", "o")):
        pts = [r for r in rows if r["law"] == law and not r["reference"]]
        if not pts:
            continue
        ax.scatter([r["seconds"] for r in pts], [100 * max(r["errors"]) for r in pts], marker=marker,
                   label=f"{law} (largest of the three errors)")
        for r in pts:
            ax.annotate(r["run"].split("-", 1)[1], (r["seconds"], 100 * max(r["errors"])), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
    if floor:
        ax.axhline(100 * max(floor), color="grey", ls="--", lw=1, label="chaos floor (one sample)")
    ax.set_xscale("log")
    ax.set_yscale("log")  # from the chaos floor (~1 %) to a failed run (~100 %)
    ax.set_xlabel("time to solution of the shear (s, one core)")
    ax.set_ylabel("error against the law's finest-step run (%)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.figure or os.path.join(a.root, "speed_error_shear.png"), dpi=130)


if __name__ == "__main__":
    main()
