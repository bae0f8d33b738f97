"""Virtual laboratory tests on the DEM engine (slow).

Truths: the repose angle rises monotonically with static and with rolling friction (Zhou et
al., Phys. Rev. E 64 (2001) 021301, and every published DEM study). It levels off at high
friction: measured here +1.9 deg from rolling friction 0.2 to 0.4 and +2.2 deg from static
friction 0.5 to 0.9, within the noise of a test-sized pile, so the asserted steps stay below
that. The density loop must hit a target bulk density within 1 %,
confirmed by an independent run.

The seed-to-seed scatter of one pile is 1.3-1.7 deg at 1500-4000 soft spheres and 3-5 deg
for 400 ore clumps (docs/validation-calibration.md, section 5), so the friction trend is
asserted on means of three independent piles of 1500 soft spheres (``replicates=3``,
standard error about 1 deg) at friction steps that move the mean angle by 6-13 deg.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from wheelloader.calibration.bulk_density import calibrate_particle_density, run_bulk_density_from_config
from wheelloader.calibration.material import load_bulk_material
from wheelloader.calibration.repose import run_repose_from_config
from wheelloader.calibration.repose_result import replicate_seeds

ROOT = Path(__file__).resolve().parents[2]
ORE = ROOT / "examples" / "materials" / "ore.yaml"
SOFT = ROOT / "examples" / "materials" / "soft_spheres.yaml"


def small_ore(count: int = 400, **factors: float):
    """The example ore with larger spheres (fewer time steps), 400 particles, a faster lift."""
    cfg = load_bulk_material(ORE)
    data = cfg.model_dump()
    data["particle"]["sphere_radius_m"] = 0.01
    data["repose_test"].update(count=count, lift_speed_m_s=0.25, aspect=1.0)
    data["bulk_density_test"]["fill_height_ratio"] = 0.8
    cfg = type(cfg).model_validate(data)
    return cfg.with_factors(factors) if factors else cfg


def mean_angle(static: float, rolling: float) -> tuple[float, float]:
    cfg = load_bulk_material(SOFT).with_factors({"static_friction": static, "rolling_friction": rolling})
    res = run_repose_from_config(cfg, count=1500, replicates=3, progress=False)
    assert res.seeds == replicate_seeds(0, 3) and len(res.replicate_angles_deg) == 3
    return res.angle_deg, res.angle_sem_deg


@pytest.mark.slow
def test_repose_angle_rises_with_static_and_rolling_friction() -> None:
    by_static = [mean_angle(mu, 0.15) for mu in (0.2, 0.5)]
    by_rolling = [mean_angle(0.5, mr) for mr in (0.08, 0.3)]
    s = [a for a, _ in by_static]
    r = [a for a, _ in by_rolling]
    print(f"static 0.2/0.5 (mu_r 0.15): {by_static}; rolling 0.08/0.3 (mu_s 0.5): {by_rolling}")
    assert s[0] < s[1], by_static
    assert r[0] < r[1], by_rolling


def soft_density_material():
    cfg = load_bulk_material(SOFT)
    data = cfg.model_dump()
    data["bulk_density_test"]["container_diameters"] = 16.0  # solid-fraction scatter ~0.5 % (section 5)
    return type(cfg).model_validate(data)


@pytest.mark.slow
def test_bulk_density_loop_converges_within_one_percent_on_the_dem() -> None:
    target = 1650.0  # kg/m^3; the soft spheres (2500 kg/m^3) pack to a solid fraction ~0.575, so rho_p ~2870
    cfg, history = calibrate_particle_density(soft_density_material(), target, seed=0, progress=False)
    assert len(history) <= 4, [h.bulk_density_kg_m3 for h in history]
    assert abs(history[-1].bulk_density_kg_m3 - target) <= 0.01 * target
    assert cfg.material.density_kg_m3 == pytest.approx(history[-1].particle_density_kg_m3)
    # an independent realization of the calibrated material (another seed) lands near the target too
    check = run_bulk_density_from_config(cfg, seed=11, progress=False)
    steps = [(h.particle_density_kg_m3, h.bulk_density_kg_m3) for h in history]
    print("density loop (rho_p, bulk):", steps, "independent:", check.bulk_density_kg_m3)
    assert abs(check.bulk_density_kg_m3 - target) <= 0.02 * target, check.bulk_density_kg_m3


@pytest.mark.slow
def test_funnel_pour_angle_rises_with_static_friction() -> None:
    """The second repose variant (a free heap poured from a rising funnel outlet) on the same ore.

    One pile each at mu_s 0.1 and 0.5. Measured, seeds 0-2 (3):
    engine aeb0c88: mu_s 0.2 -> 21.0 / 22.9 / 26.0 deg, 0.5 -> 34.5 / 35.2 / 38.9 deg;
    engine 43be83f (trajectories differ from round-off on; the contact law is the same to
    1e-15 m over the first 1200 steps of a clump drop): mu_s 0.1 -> 13.9 / 10.7 / 10.6 / 14.1,
    0.2 -> 27.0 / 20.0 / 26.3, 0.5 -> 25.5 / 30.4 / 29.5 deg. One pile of 400 clumps scatters by
    2-5 deg, so the 0.2 -> 0.5 step (+4 to +13 deg over the two engines) is too small for one
    pile each; 0.1 -> 0.5 (about +16 deg, the worst pair of single piles +11) is not.
    """
    low, high = (
        run_repose_from_config(
            small_ore(static_friction=mu), method="funnel_pour", replicates=1, progress=False
        )
        for mu in (0.1, 0.5)
    )
    print("funnel pour", low.angle_deg, high.angle_deg, low.runtime_s, high.runtime_s)
    assert low.removed <= 0.05 * low.inserted and high.removed <= 0.05 * high.inserted
    assert high.angle_deg > low.angle_deg + 5.0, (low.angle_deg, high.angle_deg)
