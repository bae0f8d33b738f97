"""demo_stage: files, the Table-3 comparison it returns, and a shovel force the tyres cannot take."""

from __future__ import annotations

import json

import pytest

from wheelloader.drivetrain import GRAVITY, axle_loads, demo_stage, load_ground
from wheelloader.drivetrain.matching import max_feasible_shovel_force


def test_quick_demo_with_a_shovel_force_beyond_the_traction_limit(tmp_path, vehicle):
    limit = max_feasible_shovel_force(vehicle)
    ground = load_ground(vehicle.ground)
    ax = axle_loads(vehicle, payload=vehicle.rated_payload, shovel_horizontal=limit, payload_inertial=False)
    # at the limit, F + f N = mu(0.2) N (independent evaluation of the root)
    assert limit + ground.rolling_resistance * ax.total == pytest.approx(
        float(ground.traction.mu(0.2)) * ax.total, rel=1e-5)
    assert limit < vehicle.loaded_mass * GRAVITY

    s = demo_stage(tmp_path, quick=True, shovel_force_N=1.3 * limit)
    power = tmp_path / "power"
    for name in ("accelerate_no_load.png", "accelerate_full_load.png", "traction_shovel.png",
                 "shovel_strategies.png", "efficiency_front_motor.png", "table3.csv", "summary.json"):
        assert (power / name).stat().st_size > 0
    assert json.loads((power / "summary.json").read_text())["table3"] == s.to_dict()["table3"]
    assert s.shovel_force_peak_N == pytest.approx(1.3 * limit)
    # the given force cannot be pushed in: said in the notes, sized for the limit, the run stalls
    assert s.notes and "exceeds" in s.notes[0]
    assert s.shovel["stalled"] is True
    for cond in ("no_load", "full_load"):
        row = s.table3[cond]
        assert row["total_W"] == pytest.approx(2 * row["front_motor_W"] + 2 * row["rear_motor_W"], rel=1e-9)
    assert s.table3["no_load"]["paper_total_W"] == 456e3
    assert s.table3["full_load"]["paper_front_motor_W"] == 213e3
