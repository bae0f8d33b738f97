"""Our engine against LIGGGHTS 3.8 on the settle case (20,000 spheres poured onto a floor, 1 s).

The reference (``tests/data/liggghts/settle_reference.json``, made by
``benchmarks/make_liggghts_reference.py``) is the bed after 100,000 steps (1 s) of LIGGGHTS'
``in.settle_prep`` from the shared lattice ``settle_init.csv``. Both beds are measured with the
same functions (``benchmarks/bed_metrics.py``).
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))

from bed_metrics import bed_metrics, contacts_per_particle  # noqa: E402

DATA = ROOT / "tests" / "data" / "liggghts"
# "settle": the full case (20,000 spheres, 1 s). "settle_20layers": the first 7,220 spheres
# (20 lattice layers) of the same lattice, 0.8 s -- a cheaper variant proposed for CI.
CASES = ["settle", "settle_20layers"]
# The 20-layer variant (7,220 spheres, 80,000 steps, ~1.5 min on one core) runs in the suite;
# the full case (20,000 spheres, 100,000 steps, ~6 min) when WHEELLOADER_LIGGGHTS_COMPARE=full.
_COMPARE = os.environ.get("WHEELLOADER_LIGGGHTS_COMPARE", "")
RUN_CASES = CASES if _COMPARE == "full" else ["settle_20layers"]


def _reference(case: str) -> dict:
    return json.loads((DATA / f"{case}_reference.json").read_text())


@pytest.mark.parametrize("case", CASES)
def test_stored_reference_is_consistent_with_its_positions(case):
    """The stored metrics follow from the stored positions, and our contact count of those
    positions equals LIGGGHTS' own ``compute contact/atom`` count at the same step."""
    ref = _reference(case)
    d = np.load(DATA / f"{case}_positions.npz")
    m = bed_metrics(d["positions"], d["radii"])
    for key in ("bed_height_m", "central_solid_fraction", "contacts_per_particle"):
        assert m[key] == pytest.approx(ref["metrics"][key], rel=1e-12)
    _, n_contacts = contacts_per_particle(d["positions"], d["radii"])
    assert n_contacts == ref["liggghts_particle_contacts"]
    assert "3.8" in ref["liggghts_version"]
    # the reference bed is at rest: kinetic energy per sphere << m g d (about 1.3e-4 J)
    assert ref["kinetic_energy_per_particle_J"] < 1e-8


@pytest.mark.slow
@pytest.mark.timeout(1500)
@pytest.mark.parametrize("case", RUN_CASES)
def test_settled_bed_matches_liggghts_within_2_percent(tmp_path, case):
    import settle  # benchmarks/settle.py: the case, built exactly as the benchmark builds it

    ref = _reference(case)
    n = ref["metrics"]["n_spheres"]
    pos = settle.load_init(settle.settle_init_csv(tmp_path))[:n]  # the lattice fills layer by layer
    sim = settle.build_simulation(pos)
    sim.failure_dir = tmp_path  # a failure checkpoint goes to the test's folder, not the checkout
    sim.step(ref["steps"])
    ours = bed_metrics(sim.spheres.positions, sim.spheres.radii)
    assert sim.removed_count == 0
    for key in ("bed_height_m", "central_solid_fraction", "contacts_per_particle"):
        assert ours[key] == pytest.approx(ref["metrics"][key], rel=0.02), key
    # the engine's own contact statistics count the same overlaps
    assert sim.contact_statistics().coordination == pytest.approx(ours["contacts_per_particle"], rel=1e-12)
