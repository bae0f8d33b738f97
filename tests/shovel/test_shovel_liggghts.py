"""Our engine against LIGGGHTS 3.8 on the identical 5 t slice pass (``make validate``).

Truth: an established engine run on the same case. LIGGGHTS-PUBLIC has no multi-sphere
clumps, so the case uses spheres of the ore clump's volume (``benchmarks/shovel.py``
``sphere_material``), a steel ground, the default 5 t pile at scale 4 and the standard S1
pass. LIGGGHTS' result was recorded by

    python benchmarks/shovel.py --liggghts --skip-standard --scale 4 --threads 2 --repeats 2

(LIGGGHTS-PUBLIC 3.8.0, 2 MPI ranks; the pile built with 2 threads, as here, so it is the same
packing bit for bit); this test reruns our engine on the same pile and pass and compares:
peak shovel force within 10 %, payload within 5 %, force-time curves correlated (Pearson
coefficient reported and required above 0.8). The scatter of one pass's peak is itself of
that order: the same case on another packing (pile built with 1 thread) gave LIGGGHTS 50.0
kN against this recording's 42.5 kN, and our engine 45.8 against 45.1 kN.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
REF = ROOT / "tests" / "data" / "liggghts" / "shovel_5t_spheres.json"

pytestmark = [pytest.mark.slow, pytest.mark.validation]


@pytest.fixture(scope="module")
def pair():
    if not REF.exists():
        pytest.skip(f"no LIGGGHTS reference recorded at {REF}")
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from shovel import sphere_material

    from wheelloader.bucket import load_class
    from wheelloader.shovel import build_pile, default_pile_spec, simulate

    ref = json.loads(REF.read_text())
    machine = load_class("5t")
    mat = sphere_material()
    spec = default_pile_spec(machine, mat, scale=4.0).model_copy(update={"ground": "steel"})
    pile = build_pile(spec, mat, cache_dir=ROOT / ".wheelloader-cache" / "piles", threads=2)
    ours = simulate(machine, pile, threads=2, progress=False)
    return ref, ours


def test_peak_shovel_force_within_10_percent_of_liggghts(pair):
    ref, ours = pair
    assert ours.summary.peak_shovel_force_N == pytest.approx(ref["peak_shovel_force_N"], rel=0.10)


def test_payload_within_5_percent_of_liggghts(pair):
    ref, ours = pair
    assert ours.summary.payload_kg == pytest.approx(ref["payload_kg"], rel=0.05)


def test_force_time_curves_correlate(pair):
    ref, ours = pair
    t = ours.series["time_s"]
    theirs = np.interp(t, ref["time_s"], ref["shovel_force_N"])
    r = float(np.corrcoef(ours.series["shovel_force_N"], theirs)[0, 1])
    print("Pearson correlation of the force-time curves:", r)
    assert r > 0.8
