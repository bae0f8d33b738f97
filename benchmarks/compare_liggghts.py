#!/usr/bin/env python3
"""Run the settle benchmark in LIGGGHTS 3.8 and in wheelloader.dem, interleaved, in one session.

1. Both engines settle the bed for ``--settle-steps`` (untimed; LIGGGHTS ``in.settle_prep`` on
   the most ranks, ours with the most threads) and the bed metrics of
   ``benchmarks/bed_metrics.py`` are printed side by side (bed height, central solid fraction,
   contacts per particle; issue 3 asks for agreement within 2 %).
2. For each repeat and each core count: LIGGGHTS stretch A, ours A, LIGGGHTS B, ours B, one
   after the other, so that machine load drifts hit both engines alike. Throughput is
   particle-steps per second (LIGGGHTS: atoms x steps / "Loop time"; ours: the same count over
   the timed ``sim.step`` call, compilation excluded).
3. Prints the medians and our/LIGGGHTS ratio per stretch and core count (``--json`` for JSON).

Needs ``liggghts`` and ``mpirun`` (``apt-get install -y liggghts openmpi-bin``).

usage: python benchmarks/compare_liggghts.py [--workdir DIR] [--steps 20000] [--settle-steps 100000]
       [--cores 1 2] [--repeats 1] [--json]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bed_metrics import bed_metrics, read_liggghts_data  # noqa: E402

CASE = HERE / "liggghts_settle"
MPI = ["mpirun", "--allow-run-as-root"]


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def liggghts_rate(log_path: Path, steps: int) -> float:
    """Particle-steps per second from a LIGGGHTS log: atoms x steps / loop time, read from
    "Loop time of T on P procs for S steps with N atoms"."""
    for line in log_path.read_text().splitlines():
        if line.startswith("Loop time of"):
            parts = line.split()
            loop = float(parts[3])
            k = next(i for i, w in enumerate(parts) if w.startswith("atoms"))  # "atoms," in 3.8
            atoms = int(parts[k - 1])
            return atoms * steps / loop
    raise RuntimeError(f"{log_path}: no 'Loop time' line (did LIGGGHTS fail?)")


def run_liggghts(work: Path, script: str, ranks: int, tag: str, nsteps: int, dump: int = 0) -> Path:
    logf = work / f"{tag}.log"
    cmd = MPI + ["-np", str(ranks), "liggghts", "-log", logf.name, "-in", script,
                 "-var", "nsteps", str(nsteps), "-var", "tag", tag]
    if script != "in.settle_prep":
        cmd += ["-var", "dump", str(dump)]
    subprocess.run(cmd, cwd=work, check=True, stdout=subprocess.DEVNULL)
    return logf


def run_ours(args: list[str]) -> dict[str, Any]:
    cmd = [sys.executable, str(HERE / "settle.py"), "--json", *args]
    res = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True)
    return json.loads(res.stdout)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/compare_settle"))
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--settle-steps", type=int, default=100000)
    ap.add_argument("--cores", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--liggghts-settled", type=Path, default=None,
                    help="reuse this LIGGGHTS settled.data (skips LIGGGHTS' settling run)")
    ap.add_argument("--ours-settled", type=Path, default=None,
                    help="reuse this checkpoint of our settled bed (skips our settling run)")
    ap.add_argument("--b-from-liggghts", action="store_true",
                    help="start our stretch B from LIGGGHTS' settled.data too (no settling run of ours, "
                         "no bed comparison); both engines then time the very same bed")
    a = ap.parse_args(argv)
    if shutil.which("liggghts") is None or shutil.which("mpirun") is None:
        print("error: liggghts/mpirun not found (apt-get install -y liggghts openmpi-bin)", file=sys.stderr)
        return 2
    work = a.workdir
    (work / "out").mkdir(parents=True, exist_ok=True)
    for f in CASE.iterdir():
        if f.is_file():
            shutil.copy(f, work / f.name)
    subprocess.run([sys.executable, "gen_settle_init.py"], cwd=work, check=True, stdout=subprocess.DEVNULL)
    init = work / "settle_init.csv"
    top = max(a.cores)

    # 1. settle both (untimed) and compare the beds
    if a.liggghts_settled is not None:
        if a.liggghts_settled.resolve() != (work / "settled.data").resolve():
            shutil.copy(a.liggghts_settled, work / "settled.data")
    else:
        t0 = time.perf_counter()
        run_liggghts(work, "in.settle_prep", top, "prep", a.settle_steps)
        log(f"LIGGGHTS settled {a.settle_steps} steps in {time.perf_counter() - t0:.0f} s")
    lig = read_liggghts_data(work / "settled.data")
    lig_bed = bed_metrics(lig["positions"], lig["radii"])
    ours_h5 = work / "ours_settled.h5"
    ours_bed: dict[str, Any] | None = None
    ours_prep: dict[str, Any] = {}
    if a.b_from_liggghts:
        ours_h5 = work / "settled.data"
    elif a.ours_settled is not None:
        if a.ours_settled.resolve() != ours_h5.resolve():
            shutil.copy(a.ours_settled, ours_h5)
        from wheelloader import dem

        sim = dem.Simulation.load(ours_h5)
        ours_bed = bed_metrics(sim.spheres.positions, sim.spheres.radii)
    else:
        t0 = time.perf_counter()
        ours_prep = run_ours(["--stretch", "none", "--settle-steps", str(a.settle_steps),
                              "--threads", str(top), "--init", str(init), "--metrics",
                              "--save-settled", str(ours_h5)])
        log(f"wheelloader settled {a.settle_steps} steps in {time.perf_counter() - t0:.0f} s")
        ours_bed = ours_prep["bed"]
    keys = ("bed_height_m", "central_solid_fraction", "contacts_per_particle")
    bed = {k: {"liggghts": lig_bed[k], "wheelloader": ours_bed[k] if ours_bed else float("nan"),
               "relative_difference": ours_bed[k] / lig_bed[k] - 1.0 if ours_bed else float("nan")}
           for k in keys}

    # 2. interleaved timings
    rates: dict[str, list[float]] = {}
    layer = None  # numba threading layer of our timed runs
    for rep in range(a.repeats):
        for c in a.cores:
            for stretch in ("A", "B"):
                script = "in.settle" if stretch == "A" else "in.settle_dense"
                lig_log = run_liggghts(work, script, c, f"{stretch}_np{c}_r{rep}", a.steps)
                r_l = liggghts_rate(lig_log, a.steps)
                rates.setdefault(f"liggghts_{stretch}_{c}", []).append(r_l)
                extra = (["--stretch", "A", "--init", str(init)] if stretch == "A"
                         else ["--stretch", "B", "--from-settled", str(ours_h5)])
                res = run_ours(["--steps", str(a.steps), "--threads", str(c), *extra])
                r_o = res["fall_particle_steps_per_s" if stretch == "A" else "bed_particle_steps_per_s"]
                layer = res.get("threading_layer")
                rates.setdefault(f"wheelloader_{stretch}_{c}", []).append(r_o)
                log(f"repeat {rep} cores {c} stretch {stretch}: LIGGGHTS {r_l:.3g}, ours {r_o:.3g} "
                    f"particle-steps/s (ratio {r_o / r_l:.2f})")
    table = []
    for stretch in ("A", "B"):
        for c in a.cores:
            lm = statistics.median(rates[f"liggghts_{stretch}_{c}"])
            om = statistics.median(rates[f"wheelloader_{stretch}_{c}"])
            table.append({"stretch": stretch, "cores": c, "liggghts_particle_steps_per_s": lm,
                          "wheelloader_particle_steps_per_s": om, "ratio": om / lm,
                          "samples": len(rates[f"liggghts_{stretch}_{c}"])})
    out = {"bed": bed, "timings": table, "raw_rates": rates, "steps": a.steps, "settle_steps": a.settle_steps,
           "wheelloader_warm_up_s": ours_prep.get("warm_up_s"),
           "wheelloader_threading_layer": layer}
    if a.json:
        print(json.dumps(out, indent=2))
    else:
        print("settled bed            LIGGGHTS   wheelloader   difference")
        for k, v in bed.items():
            print(f"{k:24s} {v['liggghts']:9.4f}   {v['wheelloader']:9.4f}   "
                  f"{100 * v['relative_difference']:+6.2f} %")
        print("stretch cores  LIGGGHTS [p-steps/s]  wheelloader [p-steps/s]  ratio")
        for row in table:
            print(f"{row['stretch']:>7} {row['cores']:5d}  {row['liggghts_particle_steps_per_s']:20.3g}  "
                  f"{row['wheelloader_particle_steps_per_s']:23.3g}  {row['ratio']:5.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
