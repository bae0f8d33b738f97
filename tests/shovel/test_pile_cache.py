"""The pile cache: one settled pile serves every bucket interaction, and carries the caller's.

A pile is written to the cache under its key by hand (no DEM run), then asked for with
materials that differ only in what the pile does not depend on (the particle-bucket
coefficients) and in what it does (a particle-particle coefficient)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wheelloader.calibration.material import load_bulk_material
from wheelloader.shovel.pile import Pile, PileSpec, build_pile, code_version, pile_key

ORE = Path(__file__).resolve().parents[2] / "examples" / "materials" / "ore.yaml"


def _fake_pile(spec: PileSpec, material) -> Pile:
    n = 4
    return Pile(
        spec=spec,
        material=material,
        key=pile_key(spec, material),
        positions=np.zeros((n, 3)),
        orientations=np.tile([1.0, 0, 0, 0], (n, 1)),
        scales=np.ones(n),
        masses=np.ones(n),
        toe_x=0.0,
        crest_x=1.0,
        back_x=2.0,
        height=0.8,
        bulk_density=1800.0,
        face_angle_deg=38.0,
        target_face_angle_deg=38.0,
        particle_count=n,
        sphere_count=3 * n,
        particle_length=0.1,
        sphere_radius_min=0.02,
        settle_time=1.0,
        wall_time=1.0,
    )


def test_cached_pile_is_shared_across_bucket_coefficients_and_carries_the_callers(tmp_path) -> None:
    spec = PileSpec(slice_width=0.4)
    ore = load_bulk_material(ORE)
    pile = _fake_pile(spec, ore)
    pile.save(tmp_path / f"pile-{pile.key}.npz")
    rough = ore.with_factors({"bucket_static_friction": 0.9, "bucket_rolling_friction": 0.2})
    assert pile_key(spec, rough) == pile.key
    got = build_pile(spec, rough, cache_dir=tmp_path)  # from the cache: no DEM run
    assert got.from_cache and got.bulk_density == 1800.0
    # the returned pile carries the caller's bucket coefficients, which the run then uses
    b = got.material_for_run().bucket_interaction()
    assert (b.static_friction, b.rolling_friction) == (0.9, 0.2)
    assert got.material_for_run().dem_objects()["bucket_interaction"].static_friction == 0.9
    # a particle-particle coefficient changes the pile: another key
    assert pile_key(spec, ore.with_factors({"static_friction": 0.7})) != pile.key


def test_code_version_is_a_stable_stamp() -> None:
    assert code_version() == code_version() and len(code_version()) == 16
