#!/usr/bin/env python3
"""Settle benchmark: 20,000 spheres falling into a 0.2 m x 0.2 m box (issue 3, "Performance").

The case is exactly ``benchmarks/liggghts_settle/`` (LIGGGHTS 3.8 input, copied from
``../shared/benchmarks/liggghts-settle/``): spheres r = 5 mm, rho 2500 kg/m^3, E 5e6 Pa,
nu 0.3, e 0.5, mu_s 0.5, mu_r 0.1 (``cdt``), dt 1e-5 s, gravity -z, floor z = 0 and four
side walls at x, y = +-0.1 m as planes of the same material, starting at rest from the
jittered lattice ``settle_init.csv`` written by ``gen_settle_init.py`` (seeded).

Stretch A: the first ``--steps`` steps of the fall (timed). Then untimed steps up to
``--settle-steps`` from the start (the bed settles; LIGGGHTS' ``in.settle_prep`` runs the
same 100,000 steps). Stretch B: ``--steps`` more steps of the settled bed (timed).
Throughput is reported in particle-steps per second (spheres x steps / wall seconds);
kernel compilation is done before the clock starts (a small warm-up simulation).

usage: python benchmarks/settle.py [--steps 20000] [--settle-steps 100000] [--threads N] [--json]
       [--init settle_init.csv] [--stretch A|B|both|none] [--save-settled state.h5]
       [--from-settled state.h5] [--metrics]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
LIGGGHTS_CASE = HERE / "liggghts_settle"
sys.path.insert(0, str(HERE))

RADIUS = 0.005  # m
DENSITY = 2500.0  # kg/m^3
YOUNGS_MODULUS = 5e6  # Pa
POISSON_RATIO = 0.3
RESTITUTION = 0.5
STATIC_FRICTION = 0.5
ROLLING_FRICTION = 0.1
DT = 1e-5  # s
HALF_WIDTH = 0.1  # m


def settle_init_csv(directory: Path | None = None) -> Path:
    """Run ``gen_settle_init.py`` (the seeded lattice generator shared with LIGGGHTS) in
    ``directory`` (a temporary one by default) and return the path of ``settle_init.csv``."""
    work = Path(directory) if directory is not None else Path(tempfile.mkdtemp(prefix="settle_init_"))
    work.mkdir(parents=True, exist_ok=True)
    csv = work / "settle_init.csv"
    if not csv.exists():
        subprocess.run([sys.executable, str(LIGGGHTS_CASE / "gen_settle_init.py")], cwd=work, check=True,
                       stdout=subprocess.DEVNULL)
    return csv


def load_init(path: Path) -> np.ndarray:
    """Sphere centres (n, 3) [m] from ``settle_init.csv``."""
    return np.loadtxt(path, delimiter=",", comments="#")


def build_simulation(positions: np.ndarray, threads: int | None = None, *, z_top: float = 1.0,
                     half_width: float = HALF_WIDTH, velocities: np.ndarray | None = None,
                     overlap_tolerance: float = 0.01) -> Any:
    """The settle case as a ``wheelloader.dem.Simulation`` (spheres at rest, five planes; the
    side walls at x, y = +-``half_width`` [m], the domain up to ``z_top`` [m])."""
    from wheelloader import dem

    glass = dem.Material("settle", density=DENSITY, poisson_ratio=POISSON_RATIO,
                         youngs_modulus=YOUNGS_MODULUS)
    # the domain only bounds the neighbour grid (particles leaving it would be removed); walls are planes
    w = half_width + 0.01
    domain = dem.Box(lo=(-w, -w, -0.01), hi=(w, w, z_top))
    sim = dem.Simulation(domain=domain, gravity=(0.0, 0.0, -9.81), dt=DT, seed=0, threads=threads,
                         overlap_tolerance=overlap_tolerance)
    sim.set_interaction(glass, glass, dem.Interaction(
        restitution=RESTITUTION, static_friction=STATIC_FRICTION, rolling_friction=ROLLING_FRICTION,
        rolling_model="cdt"))
    sim.add_spheres(positions, np.full(positions.shape[0], RADIUS), glass, velocities=velocities)
    sim.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=glass, name="floor")
    sim.add_plane(point=(-half_width, 0, 0), normal=(1, 0, 0), material=glass, name="x_lo")
    sim.add_plane(point=(half_width, 0, 0), normal=(-1, 0, 0), material=glass, name="x_hi")
    sim.add_plane(point=(0, -half_width, 0), normal=(0, 1, 0), material=glass, name="y_lo")
    sim.add_plane(point=(0, half_width, 0), normal=(0, -1, 0), material=glass, name="y_hi")
    return sim


def warm_up(threads: int | None) -> float:
    """Compile (or load from cache) every kernel the case uses on a 64-sphere copy; returns s."""
    t0 = time.perf_counter()
    g = np.arange(4) * 0.0105 - 0.016
    pos = np.array([(x, y, 0.0055 + k * 0.0105) for k in range(4) for y in g for x in g])
    sim = build_simulation(pos, threads)
    sim.step(50)
    sim.contact_statistics()
    return time.perf_counter() - t0


def timed_steps(sim: Any, steps: int) -> float:
    """Wall seconds for ``steps`` steps."""
    return timed_steps_cpu(sim, steps)[0]


def timed_steps_cpu(sim: Any, steps: int) -> tuple[float, float]:
    """Wall and process CPU seconds for ``steps`` steps (on a machine shared with other jobs
    the CPU time of a 1-thread run scatters less than the wall time)."""
    c0, t0 = time.process_time(), time.perf_counter()
    sim.step(steps)
    return time.perf_counter() - t0, time.process_time() - c0


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def run(steps: int = 20000, settle_steps: int = 100000, threads: int | None = None, stretch: str = "both",
        init: Path | None = None, save_settled: Path | None = None, from_settled: Path | None = None,
        metrics: bool = False) -> dict[str, Any]:
    """Run the benchmark; returns the figures (JSON-able, SI units)."""
    import numba

    from wheelloader import dem

    if threads is not None:
        numba.set_num_threads(int(threads))
    threads_used = int(threads) if threads is not None else int(numba.get_num_threads())
    out: dict[str, Any] = {"threads": threads_used, "steps": steps, "settle_steps": settle_steps,
                           "dt_s": DT, "n_spheres": None}
    out["warm_up_s"] = warm_up(threads_used)
    out["threading_layer"] = numba.threading_layer()  # omp unless the environment says otherwise
    log(f"warm-up (compile or cache load) {out['warm_up_s']:.1f} s")
    sim = None
    if from_settled is not None and str(from_settled).endswith(".data"):
        # a LIGGGHTS write_data file: positions and velocities, no contact history -- exactly
        # how LIGGGHTS' own stretch B starts (its settled bed overlaps up to ~12 % of a radius)
        from bed_metrics import read_liggghts_data

        d = read_liggghts_data(from_settled)
        sim = build_simulation(d["positions"], threads_used, velocities=d.get("velocities"),
                               overlap_tolerance=0.5)
    elif from_settled is not None:
        sim = dem.Simulation.load(from_settled, threads=threads_used)
    else:
        pos = load_init(init if init is not None else settle_init_csv())
        sim = build_simulation(pos, threads_used)
        out["n_spheres"] = pos.shape[0]
        done = 0
        if stretch in ("A", "both"):
            wall, cpu = timed_steps_cpu(sim, steps)
            done = steps
            out["fall_wall_s"] = wall
            out["fall_cpu_s"] = cpu
            out["fall_particle_steps_per_s"] = pos.shape[0] * steps / wall
            out["fall_particle_steps_per_cpu_s"] = pos.shape[0] * steps / cpu
            log(f"A (fall): {steps} steps in {wall:.2f} s -> "
                f"{out['fall_particle_steps_per_s']:.3g} particle-steps/s")
        if stretch in ("B", "both") or metrics or save_settled is not None:
            rest = max(settle_steps - done, 0)
            t0 = time.perf_counter()
            while rest > 0:  # chunks only for the progress line; the steps are the same
                k = min(rest, 10000)
                sim.step(k)
                rest -= k
                log(f"  settling: step {sim.step_count}, {time.perf_counter() - t0:.0f} s, "
                    f"KE {sim.kinetic_energy():.3g} J")
            out["settle_wall_s"] = time.perf_counter() - t0
            n_body = max(len(sim.particles.masses), 1)
            out["settled_kinetic_energy_per_particle_J"] = sim.kinetic_energy() / n_body
            log(f"settled to step {sim.step_count} in {out['settle_wall_s']:.1f} s, KE/particle "
                f"{out['settled_kinetic_energy_per_particle_J']:.3g} J")
            if save_settled is not None:
                sim.save(save_settled)
    out["n_spheres"] = int(sim.spheres.positions.shape[0])
    if metrics:
        from bed_metrics import bed_metrics

        out["bed"] = bed_metrics(sim.spheres.positions, sim.spheres.radii)
        out["bed"]["engine_contact_statistics"] = sim.contact_statistics().to_dict()
    if stretch in ("B", "both"):
        wall, cpu = timed_steps_cpu(sim, steps)
        out["bed_wall_s"] = wall
        out["bed_cpu_s"] = cpu
        out["bed_particle_steps_per_s"] = out["n_spheres"] * steps / wall
        out["bed_particle_steps_per_cpu_s"] = out["n_spheres"] * steps / cpu
        log(f"B (bed):  {steps} steps in {wall:.2f} s -> "
            f"{out['bed_particle_steps_per_s']:.3g} particle-steps/s")
    stats = sim.contact_statistics()
    out["contacts_per_particle"] = float(stats["coordination"])
    out["wall_contacts"] = int(stats["wall_contacts"])
    out["removed_count"] = int(sim.removed_count)
    out["simulated_time_s"] = float(sim.time)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=20000, help="steps per timed stretch (default 20000)")
    ap.add_argument("--settle-steps", type=int, default=100000,
                    help="steps from the start before stretch B (default 100000 = 1 s)")
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON on stdout")
    ap.add_argument("--init", type=Path, default=None, help="settle_init.csv (default: generate it)")
    ap.add_argument("--stretch", choices=("A", "B", "both", "none"), default="both",
                    help="timed stretches to run; 'none' only settles (with --metrics/--save-settled)")
    ap.add_argument("--save-settled", type=Path, default=None, help="checkpoint the settled bed (HDF5)")
    ap.add_argument("--from-settled", type=Path, default=None,
                    help="start stretch B from this checkpoint (.h5) or LIGGGHTS settled.data")
    ap.add_argument("--metrics", action="store_true", help="bed height, central solid fraction, contacts")
    a = ap.parse_args(argv)
    for name in ("steps", "settle_steps"):
        if getattr(a, name) < 0:
            ap.error(f"--{name.replace('_', '-')} must be >= 0")
    if a.threads is not None and not 1 <= a.threads <= os.cpu_count():
        ap.error(f"--threads must be in 1..{os.cpu_count()}")
    if a.from_settled is not None and a.stretch != "B":
        ap.error("--from-settled needs --stretch B")
    res = run(a.steps, a.settle_steps, a.threads, a.stretch, a.init, a.save_settled, a.from_settled,
              a.metrics)
    if a.json:
        print(json.dumps(res, indent=2, default=float))
    else:
        print(f"threads {res['threads']}, {res['n_spheres']} spheres, dt {DT:g} s")
        for key, label in (("fall_particle_steps_per_s", "A (fall)"),
                           ("bed_particle_steps_per_s", "B (bed) ")):
            if key in res:
                print(f"{label}: {res[key]:.3g} particle-steps/s")
        print(f"contacts per particle: {res['contacts_per_particle']:.3f}")
        if "bed" in res:
            b = res["bed"]
            print(f"bed height {b['bed_height_m']:.4f} m, central solid fraction "
                  f"{b['central_solid_fraction']:.4f}, contacts/particle {b['contacts_per_particle']:.3f}")
    return 0 if math.isfinite(res.get("contacts_per_particle", 0.0)) else 1


if __name__ == "__main__":
    raise SystemExit(main())
