#!/usr/bin/env python3
"""Wall time, throughput and memory of the standard shovel pass, and our engine against LIGGGHTS.

1. For each ``--class``: build the default pile (slice mode, ``--scale``) into an empty cache
   and run the standard S1 pass (the time of ``wheelloader shovel simulate`` on a fresh
   clone), then the same pass again from the cached pile.
2. With ``--liggghts``: the identical 5 t slice pass with a pile of plain spheres (LIGGGHTS-PUBLIC
   has no multi-sphere clumps) in both engines, interleaved (ours, LIGGGHTS, ours, LIGGGHTS
   ...), ``--threads`` threads against ``--threads`` MPI ranks; particle-steps per second of
   each and their ratio, the peak shovel force, payload and force-curve correlation.

Prints one JSON object (``--json``) or a table; peak resident memory per sphere in both.

usage: python benchmarks/shovel.py [--class 5t 35t] [--scale 4] [--threads 2] [--liggghts]
       [--repeats 1] [--workdir DIR] [--json]
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from wheelloader.bucket import load_class  # noqa: E402
from wheelloader.calibration.material import load_bulk_material  # noqa: E402
from wheelloader.shovel import build_pile, default_pile_spec, simulate  # noqa: E402

MATERIAL = ROOT / "examples" / "materials" / "ore.yaml"


def peak_rss_bytes() -> int:
    """Peak resident set size of this process [bytes] (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def standard(class_name: str, scale: float, threads: int, cache: Path) -> dict:
    machine = load_class(class_name)
    ore = load_bulk_material(MATERIAL)
    spec = default_pile_spec(machine, ore, scale=scale)
    t0 = time.perf_counter()
    pile = build_pile(spec, ore, cache_dir=cache, threads=threads)
    t_pile = time.perf_counter() - t0
    res = simulate(machine, pile, threads=threads, progress=False)
    t_total = time.perf_counter() - t0
    t1 = time.perf_counter()
    pile2 = build_pile(spec, ore, cache_dir=cache, threads=threads)
    res2 = simulate(machine, pile2, threads=threads, progress=False)
    t_cached = time.perf_counter() - t1
    s = res.summary
    return {
        "class": class_name,
        "scale": scale,
        "threads": threads,
        "spheres": s.spheres,
        "steps": s.steps,
        "pile_build_s": t_pile,
        "pass_s": s.wall_time_s,
        "total_fresh_s": t_total,
        "total_cached_s": t_cached,
        "particle_steps_per_s": s.particle_steps_per_s,
        "peak_shovel_force_kN": s.peak_shovel_force_N / 1e3,
        "peak_shovel_force_cached_kN": res2.summary.peak_shovel_force_N / 1e3,
        "peak_rss_per_sphere_B": peak_rss_bytes() / max(s.spheres, 1),
    }


def sphere_material():
    """The example ore as plain spheres of the clump's volume (LIGGGHTS-PUBLIC has no clumps)."""
    ore = load_bulk_material(MATERIAL)
    data = ore.model_dump()
    from wheelloader import dem

    tri = dem.ClumpTemplate.triple_sphere(radius=ore.particle.sphere_radius_m, spacing=ore.particle.spacing)
    r_eq = (3.0 * tri.volume / (4.0 * np.pi)) ** (1.0 / 3.0)
    data["particle"] = {
        "shape": "sphere",
        "sphere_radius_m": r_eq,
        "scale_low": ore.particle.scale_low,
        "scale_high": ore.particle.scale_high,
    }
    return type(ore).model_validate(data)


def versus_liggghts(scale: float, threads: int, repeats: int, workdir: Path) -> dict:
    from wheelloader.shovel.reference import simulate_liggghts

    machine = load_class("5t")
    mat = sphere_material()
    spec = default_pile_spec(machine, mat, scale=scale).model_copy(update={"ground": "steel"})
    pile = build_pile(spec, mat, cache_dir=workdir / "piles", threads=threads)
    ours, theirs = [], []
    for k in range(repeats):
        r_o = simulate(machine, pile, threads=threads, progress=False)
        r_l = simulate_liggghts(machine, pile, work_dir=workdir / f"liggghts-{k}", ranks=threads)
        ours.append(r_o)
        theirs.append(r_l)
    o, li = ours[-1], theirs[-1]
    t = o.series["time_s"]
    f_l = np.interp(t, li.series["time_s"], li.series["shovel_force_N"])
    corr = float(np.corrcoef(o.series["shovel_force_N"], f_l)[0, 1])
    ps_o = float(np.median([r.summary.particle_steps_per_s for r in ours]))
    ps_l = float(np.median([r.summary.particle_steps_per_s for r in theirs]))
    return {
        "spheres": o.summary.spheres,
        "steps": o.summary.steps,
        "threads_or_ranks": threads,
        "ours_particle_steps_per_s": ps_o,
        "liggghts_particle_steps_per_s": ps_l,
        "ratio": ps_o / ps_l,
        "ours_peak_kN": o.summary.peak_shovel_force_N / 1e3,
        "liggghts_peak_kN": li.summary.peak_shovel_force_N / 1e3,
        "peak_difference": o.summary.peak_shovel_force_N / li.summary.peak_shovel_force_N - 1.0,
        "ours_payload_kg": o.summary.payload_kg,
        "liggghts_payload_kg": li.summary.payload_kg,
        "payload_difference": o.summary.payload_kg / li.summary.payload_kg - 1.0,
        "force_correlation": corr,
        "series": {
            "time_s": t.tolist(),
            "ours_N": o.series["shovel_force_N"].tolist(),
            "liggghts_N": f_l.tolist(),
        },
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--class", dest="classes", nargs="+", default=["5t"])
    ap.add_argument("--scale", type=float, default=4.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--liggghts", action="store_true")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--workdir", type=Path, default=None)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--skip-standard", action="store_true", help="only the LIGGGHTS comparison")
    ap.add_argument(
        "--write-reference",
        type=Path,
        default=None,
        help="write LIGGGHTS' result of the comparison case here (the test's stored truth)",
    )
    args = ap.parse_args(argv)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="wl-shovel-bench-"))
    out: dict = {"standard": []}
    for c in [] if args.skip_standard else args.classes:
        cache = work / f"cache-{c}"
        shutil.rmtree(cache, ignore_errors=True)
        out["standard"].append(standard(c, args.scale, args.threads, cache))
    if args.liggghts:
        out["liggghts"] = versus_liggghts(args.scale, args.threads, args.repeats, work)
        if args.write_reference is not None:
            li = out["liggghts"]
            ref = {
                "case": "5t standard pass, slice 0.3 m, spheres of the ore clump's volume, scale "
                f"{args.scale:g}, steel ground",
                "engine": "LIGGGHTS-PUBLIC 3.8.0 (Debian)",
                "ranks": args.threads,
                "peak_shovel_force_N": li["liggghts_peak_kN"] * 1e3,
                "payload_kg": li["liggghts_payload_kg"],
                "time_s": li["series"]["time_s"],
                "shovel_force_N": li["series"]["liggghts_N"],
                "ours_at_recording": {
                    "peak_shovel_force_N": li["ours_peak_kN"] * 1e3,
                    "payload_kg": li["ours_payload_kg"],
                    "correlation": li["force_correlation"],
                },
            }
            args.write_reference.write_text(json.dumps(ref, indent=1))
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for row in out["standard"]:
            print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()))
        if "liggghts" in out:
            print({k: v for k, v in out["liggghts"].items() if k != "series"})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
