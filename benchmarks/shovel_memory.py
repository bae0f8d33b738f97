"""Peak resident memory of the shoveling pass per sphere, the pass alone (piles built beforehand).

The piles of the classes are built (or found) in the pile cache by a first process; a second,
fresh process then runs the standard pass of each class in turn, smallest first, and reads
the peak resident set size after each. The first pass loads the compiled kernels and sets the
process's high-water mark; the increment of the peak from one pass to the next, divided by the
increment of the sphere count, is the memory a sphere costs the pass (the figure the engine's
own benchmark, ``benchmarks/memory.py``, gives for a bare simulation).

    python benchmarks/shovel_memory.py --material examples/materials/ore-calibrated.yaml \
        --classes 5t 35t --scale 5 --cache out/pile-cache --threads 2

Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys


def _peak_rss() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux reports KiB


def _build(material: str, classes: list[str], scale: float, cache: str, threads: int) -> None:
    from wheelloader.bucket import load_class
    from wheelloader.calibration.material import load_bulk_material
    from wheelloader.shovel import build_pile, default_pile_spec

    mat = load_bulk_material(material)
    for name in classes:
        build_pile(
            default_pile_spec(load_class(name), mat, scale=scale), mat, cache_dir=cache, threads=threads
        )


def _passes(material: str, classes: list[str], scale: float, cache: str, threads: int) -> dict:
    from wheelloader.bucket import load_class
    from wheelloader.calibration.material import load_bulk_material
    from wheelloader.shovel import build_pile, default_pile_spec, simulate

    mat = load_bulk_material(material)
    rows = []
    for name in classes:
        machine = load_class(name)
        pile = build_pile(default_pile_spec(machine, mat, scale=scale), mat, cache_dir=cache, threads=threads)
        before = _peak_rss()
        res = simulate(machine, pile, threads=threads, progress=False)
        rows.append(
            {
                "class": name,
                "spheres": res.summary.spheres,
                "peak_rss_before_MB": before / 1e6,
                "peak_rss_after_MB": _peak_rss() / 1e6,
                "pile_from_cache": pile.from_cache,
                "wall_s": res.summary.wall_time_s,
            }
        )
    out = {"rows": rows}
    if len(rows) >= 2:
        a, b = rows[0], rows[-1]
        out["increment_B_per_sphere"] = (
            (b["peak_rss_after_MB"] - a["peak_rss_after_MB"]) * 1e6 / max(b["spheres"] - a["spheres"], 1)
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--material", default="examples/materials/ore-calibrated.yaml")
    ap.add_argument("--classes", nargs="+", default=["5t", "35t"])
    ap.add_argument("--scale", type=float, default=5.0)
    ap.add_argument("--cache", default=".wheelloader-cache/piles")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--stage", choices=["all", "build", "passes"], default="all")
    a = ap.parse_args()
    if a.stage == "build":
        _build(a.material, a.classes, a.scale, a.cache, a.threads)
        return
    if a.stage == "passes":
        print(json.dumps(_passes(a.material, a.classes, a.scale, a.cache, a.threads)))
        return
    common = [
        "--material",
        a.material,
        "--classes",
        *a.classes,
        "--scale",
        str(a.scale),
        "--cache",
        a.cache,
        "--threads",
        str(a.threads),
    ]
    subprocess.run([sys.executable, __file__, "--stage", "build", *common], check=True)
    out = subprocess.run(
        [sys.executable, __file__, "--stage", "passes", *common], check=True, capture_output=True, text=True
    )
    print(out.stdout.strip().splitlines()[-1])


if __name__ == "__main__":
    main()
