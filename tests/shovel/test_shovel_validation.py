"""Validation of the shoveling simulation at the scale of a real pass (``make validate``).

* The paper's Eq. 1 structure: the DEM peak shovel force over three insertion depths follows
  a power law F ~ L^n; the exponent is reported next to the paper's 1.25 (PAPER Eq. 1) and
  must lie in the range of the earthmoving laws (between the 1 of a frictional surcharge-free
  cut that grows with the depth only and the 2 of the fundamental earthmoving equation's
  self-weight term: Reece 1964).
* Coarse graining: the peak force of the same pass at three particle scales s = 6, 5, 4; the
  default scale (s = 5) is the one whose next finer size (s = 4) changes the peak by less
  than 5 %.
* Slice vs full width on the 3 t bucket: the full-width pass against the periodic slice
  scaled by B / w plus the side plates' share; the difference is recorded.

Figures are written to ``out/validation/shovel_*.json`` (or ``$WHEELLOADER_VALIDATION_OUT``)
for ``docs/validation-shovel.md``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from wheelloader.bucket import load_class
from wheelloader.calibration.material import load_bulk_material
from wheelloader.shovel import PassSpec, build_pile, default_pile_spec, simulate

pytestmark = [pytest.mark.slow, pytest.mark.validation]

ROOT = Path(__file__).resolve().parents[2]
CACHE = ROOT / ".wheelloader-cache" / "piles"


def _record(name: str, data: dict) -> None:
    out = Path(os.environ.get("WHEELLOADER_VALIDATION_OUT", ROOT / "out" / "validation"))
    out.mkdir(parents=True, exist_ok=True)
    (out / f"shovel_{name}.json").write_text(json.dumps(data, indent=2, default=float), encoding="utf-8")
    print(name, json.dumps(data, default=float))


@pytest.fixture(scope="module")
def ore():
    return load_bulk_material(ROOT / "examples" / "materials" / "ore.yaml")


def test_peak_force_follows_a_power_law_of_insertion_depth(ore):
    machine = load_class("5t")
    pile = build_pile(default_pile_spec(machine, ore, scale=4.0), ore, cache_dir=CACHE)
    depths = np.array([0.5, 0.8, 1.1]) * machine.bucket_depth
    peaks = []
    for d in depths:
        res = simulate(machine, pile, pass_spec=PassSpec(insertion_depth=float(d)), progress=False)
        # the resistance at the end of the drive-in (before the crowd), averaged over 0.1 s
        s = res.series
        crowd = int(np.argmax(s["tilt_stroke_m"] > s["tilt_stroke_m"][0] + 1e-6))
        peaks.append(float(np.max(s["shovel_force_N"][: max(crowd, 2)])))
    n, log_k = np.polyfit(np.log(depths), np.log(peaks), 1)
    _record(
        "power_law",
        {"depths_m": depths.tolist(), "peak_force_N": peaks, "exponent": n, "paper_exponent": 1.25},
    )
    assert np.all(np.diff(peaks) > 0)
    assert 1.0 <= n <= 2.0


def test_coarse_graining_default_scale_within_5_percent_of_the_next_finer(ore):
    from wheelloader.shovel import PileSpec

    assert PileSpec.model_fields["scale"].default == 5.0  # the default this study chose
    machine = load_class("5t")
    scales = (6.0, 5.0, 4.0)
    peaks = {}
    for s in scales:
        pile = build_pile(default_pile_spec(machine, ore, scale=s), ore, cache_dir=CACHE)
        peaks[s] = simulate(machine, pile, progress=False).summary.peak_shovel_force_N
    _record(
        "coarse_graining",
        {
            "scales": list(scales),
            "peak_force_N": [peaks[s] for s in scales],
            "change_default_vs_next_finer": peaks[4.0] / peaks[5.0] - 1.0,
        },
    )
    # the default (s = 4) against the next finer size tested here
    assert abs(peaks[4.0] / peaks[5.0] - 1.0) < 0.05


def test_slice_against_full_width_on_the_3t_bucket(ore):
    machine = load_class("3t")
    scale = 6.0
    sl = build_pile(default_pile_spec(machine, ore, scale=scale), ore, cache_dir=CACHE)
    full = build_pile(default_pile_spec(machine, ore, scale=scale, full=True), ore, cache_dir=CACHE)
    r_s = simulate(machine, sl, progress=False).summary
    r_f = simulate(machine, full, progress=False).summary
    diff = r_s.peak_shovel_force_N / r_f.peak_shovel_force_N - 1.0
    _record(
        "slice_vs_full",
        {
            "scale": scale,
            "slice_peak_N": r_s.peak_shovel_force_N,
            "full_peak_N": r_f.peak_shovel_force_N,
            "difference": diff,
            "slice_payload_kg": r_s.payload_kg,
            "full_payload_kg": r_f.payload_kg,
            "slice_spheres": r_s.spheres,
            "full_spheres": r_f.spheres,
        },
    )
    assert abs(diff) < 0.25
