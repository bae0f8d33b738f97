"""The paper's static calibration sequence on real DEM repose tests (screening -> factors chosen
from its result -> full factorial -> BP inverse), beside the Bayesian result in the report."""

from __future__ import annotations

import json

import pytest
from tiny_project import SOFT, TINY, write_project

from wheelloader.project.stages import chosen_factors


def test_factors_follow_the_screening_ranking():
    # the particle density is the density calibration's: the next three effects are taken
    ranking = ["particle_density", "rolling_friction", "poisson_ratio", "static_friction", "restitution"]
    assert chosen_factors({"ranking": ranking}) == ["rolling_friction", "poisson_ratio", "static_friction"]
    assert chosen_factors({"ranking": ranking[::-1]}) == ["restitution", "static_friction", "poisson_ratio"]


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_paper_sequence_on_the_dem(tmp_path):
    from wheelloader.calibration.designs import SCREENING_FACTORS
    from wheelloader.project import run_project
    from wheelloader.project.progress import count_records

    # spheres hold a slope by their rolling friction: at half the test material's 0.1 (or with
    # little sliding friction) they spread flat, no angle to measure; the screening's baseline
    # (its runs at 0.5x and 1.5x) and the box are set where every run leaves a pile
    soft = SOFT.read_text().replace("  rolling_friction: 0.1\n", "  rolling_friction: 0.4\n", 1)
    soft = soft.replace("  static_friction: 0.5\n", "  static_friction: 0.7\n", 1)
    soft = soft.replace("static_friction: [0.2, 1.0]", "static_friction: [0.4, 1.0]")
    soft = soft.replace("rolling_friction: [0.02, 0.4]", "rolling_friction: [0.2, 0.6]")
    material = tmp_path / "spheres.yaml"
    material.write_text(soft)
    text = TINY.replace(str(SOFT), str(material)).replace(
        "compute: [static_calibration, power_matching]", "compute: [static_calibration, paper_calibration]"
    ).replace("run:\n", "paper_calibration:\n  levels: 2\n  center_points: 1\n  count: 700\nrun:\n")
    out = tmp_path / "out"
    run = run_project(write_project(tmp_path, text), out)
    scr = run.results["paper_screening"]["summary"]
    fac = run.results["paper_factorial"]
    # 2^(6-1) fractional factorial + 1 centre run, each one stored DEM run
    assert scr["runs"] == 33
    assert count_records([out / "work" / "paper_screening" / "store"]) == 33
    assert set(scr["ranking"]) == set(SCREENING_FACTORS)
    # the factorial's factors are the screening's three largest effects without the density
    assert fac["factors"] == [f for f in scr["ranking"] if f != "particle_density"][:3]
    # the 2^3 factorial plus the BP inverse's verification run
    assert fac["result"]["dem_runs"] == 2**3 + 1
    assert count_records([out / "work" / "paper_factorial" / "store"]) == 9
    for f in fac["factors"]:
        lo, hi = fac["bounds"][f]
        assert lo <= fac["result"]["params"][f] <= hi
    # the report sets the sequence's result and cost beside the Bayesian one
    table = json.loads((out / "report.json").read_text())["tables"]["paper_vs_bayes"]
    assert [r[1] for r in table["rows"]] == [33 + 9, run.results["static_calibration"]["summary"]["dem_runs"]]
    angle = fac["result"]["simulated"]["repose_angle_deg"]
    assert table["rows"][0][-2] == pytest.approx(angle if angle is not None else float("nan"), nan_ok=True)
