#!/usr/bin/env python3
"""Build ``tests/data/liggghts/micro_impacts.npz``: three-sphere impacts run in LIGGGHTS 3.8.

The case (``benchmarks/liggghts_micro/``): the settle material (E 5e6 Pa, nu 0.3, e 0.5,
mu_s 0.5, ``cdt`` rolling friction 0.1 or 0), sphere 1 hitting the floor obliquely while
spinning about an axis that is partly normal to the floor (torsion), spheres 2 and 3
colliding obliquely, both spinning; 400 steps of 1e-5 s, every step dumped at full
precision. The test ``tests/dem/test_liggghts_micro.py`` replays it in our engine.

usage: python benchmarks/make_liggghts_micro_reference.py --workdir /tmp/lig_micro
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
CASE = HERE / "liggghts_micro"
OUT = HERE.parent / "tests" / "data" / "liggghts" / "micro_impacts.npz"
RUNS = {"cdt": 0.1, "nr": 0.0}  # dump tag -> rolling friction coefficient


def read_dump(path: Path) -> np.ndarray:
    """States (frames, atoms, 9): x y z vx vy vz wx wy wz [SI], atoms sorted by id."""
    frames = []
    for block in path.read_text().split("ITEM: TIMESTEP\n")[1:]:
        rows = block.strip().splitlines()[8:]
        frames.append(np.array([[float(v) for v in r.split()[1:]] for r in rows]))
    return np.array(frames)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--workdir", type=Path, required=True)
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    args.workdir.mkdir(parents=True, exist_ok=True)
    for f in CASE.iterdir():
        shutil.copy(f, args.workdir)
    version = ""
    states = {}
    for tag, rolling in RUNS.items():
        cmd = ["liggghts", "-in", "in.micro", "-var", "rolling", str(rolling), "-var", "tag", tag]
        run = subprocess.run(cmd, cwd=args.workdir, check=True, capture_output=True, text=True)
        version = next(ln for ln in run.stdout.splitlines() if ln.startswith("LIGGGHTS ("))
        states[tag] = read_dump(args.workdir / f"micro_{tag}.dump")
    arrays = {f"states_{k}": v for k, v in states.items()}
    np.savez_compressed(args.out, version=np.array(version), dt=1e-5, tags=np.array(list(RUNS)),
                        rolling_friction=np.array(list(RUNS.values())), **arrays)
    print(f"wrote {args.out} ({version})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
