"""Seed-averaged repose results (``replicates``): the mean and its standard error, disjoint seed sets."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from wheelloader.calibration.material import load_bulk_material
from wheelloader.calibration.repose_result import ReposeTestResult, average_replicates, replicate_seeds

ROOT = Path(__file__).resolve().parents[2]


def fake(angle: float, seed: int, runtime: float) -> ReposeTestResult:
    return ReposeTestResult(
        angle_deg=angle, angle_spread_deg=1.0, sector_angles_deg=[angle], pile_height_m=0.05,
        bulk_density_kg_m3=1500.0, particles=100, inserted=100, removed=0, runtime_s=runtime,
        simulated_time_s=2.0, steps=1000, settled=True, method="lifted_cylinder", seed=seed,
    )


def test_mean_and_standard_error_of_replicates() -> None:
    res = average_replicates([fake(20.0, 0, 1.0), fake(22.0, 1, 2.0), fake(27.0, 2, 3.0)])
    # mean 23; sample variance ((-3)^2 + (-1)^2 + 4^2) / 2 = 13; standard error sqrt(13 / 3)
    assert res.angle_deg == pytest.approx(23.0)
    assert res.angle_sem_deg == pytest.approx(math.sqrt(13.0 / 3.0))
    assert res.replicate_angles_deg == [20.0, 22.0, 27.0] and res.seeds == [0, 1, 2]
    assert res.runtime_s == pytest.approx(6.0) and res.particles == 300 and res.steps == 3000
    one = average_replicates([fake(20.0, 5, 1.0)])
    assert one.angle_deg == 20.0 and math.isnan(one.angle_sem_deg)


def test_averaging_leaves_the_single_runs_as_they_are() -> None:
    runs = [fake(20.0, 0, 1.0), fake(26.0, 1, 2.0)]
    res = average_replicates(runs)
    assert res.angle_deg == pytest.approx(23.0) and res is not runs[0]
    assert runs[0].angle_deg == 20.0 and runs[0].replicate_angles_deg == [] and runs[0].particles == 100


def test_replicate_seed_sets_are_disjoint_and_one_replicate_keeps_the_seed() -> None:
    assert replicate_seeds(7, 1) == [7]
    sets = [set(replicate_seeds(s, 4)) for s in range(5)]
    assert all(len(a) == 4 for a in sets)
    assert len(set().union(*sets)) == 20  # another base seed is another set of realizations


def test_replicates_in_the_material_file() -> None:
    cfg = load_bulk_material(ROOT / "examples" / "materials" / "soft_spheres.yaml")
    assert cfg.repose_test.replicates == 1 and cfg.particle.shape == "sphere"
    data = cfg.model_dump()
    data["repose_test"]["replicates"] = 0
    with pytest.raises(ValueError, match="replicates"):
        type(cfg).model_validate(data)


def test_the_old_import_path_and_keyword_entries_keep_working() -> None:
    """virtual_tests re-exports the split modules' names; the keyword entries reject unknown names."""
    from wheelloader.calibration import repose, virtual_tests
    from wheelloader.calibration.bulk_density import bulk_density_test

    assert virtual_tests.repose_angle_test is repose.repose_angle_test
    assert virtual_tests.average_replicates is average_replicates
    with pytest.raises(TypeError, match="lift_sped"):
        repose.repose_angle_test(None, None, radius=0.005, lift_sped=0.1)
    with pytest.raises(TypeError, match="container"):
        bulk_density_test(None, None, radius=0.005, container=12.0)
