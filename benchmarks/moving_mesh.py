#!/usr/bin/env python3
"""Moving-mesh cost: linear in the steps run, and a callable motion about as cheap as a table.

The case: a settled bed of soft spheres (r = 3 mm) in a closed box of planes, two square
plate meshes (gates) oscillating through the top of the bed, and a layer of spheres thrown
upwards that leave the box through its open top one after the other, so the compiled loop
returns early for housekeeping (a removal) again and again during the run.

(a) The same case run for ``--steps`` T and for 4T steps, each in one ``step`` call: with a
    cost linear in the steps the wall-time ratio is about 4 (the issue's bound is 4.4x).
(b) The same T-step run with the gates moving on a Python callable and on a table of the
    same motion (``PrescribedMotion.tabulate``): the ratio of wall times (bound 1.2x).

Kernel compilation and the settling of the bed happen before the clock starts; each
timed figure is the median of ``--repeats`` runs from identical starts.

usage: python benchmarks/moving_mesh.py [--steps 2000] [--spheres 1200] [--threads 1]
       [--repeats 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import time
from typing import Any

import numpy as np

RADIUS = 0.003  # m
WIDTH = 0.06  # m, box side
TOP = 0.25  # m, open top of the domain
DT = 4e-5  # s
SETTLE_STEPS = 3000
AMPLITUDE = 0.015  # m, gate stroke
PERIOD = 0.2  # s, gate period


def _gate_pose(phase: float, z: float):
    """Pose function of a gate oscillating along x about the box centre (t [s] -> pose)."""

    def pose(t: float) -> tuple[np.ndarray, np.ndarray]:
        x = 0.5 * WIDTH + AMPLITUDE * math.sin(2.0 * math.pi * t / PERIOD + phase)
        return np.array([x, 0.5 * WIDTH, z]), np.array([1.0, 0.0, 0.0, 0.0])

    return pose


def _plate(size: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """A square plate of n x n cells in the y-z plane, centred on the origin."""
    g = np.linspace(-size / 2, size / 2, n + 1)
    yy, zz = np.meshgrid(g, g, indexing="ij")
    v = np.column_stack([np.zeros(yy.size), yy.ravel(), zz.ravel()])
    f = []
    for i in range(n):
        for j in range(n):
            a, b = i * (n + 1) + j, (i + 1) * (n + 1) + j
            f += [(a, b, b + 1), (a, b + 1, a + 1)]
    return v, np.array(f)


def build(spheres: int, threads: int, callable_motion: bool, horizon_s: float) -> tuple[Any, Any]:
    """The settled bed with two gates and the thrown layer, ready to be timed."""
    from wheelloader import dem

    glass = dem.Material("glass", density=2500.0, poisson_ratio=0.3, youngs_modulus=5e6)
    steel = dem.Material("steel", density=7850.0, poisson_ratio=0.3, youngs_modulus=2e11)
    sim = dem.Simulation(dem.Box((0, 0, -0.01), (WIDTH, WIDTH, TOP)), gravity=(0, 0, -9.81), seed=1,
                         threads=threads, failure_dir=None, dt=DT)
    inter = dem.Interaction(restitution=0.4, static_friction=0.5, rolling_friction=0.1)
    sim.set_interaction(glass, glass, inter)
    sim.set_interaction(glass, steel, inter)
    sim.add_plane((0, 0, 0), (0, 0, 1), steel, name="floor")
    sim.add_plane((0, 0, 0), (1, 0, 0), steel, name="x0")
    sim.add_plane((WIDTH, 0, 0), (-1, 0, 0), steel, name="x1")
    sim.add_plane((0, 0, 0), (0, 1, 0), steel, name="y0")
    sim.add_plane((0, WIDTH, 0), (0, -1, 0), steel, name="y1")
    s = 2.1 * RADIUS
    n_side = int(WIDTH / s)
    k = np.arange(spheres)
    pos = np.column_stack([(k % n_side + 0.5) * s, (k // n_side % n_side + 0.5) * s,
                           (k // n_side**2 + 0.5) * s])
    pos += np.random.default_rng(0).uniform(-0.04 * RADIUS, 0.04 * RADIUS, pos.shape)
    sim.add_spheres(pos, RADIUS, glass)
    sim.step(SETTLE_STEPS)
    bed_top = float(sim.particles.positions[:, 2].max())
    # one layer above the bed, each sphere thrown straight up to leave the open top at its own
    # time (evenly spread over the horizon; separate columns, so they do not collide)
    g = (np.arange(n_side) + 0.5) * s
    xy = np.array([(x, y) for x in g for y in g])
    m = xy.shape[0]
    z0 = np.full(m, bed_top + 3 * RADIUS)
    t_exit = np.random.default_rng(1).permutation(np.linspace(0.1, 1.0, m)) * horizon_s
    vz = (TOP - z0 + 0.5 * 9.81 * t_exit**2) / t_exit
    vel = np.column_stack([np.zeros(m), np.zeros(m), vz])
    sim.add_spheres(np.column_stack([xy, z0]), RADIUS, glass, velocities=vel)
    v, f = _plate(0.03, 4)
    t_now = sim.time
    for name, phase, z in (("gate_a", 0.0, bed_top - 0.01), ("gate_b", math.pi, bed_top - 0.02)):
        motion = dem.PrescribedMotion.from_callable(_gate_pose(phase, z))
        if not callable_motion:
            samples = int(horizon_s / (PERIOD / 200)) + 2
            motion = motion.tabulate(t_now, t_now + horizon_s + 10 * DT, samples)
        sim.add_mesh(v, f, steel, name=name, motion=motion)
    return sim, glass


def timed_run(steps: int, spheres: int, threads: int, callable_motion: bool, horizon_steps: int) -> dict:
    sim, _ = build(spheres, threads, callable_motion, horizon_steps * DT)
    n0, removed0 = len(sim.particles), sim.removed_count
    t0 = time.perf_counter()
    sim.step(steps)
    wall = time.perf_counter() - t0
    return {"wall_s": wall, "spheres": n0, "removed": sim.removed_count - removed0}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000, help="T, steps of the short run")
    ap.add_argument("--spheres", type=int, default=1200, help="spheres in the bed")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    a = ap.parse_args(argv)
    T = a.steps
    horizon = 4 * T
    timed_run(50, 200, a.threads, True, 4000)  # compile the kernels
    runs: dict[str, list[dict]] = {"T": [], "4T": [], "callable": [], "table": []}
    for _ in range(a.repeats):  # interleaved, medians: the CPU may be shared
        runs["T"].append(timed_run(T, a.spheres, a.threads, True, horizon))
        runs["4T"].append(timed_run(4 * T, a.spheres, a.threads, True, horizon))
        runs["callable"].append(runs["T"][-1])
        runs["table"].append(timed_run(T, a.spheres, a.threads, False, horizon))
    med = {k: statistics.median(r["wall_s"] for r in v) for k, v in runs.items()}
    out = {
        "steps_T": T,
        "spheres": runs["T"][0]["spheres"],
        "threads": a.threads,
        "repeats": a.repeats,
        "cpu_count": os.cpu_count(),
        "removed_T": runs["T"][0]["removed"],
        "removed_4T": runs["4T"][0]["removed"],
        "wall_T_s": med["T"],
        "wall_4T_s": med["4T"],
        "ratio_4T_over_T": med["4T"] / med["T"],
        "wall_callable_s": med["callable"],
        "wall_table_s": med["table"],
        "ratio_callable_over_table": med["callable"] / med["table"],
        "us_per_step_T": 1e6 * med["T"] / T,
    }
    if a.json:
        print(json.dumps(out))
    else:
        print(f"{out['spheres']} spheres, {T} / {4 * T} steps, {a.threads} thread(s), median of {a.repeats}")
        print(f"(a) T: {med['T']:.2f} s ({out['removed_T']} removed), 4T: {med['4T']:.2f} s "
              f"({out['removed_4T']} removed), ratio {out['ratio_4T_over_T']:.2f} (bound 4.4)")
        print(f"(b) callable: {med['callable']:.2f} s, table: {med['table']:.2f} s, "
              f"ratio {out['ratio_callable_over_table']:.2f} (bound 1.2)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
