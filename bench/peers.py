#!/usr/bin/env python3
"""sable against its peers on the same work, on this machine, in one invocation.

Case "beads" of issue 5: the settled packing of 3600 glass beads (d = 3.0 ± 0.1 mm, rho = 2546 kg/m3,
Y = 62 GPa, nu = 0.25, mu = 0.3, e = 0.5) in a 60 x 60 mm walled box, Hertz with tangential history
(Mindlin), dt = 1e-6 s, skin 0.3 mm, timed while the floor shears it along x at 0.01 m/s.

The same packing goes to both codes (build/bench-cache/beads_settled.csv, made by
sable_bench_throughput); each run is a separate process so that its peak memory is its own
(/usr/bin/time). Throughput = particles x steps / loop time. Printed: throughput per code and core
count (the best of --repeat interleaved runs: the machine is shared; on one core, round r pins every
code to core r mod the machine's cores, so that each code's best comes from the same cores), the
ratio sable/LAMMPS, peak
memory per particle, and the agreement of the two runs over the timed window (translational kinetic
energy, the floor's force), which says the work is the same.

Case "wide": 25 000 grains of d = 0.4-4 mm uniform by mass (a size ratio of 10, settled once by
sable_bench_throughput --cases wide), the same glass and laws, dt = 0.6 of the smallest grain's
Rayleigh step; LAMMPS with its multi neighbor search (two size collections).

Usage: /usr/bin/python3 bench/peers.py [--steps 2000] [--cores 1,2] [--cases beads,large,wide]
       [--peers lammps,liggghts] [--out build/peers]
Installs Debian's lammps and liggghts packages if `lmp` or `liggghts` is missing (apt-get; needs root).

LIGGGHTS 3.8 (Debian) runs the same packing with its own Hertz model (`pair_style gran model hertz
tangential history`, walls `fix wall/gran ... primitive`, `hard_particles yes` for Y = 62 GPa): its
damping and tangential stiffness follow its own formulas from (Y, nu, e, mu), so only the kinetic
energy is compared, as a check that it runs the same scene (its wall forces are not exposed as
simply as LAMMPS' and sable's).
"""
import argparse
import csv
import math
import os
import re
import shutil
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RHO, YOUNG, POISSON, MU, E_REST = 2546.0, 62e9, 0.25, 0.3, 0.5  # seed Table 1; issue 5
DT, SKIN, SHEAR, SIDE = 1e-6, 3e-4, 0.01, 0.06  # SIDE: the beads' box; "large" tiles it
EVERY = 200  # steps between samples of the physics comparison


def two_counts(ap, text, flag, form):
    """'AxB' with A, B >= 1, or the argument parser's usage error naming the flag (bench/scaling.py,
    bench/step_noise.py)."""
    parts = text.split("x")
    if len(parts) != 2 or not all(p.isdigit() and int(p) >= 1 for p in parts):
        ap.error(f"{flag}: '{text}' is not {form} with both at least 1")
    return int(parts[0]), int(parts[1])


def sh(cmd, **kw):
    return subprocess.run(cmd, check=True, text=True, capture_output=True, **kw)


def ensure_installed(program, package):
    if shutil.which(program):
        return
    print(f"[peers] installing Debian's {package} package", file=sys.stderr)
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    subprocess.run(["apt-get", "install", "-y", "-q", package], check=True, env=env)


def packing(build, case="beads"):
    """A settled packing of sable_bench_throughput (beads: 3600 beads; wide: 25 000 grains of
    d = 0.4-4 mm uniform by mass, a size ratio of 10), made once and cached."""
    path = os.path.join(ROOT, "build", "bench-cache", f"{case}_settled.csv")
    if not os.path.exists(path):
        print(f"[peers] settling the {case} packing once (sable_bench_throughput)", file=sys.stderr)
        done = subprocess.run([os.path.join(build, "bench", "sable_bench_throughput"), "--cases", case, "--threads",
                               "1", "--steps", "20", "--cache", os.path.dirname(path)], cwd=ROOT)
        if done.returncode != 0 or not os.path.exists(path):
            sys.exit(f"[peers] settling the {case} packing failed (sable_bench_throughput exit {done.returncode}, "
                     "its message above); nothing was timed")
    return [tuple(map(float, l.split())) for l in open(path) if l.strip()]


def core_round_trip(build):
    """ns for a cache line between cores 0 and 1 and back (bench/core_latency.cpp), or nan (one core,
    or the tool not built). Under a virtual machine the host moves the two cores between places
    100 and 455 ns apart (docs/performance.md, session 24), and threads that share the grains pay
    that distance at every line the other core wrote last: bench/scaling.py and step_noise.py
    measure it at the start of each round."""
    tool = os.path.join(build, "bench", "sable_bench_core_latency")
    if (os.cpu_count() or 1) < 2 or not os.access(tool, os.X_OK):
        return float("nan")
    out = subprocess.run([tool, "0", "1", "100000"], capture_output=True, text=True)
    m = re.search(r"([0-9.]+) ns a round trip", out.stdout)
    return float(m.group(1)) if out.returncode == 0 and m else float("nan")


def timed(cmd, env=None, cwd=None):
    """Runs cmd under GNU time; returns (stdout+stderr text, peak resident memory in bytes)."""
    out = subprocess.run(["/usr/bin/time", "-f", "PEAK_RSS_KB %M"] + cmd, text=True, capture_output=True, env=env,
                         cwd=cwd)
    text = out.stdout + out.stderr
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({out.returncode}):\n{text[-3000:]}")
    rss = max(int(m) for m in re.findall(r"PEAK_RSS_KB (\d+)", text)) * 1024
    return text, rss


# ---- LAMMPS ------------------------------------------------------------------------------------

def lammps_neighbor(grains):
    """LAMMPS' best neighbor search for the sizes: `bin` for one size, `multi` with two collections
    (small grains, the rest) for a wide distribution (LAMMPS >= 2021, Shire et al.'s method)."""
    radii = [r for (_, _, _, r) in grains]
    lo, hi = min(radii), max(radii)
    if hi < 2 * lo:
        return f"neighbor {SKIN:g} bin\nneigh_modify delay 0 every 1 check yes"
    return (f"neighbor {SKIN:g} multi\nneigh_modify delay 0 every 1 check yes collection/interval 2 "
            f"{4 * lo:.6g} {2 * hi * 1.001:.6g}")


def rayleigh_step(radius):
    """Rayleigh's time step of a glass bead of this radius (physics.md)."""
    shear_modulus = YOUNG / (2 * (1 + POISSON))
    return math.pi * radius * math.sqrt(RHO / shear_modulus) / (0.1631 * POISSON + 0.8766)


def tiled(grains, nx, ny):
    """Case "large": the settled packing repeated nx x ny times side by side (the walls between go)."""
    return [(x + i * SIDE, y + j * SIDE, z, r) for i in range(nx) for j in range(ny) for (x, y, z, r) in grains]


def write_data_file(path, grains, lx, ly, atoms_header):
    """The packing as a LAMMPS-family data file (id type diameter density x y z): LAMMPS' atom style
    sphere and LIGGGHTS' granular share the columns; only the Atoms header differs."""
    with open(path, "w") as f:
        f.write(f"beads for sable/bench/peers.py\n\n{len(grains)} atoms\n1 atom types\n\n")
        f.write(f"-0.002 {lx + 0.002} xlo xhi\n-0.002 {ly + 0.002} ylo yhi\n-0.002 0.08 zlo zhi\n\n{atoms_header}\n\n")
        for k, (x, y, z, r) in enumerate(grains):
            f.write(f"{k + 1} 1 {2 * r:.17g} {RHO:.17g} {x:.17g} {y:.17g} {z:.17g}\n")


def lammps_inputs(work, grains, steps, lx, ly, dt=DT):
    write_data_file(os.path.join(work, "beads.data"), grains, lx, ly, "Atoms # sphere")
    law = f"hertz/material {YOUNG:g} {E_REST:g} {POISSON:g} tangential mindlin NULL 1.0 {MU:g} damping tsuji"
    with open(os.path.join(work, "in.beads"), "w") as f:
        f.write(f"""units si
atom_style sphere
boundary f f f
comm_modify vel yes
read_data beads.data
pair_style granular
pair_coeff * * {law}
fix integrate all nve/sphere
fix g all gravity 9.81 vector 0 0 -1
fix floor all wall/gran granular {law} zplane 0.0 NULL shear x {SHEAR:g} contacts
fix xw all wall/gran granular {law} xplane 0.0 {lx:g}
fix yw all wall/gran granular {law} yplane 0.0 {ly:g}
{lammps_neighbor(grains)}
timestep {dt:g}
compute ke all ke
compute floor all reduce sum f_floor[2] f_floor[3] f_floor[4]
thermo_style custom step c_ke c_floor[1] c_floor[2] c_floor[3]
thermo_modify format float %.10g
thermo {EVERY}
run {steps}
""")


def run_peer(program_and_input, work, cores, steps, sample, core=None):
    """Runs a LAMMPS-family code (LAMMPS, LIGGGHTS) on `cores` ranks (one rank: pinned to `core` if
    given); sample(fields of a thermo line) gives (kinetic energy, floor force x, floor force z) or
    None for other lines."""
    cmd = program_and_input + ["-log", "none"]
    if core is not None:
        cmd = ["taskset", "-c", str(core)] + cmd
    if cores > 1:
        cmd = ["mpirun", "--allow-run-as-root", "-np", str(cores), "--bind-to", "core"] + cmd
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    text, rss = timed(cmd, env=env, cwd=work)
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    loop, atoms = float(m.group(1)), int(m.group(4))
    series = {}
    for line in text.splitlines():
        f = line.split()
        q = sample(f) if f and f[0].isdigit() else None
        if q:
            series[int(f[0])] = q
    return atoms * steps / loop, rss, series


def run_lammps(work, cores, steps, core=None):
    # c_floor is the floor's force on the grains; sable reports the grains' force on the floor.
    return run_peer(["lmp", "-in", "in.beads"], work, cores, steps,
                    lambda f: (float(f[1]), -float(f[2]), -float(f[4])) if len(f) == 5 else None, core)


# ---- LIGGGHTS ----------------------------------------------------------------------------------

def liggghts_inputs(work, grains, steps, lx, ly, dt=DT):
    write_data_file(os.path.join(work, "beads.liggghts.data"), grains, lx, ly, "Atoms")
    model = "model hertz tangential history"
    walls = "\n".join(f"fix {name} all wall/gran {model} primitive type 1 {plane}" for name, plane in (
        ("floor", f"zplane 0.0 shear x {SHEAR:g}"), ("x0", "xplane 0.0"), ("x1", f"xplane {lx:g}"),
        ("y0", "yplane 0.0"), ("y1", f"yplane {ly:g}")))
    with open(os.path.join(work, "in.beads.liggghts"), "w") as f:
        f.write(f"""atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
hard_particles yes
read_data beads.liggghts.data
neighbor {SKIN:g} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {YOUNG:g}
fix m2 all property/global poissonsRatio peratomtype {POISSON:g}
fix m3 all property/global coefficientRestitution peratomtypepair 1 {E_REST:g}
fix m4 all property/global coefficientFriction peratomtypepair 1 {MU:g}
pair_style gran {model}
pair_coeff * *
timestep {dt:g}
fix g all gravity 9.81 vector 0 0 -1
{walls}
fix integrate all nve/sphere
compute ke all ke
thermo_style custom step atoms c_ke
thermo_modify format float %.10g
thermo {EVERY}
run {steps}
""")


def run_liggghts(work, cores, steps, core=None):
    return run_peer(["liggghts", "-in", "in.beads.liggghts"], work, cores, steps,
                    lambda f: (float(f[2]), float("nan"), float("nan")) if len(f) == 3 and f[1].isdigit() else None,
                    core)


# ---- sable -------------------------------------------------------------------------------------

def sable_scene(work, grains, steps, lx, ly, dt=DT, energy_accounts=False):
    """The case as a sable scene. LAMMPS books no energies, so by default neither does sable
    (output.energy_accounts: false, the same motion to the bit; docs/performance.md)."""
    with open(os.path.join(work, "grains.csv"), "w") as f:
        f.write("# x y z radius (m)\n")
        for (x, y, z, r) in grains:
            f.write(f"{x:.17g} {y:.17g} {z:.17g} {r:.17g}\n")
    path = os.path.join(work, "beads.yaml")
    with open(path, "w") as f:
        f.write(f"""# Written by bench/peers.py: the peer comparison's case "beads".
name: peer-beads
domain: {{min: [-0.002, -0.002, -0.002], max: [{lx + 0.002}, {ly + 0.002}, 0.08]}}
gravity: [0, 0, -9.81]
time_step: {dt:g}
skin: {SKIN:g}
materials:
  glass: {{density: {RHO:g}, young: {YOUNG:g}, poisson: {POISSON:g}}}
laws: {{normal: hertz, tangential: spring, cohesion: none}}
interactions:
  - {{materials: all, friction: {MU:g}, restitution: {E_REST:g}}}
walls:
  - {{name: floor, material: glass, plane: {{point: [0, 0, 0], normal: [0, 0, 1]}}, motion: {{velocity: [{SHEAR:g}, 0, 0]}}}}
  - {{name: x0, material: glass, plane: {{point: [0, 0, 0], normal: [1, 0, 0]}}}}
  - {{name: x1, material: glass, plane: {{point: [{lx:g}, 0, 0], normal: [-1, 0, 0]}}}}
  - {{name: y0, material: glass, plane: {{point: [0, 0, 0], normal: [0, 1, 0]}}}}
  - {{name: y1, material: glass, plane: {{point: [0, {ly:g}, 0], normal: [0, -1, 0]}}}}
stages:
  - {{name: shear, duration: {steps * dt:.17g}}}
output: {{series_every: {EVERY}, snapshot_every: 0, energy_accounts: {'true' if energy_accounts else 'false'}}}
particles:
  - file: {{path: grains.csv, material: glass}}
""")
    return path


def weak_args(ap, args, program):
    """The checks of the weak 2 x 1 benches (bench/step_noise.py, bench/ab_weak.py) before anything
    runs: --repeat and --particle-steps at least 1, two cores; returns --weak-tiles as (nx, ny)."""
    if args.repeat < 1:
        ap.error(f"--repeat {args.repeat}: must be at least 1")
    if not args.particle_steps >= 1:
        ap.error(f"--particle-steps {args.particle_steps}: must be at least 1")
    wx, wy = two_counts(ap, args.weak_tiles, "--weak-tiles", "NXxNY")
    if (os.cpu_count() or 1) < 2:
        sys.exit(f"{program}: needs two cores")
    return wx, wy


def weak_steps(grains, particle_steps):
    """Steps of a weak-case run of `grains`: at least `particle_steps` particle-steps, 400 steps."""
    return max(400, -(-int(particle_steps) // grains))


def weak_scene(base, cores, wx, wy, out, particle_steps):
    """The weak case on `cores` cores (the packing `base` tiled wx x wy a core, side by side along
    x), written under `out`: its folder, its steps and its scene file."""
    grains = tiled(base, cores * wx, wy)
    work = os.path.join(out, f"weak-{len(grains)}")
    os.makedirs(work, exist_ok=True)
    steps = weak_steps(len(grains), particle_steps)
    return work, steps, sable_scene(work, grains, steps, cores * wx * SIDE, wy * SIDE)


def run_sable(sable, scene, out, cores, ranks, steps, places="cores", extra=(), env_extra=None):
    """places: OpenMP's OMP_PLACES ("{1}" pins a one-thread run to core 1, bench/scaling.py's copies);
    extra: more flags of `sable run` (bench/step_noise.py's --step-times); env_extra: variables for
    every rank (bench/ab_weak.py's Open MPI settings)."""
    if os.path.exists(out):
        shutil.rmtree(out)
    cmd = [sable, "run", scene, "--no-progress", "--out", out, *extra]
    env = dict(os.environ, OMP_NUM_THREADS=str(cores // ranks), OMP_PROC_BIND="close", OMP_PLACES=places,
               OMP_WAIT_POLICY="active", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    env.update(env_extra or {})
    if ranks > 1:
        # Beyond the machine's cores (bench/scaling.py): oversubscribed, unbound, threads yielding.
        over = cores > (os.cpu_count() or 1)
        if over:
            env["OMP_WAIT_POLICY"] = "passive"
        passed = [a for key in ["OMP_NUM_THREADS", "OMP_WAIT_POLICY", *(env_extra or {})] for a in ("-x", key)]
        cmd = ["mpirun", "-np", str(ranks), "--oversubscribe", "--bind-to", "none" if over else "core", *passed] + cmd
    text, rss = timed(cmd, env=env)
    m = re.search(r"done: (\d+) steps in ([0-9.eE+-]+) s \(stepping loop ([0-9.eE+-]+) s\), ([0-9.eE+-]+) particle-steps/s, (\d+) grains", text)
    series = {}
    with open(os.path.join(out, "series.csv")) as f:
        for row in csv.DictReader(f):
            series[int(float(row["step [-]"]))] = (float(row["kinetic_energy [J]"]), float(row["floor_force_x [N]"]),
                                                  float(row["floor_force_z [N]"]))
    return float(m.group(4)), rss, series


def agreement(a, b):
    """Over the steps both sampled: mean of each quantity in a and b, and the relative difference."""
    steps = sorted(set(a) & set(b))
    out = []
    for q in range(3):
        ma = statistics.fmean(a[s][q] for s in steps)
        mb = statistics.fmean(b[s][q] for s in steps)
        out.append((ma, mb, abs(ma - mb) / max(abs(mb), 1e-300)))
    return steps, out


def print_agreement(peer, sable_series, peer_series):
    steps_seen, agree = agreement(sable_series, peer_series)
    print(f"  same work as {peer}? means over {len(steps_seen)} samples, steps {steps_seen[0]}..{steps_seen[-1]} "
          f"(sable, {peer}, relative difference):")
    for q, (ms, ml, d) in zip(["kinetic energy [J]", "floor force x [N]", "floor force z [N]"], agree):
        if ml == ml:  # not NaN: the peer reports it
            print(f"    {q:<20} {ms:>12.5g} {ml:>12.5g} {d:>8.2%}")


def compare_case(name, grains, lx, ly, steps, cores_list, build, out_root, repeat, peers, dt=DT, energy_accounts=False):
    work = os.path.join(out_root, name)
    os.makedirs(work, exist_ok=True)
    lammps_inputs(work, grains, steps, lx, ly, dt)
    liggghts_inputs(work, grains, steps, lx, ly, dt)
    scene = sable_scene(work, grains, steps, lx, ly, dt, energy_accounts)
    sable = os.path.join(build, "sable")
    rows = []
    print(f"\ncase {name}: {len(grains)} grains in {1e3 * lx:.0f} x {1e3 * ly:.0f} mm, {steps} steps, dt {dt:g} s, "
          f"floor shearing at {SHEAR:g} m/s")
    print(f"{'code':<32} {'cores':>5} {'particle-steps/s':>17} {'per core':>10} {'peak MB':>8} {'ratio':>6} {'memory':>7}")
    for cores in cores_list:
        configs = [(cores, 1)] + ([(cores, cores)] if cores > 1 else [])
        # The machine is shared and noisy: the runs are interleaved and each code keeps its best.
        # Its cores differ in speed from minute to minute (by up to 1.5x): on one core, round r pins
        # every code to core r mod (cores of the machine), so that each code's best comes from the
        # same cores (sable's one-thread runs used to sit on core 0, the peers wherever the kernel
        # put them).
        best = {}
        lmp_series = lig_series = sable_series = None
        for r in range(repeat):
            core = r % (os.cpu_count() or 1) if cores == 1 else None
            pss, rss, lmp_series = run_lammps(work, cores, steps, core)
            best["lammps"] = max(best.get("lammps", (0, 0)), (pss, rss))
            if "liggghts" in peers:
                pss, rss, lig_series = run_liggghts(work, cores, steps, core)
                best["liggghts"] = max(best.get("liggghts", (0, 0)), (pss, rss))
            for c, ranks in configs:
                places = f"{{{core}}}" if core is not None else "cores"
                pss, rss, series = run_sable(sable, scene, os.path.join(work, f"sable-{ranks}x{c // ranks}"), c, ranks,
                                             steps, places)
                sable_series = sable_series or series
                best[(c, ranks)] = max(best.get((c, ranks), (0, 0)), (pss, rss))
        lmp_pss, lmp_rss = best["lammps"]
        results = [("LAMMPS granular hertz/material", lmp_pss, lmp_rss)]
        if "liggghts" in peers:
            results.append(("LIGGGHTS gran hertz history",) + best["liggghts"])
        for c, ranks in configs:
            results.append((f"sable {ranks} rank(s) x {c // ranks} thread(s)",) + best[(c, ranks)])
        for label, pss, rss in results:
            print(f"{label:<32} {cores:>5} {pss:>17.4g} {pss / cores:>10.4g} {rss / 2**20:>8.1f} "
                  f"{pss / lmp_pss:>6.2f} {rss / lmp_rss:>7.2f}")
            rows.append({"case": name, "grains": len(grains), "code": label, "cores": cores,
                         "particle_steps_per_s": pss, "ratio_to_lammps": pss / lmp_pss, "peak_rss_bytes": rss})
        print_agreement("LAMMPS", sable_series, lmp_series)
        if lig_series:
            print_agreement("LIGGGHTS", sable_series, lig_series)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=2000, help="steps of case beads (large: a tenth)")
    ap.add_argument("--cores", default="1,2")
    ap.add_argument("--cases", default="beads,large", help="beads, large, wide (size ratio 10)")
    ap.add_argument("--tiles", default="5x6", help="tiles of the beads packing in case large")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each code, interleaved; the best counts")
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "peers"))
    ap.add_argument("--peers", default="lammps,liggghts", help="lammps always runs (the ratios' reference)")
    ap.add_argument("--energy-accounts", action="store_true",
                    help="sable books its energy accounts, as a scene does by default (LAMMPS books none)")
    args = ap.parse_args()
    ensure_installed("lmp", "lammps")
    if "liggghts" in args.peers:
        ensure_installed("liggghts", "liggghts")
    grains = packing(args.build)
    cores = [int(c) for c in args.cores.split(",")]
    rows = []
    if "beads" in args.cases:
        rows += compare_case("beads", grains, SIDE, SIDE, args.steps, cores, args.build, args.out, args.repeat,
                             args.peers, energy_accounts=args.energy_accounts)
    if "large" in args.cases:
        nx, ny = (int(v) for v in args.tiles.split("x"))
        rows += compare_case("large", tiled(grains, nx, ny), nx * SIDE, ny * SIDE, max(100, args.steps // 10), cores,
                             args.build, args.out, args.repeat, args.peers, energy_accounts=args.energy_accounts)
    if "wide" in args.cases:
        # A size ratio of 10 (0.4-4 mm) with the beads' Hertz-Mindlin glass; dt = 0.6 of the smallest
        # grain's Rayleigh step. LAMMPS runs its multi neighbor search (two collections).
        wide = packing(args.build, "wide")
        dt = 0.6 * rayleigh_step(min(r for (_, _, _, r) in wide))
        rows += compare_case("wide", wide, 0.04, 0.04, max(100, args.steps // 10), cores, args.build, args.out,
                             args.repeat, args.peers, dt, args.energy_accounts)
    # Memory per grain without the fixed cost of each program (libraries, buffers): the slope
    # between the two cases, per code, at the first core count.
    by = {(r["case"], r["code"], r["cores"]): r for r in rows}
    for code in sorted({r["code"] for r in rows if r["cores"] == cores[0]}):
        a, b = by.get(("beads", code, cores[0])), by.get(("large", code, cores[0]))
        if a and b:
            slope = (b["peak_rss_bytes"] - a["peak_rss_bytes"]) / (b["grains"] - a["grains"])
            print(f"memory per grain (slope beads -> large), {code}: {slope:.0f} bytes")
    with open(os.path.join(args.out, "peers.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"[peers] table in {os.path.join(args.out, 'peers.csv')}")


if __name__ == "__main__":
    main()
