#!/usr/bin/env python3
"""Cost of the two-way coupling: the coupled pass against the uncoupled pass on the same path.

For the class (default 35 t, slice mode, ``--scale``) in its default pile of the bundled ore,
``--repeats`` interleaved pairs: the coupled S1 pass (``wheelloader.shovel.cosim.coupled_pass``,
strategy ``--strategy``, coupling interval ``--interval``), then the uncoupled shoveling
simulation (``wheelloader.shovel.simulate``) driven along the trajectory the coupled pass took
(same travel and strokes, same pile, same threads). Prints the wall times, their ratio (the
target is 1.2 at most), the DEM steps of each and the vehicle model's share of the coupled time.

usage: python benchmarks/cosim.py [--class 35t] [--scale 5] [--threads 2] [--interval 0.01]
       [--strategy load] [--repeats 1] [--cache DIR] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from wheelloader.bucket import load_class  # noqa: E402
from wheelloader.calibration.material import load_bulk_material  # noqa: E402
from wheelloader.shovel import build_pile, default_pile_spec, simulate  # noqa: E402
from wheelloader.shovel.cosim import cosim_nominal_pass, coupled_pass, vehicle_for  # noqa: E402
from wheelloader.shovel.path import Trajectory  # noqa: E402

MATERIAL = ROOT / "examples" / "materials" / "ore.yaml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--class", dest="machine", default="35t")
    ap.add_argument("--scale", type=float, default=5.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--interval", type=float, default=0.01)
    ap.add_argument("--strategy", default="load")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--cache", type=Path, default=ROOT / "out" / "pile-cache")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    machine = load_class(a.machine)
    vehicle = vehicle_for(machine)
    ore = load_bulk_material(MATERIAL)
    pile_spec = default_pile_spec(machine, ore, scale=a.scale)
    pile = build_pile(pile_spec, ore, cache_dir=a.cache, threads=a.threads)
    spec, _ = cosim_nominal_pass(machine, vehicle, pile)  # the pass settings the coupled run used
    pairs = []
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        c = coupled_pass(machine, vehicle, pile, strategy=a.strategy, interval=a.interval, threads=a.threads)
        t_coupled = time.perf_counter() - t0
        traj = c.shovel.trajectory
        path = Trajectory(traj.time, traj.travel, traj.lift_stroke, traj.tilt_stroke, source="coupled path")
        t1 = time.perf_counter()
        u = simulate(machine, pile, path, pass_spec=spec, threads=a.threads, progress=False)
        t_uncoupled = time.perf_counter() - t1
        pairs.append({
            "coupled_s": t_coupled, "uncoupled_s": t_uncoupled, "ratio": t_coupled / t_uncoupled,
            "coupled_steps": c.shovel.summary.steps, "uncoupled_steps": u.summary.steps,
            "intervals": len(c.coupling), "spheres": u.summary.spheres,
            "peak_force_coupled_kN": c.summary["dem_peak_shovel_force_N"] / 1e3,
            "peak_force_uncoupled_kN": u.summary.peak_shovel_force_N / 1e3,
        })
    out = {"class": a.machine, "scale": a.scale, "threads": a.threads, "interval_s": a.interval,
           "strategy": a.strategy, "pairs": pairs,
           "median_ratio": float(np.median([p["ratio"] for p in pairs]))}
    if a.json:
        print(json.dumps(out, indent=2))
        return
    for p in pairs:
        print(f"coupled {p['coupled_s']:.1f} s ({p['coupled_steps']} steps, {p['intervals']} intervals), "
              f"uncoupled {p['uncoupled_s']:.1f} s ({p['uncoupled_steps']} steps): ratio {p['ratio']:.3f}")
    print(f"median ratio {out['median_ratio']:.3f} (target <= 1.2)")


if __name__ == "__main__":
    main()
