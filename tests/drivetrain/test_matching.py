"""Power matching: each rating is the binding requirement from statics; the split emerges."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelloader.drivetrain import GRAVITY, ShovelForce, axle_loads, load_ground
from wheelloader.drivetrain.matching import MatchRequirements, match_power, pareto_front, size_motors
from wheelloader.errors import InputError


@pytest.fixture(scope="module")
def matched(vehicle):
    return match_power(vehicle, MatchRequirements(), dt=0.1)


def test_optimal_shovel_split_is_the_axle_load_split(vehicle):
    """Minimising slip power sum F_i s(F_i / N_i) with a convex slip curve gives equal adhesion
    use on both axles (KKT), i.e. the load-proportional split: the optimiser is not told that."""
    r = size_motors(vehicle)
    force = ShovelForce.empirical(vehicle).peak
    ax = axle_loads(vehicle, payload=vehicle.rated_payload, shovel_horizontal=force, payload_inertial=False)
    assert r.shovel_front_share == pytest.approx(ax.front_share, abs=2e-3)


def test_ratings_are_set_by_the_binding_requirements(vehicle, matched):
    v, req = vehicle, MatchRequirements()
    f = load_ground(v.ground).rolling_resistance
    eta = v.reducer.efficiency
    a1, v1 = v.first_gear_acceleration, v.first_gear_speed
    rear_power, front_power = [], []
    for payload in (0.0, v.rated_payload):
        ax = axle_loads(v, payload=payload, acceleration=a1)
        force = (v.empty_mass + payload) * a1 + f * ax.total
        front_power.append(ax.front_share * force * v1 * req.power_margin / (2 * eta))
        rear_power.append((1 - ax.front_share) * force * v1 * req.power_margin / (2 * eta))
    # rear motors: sized by the no-load acceleration; front motors: by the full-load acceleration
    assert rear_power[0] > rear_power[1] and front_power[1] > front_power[0]
    rear = matched.ratings["rear_motor"]["rated_power_W"]
    front = matched.ratings["front_motor"]["rated_power_W"]
    assert rear == pytest.approx(math.ceil(rear_power[0] / 1e3) * 1e3, abs=1e3 + 1e-6)
    assert front >= front_power[1] and front == pytest.approx(max(front_power), rel=1e-2)
    # ratio: the top speed allows at most omega_max r / v_top, and the smallest motors take it
    i_max = v.front_motor.max_speed * v.tyre.rolling_radius / v.top_speed
    assert matched.ratings["reduction_ratio"] == pytest.approx(i_max, rel=1e-4)
    # front torque carries its share of the shovel traction at the peak
    wheel = 2 * matched.ratings["reduction_ratio"] * eta / v.tyre.rolling_radius
    need = matched.requirements["shovel_traction_N"] * matched.ratings["shovel_front_share"]
    assert matched.ratings["front_motor"]["peak_torque_Nm"] * wheel >= need * (1 - 1e-6)


def test_matched_machine_meets_the_requirements_in_simulation(vehicle, matched):
    for cond in ("no_load", "full_load"):
        row = matched.table3[cond]
        assert row["energy_balance_error"] < 5e-3
        for side, motor in (("front_motor_W", "front_motor"), ("rear_motor_W", "rear_motor")):
            for p in row[side].values():
                assert p <= matched.ratings[motor]["rated_power_W"] * (1 + 1e-3)
        df = matched.runs[cond]
        steady = df[(df.time_s > 35) & (df.time_s < 42)]
        assert steady["speed_m_s"].to_numpy() == pytest.approx(vehicle.first_gear_speed, rel=3e-3)
    assert 0.47 <= matched.table3["no_load"]["front_torque_share"] <= 0.53
    assert 0.70 <= matched.table3["full_load"]["front_torque_share"] <= 0.75
    assert not matched.shovel["stalled"]
    assert matched.shovel["max_slip_front"] < 0.2 and matched.shovel["max_slip_rear"] < 0.2


def test_pareto_sweep_trades_installed_power_against_slip(vehicle):
    front = pareto_front(vehicle, weights=(0.0, 1.0, 10.0))
    slips = [p["slip_power_W"] for p in front]
    power = [p["installed_power_W"] for p in front]
    assert slips[0] >= slips[1] - 1.0 >= slips[2] - 2.0
    assert power[0] <= power[1] + 1.0 <= power[2] + 2.0


def test_a_shovel_force_beyond_the_traction_limit_is_refused(vehicle):
    mu = load_ground(vehicle.ground).traction.mu(0.2)
    too_big = 1.1 * mu * (vehicle.loaded_mass * GRAVITY)
    with pytest.raises(InputError, match="no motor rating"):
        size_motors(vehicle, MatchRequirements(shovel_force=too_big))
    with pytest.raises(InputError, match="allowed_slip"):
        MatchRequirements(allowed_slip=1.5)


def test_matching_beyond_the_traction_limit_sizes_for_what_the_tyres_transmit(vehicle):
    """900 kN (the paper's measured 35 t force) is a result: the match sizes the motors for the
    transmittable force (the root of F + f N = mu(s_allow) N, full bucket) and names the axle
    that slips first; at that force the sized split uses each axle's traction exactly."""
    from wheelloader.drivetrain.matching import max_feasible_shovel_force, slip_onset

    r = match_power(vehicle, MatchRequirements(shovel_force=900e3))
    q = r.requirements
    limit = max_feasible_shovel_force(vehicle, MatchRequirements())
    assert q["traction_limited"] and q["requested_shovel_force_N"] == 900e3
    assert q["transmittable_shovel_force_N"] == pytest.approx(limit, rel=1e-9)
    assert q["shovel_force_N"] == pytest.approx(0.999 * limit, rel=1e-9)
    onset = slip_onset(vehicle, MatchRequirements(), r.ratings["shovel_front_share"], 900e3)
    first = min(onset["slip_onset_front_N"], onset["slip_onset_rear_N"])
    assert first == pytest.approx(limit, rel=0.01)  # the optimised split loads both axles to the limit
    assert q["first_slipping_axle"] in ("front", "rear") and r.shovel["stalled"]
    # by hand at the first axle's onset: its share of F + f N equals mu(s_allow) N_axle
    ground = load_ground(vehicle.ground)
    ax = axle_loads(vehicle, payload=vehicle.rated_payload, shovel_horizontal=first, payload_inertial=False)
    axle = 0 if q["first_slipping_axle"] == "front" else 1
    share = r.ratings["shovel_front_share"] if axle == 0 else 1 - r.ratings["shovel_front_share"]
    demand = share * (first + ground.rolling_resistance * ax.total)
    assert demand == pytest.approx(ground.traction.mu(0.2) * (ax.front, ax.rear)[axle], rel=1e-3)


def test_a_dem_pass_is_read_as_a_force_along_the_insertion(tmp_path):
    """A shoveling pass's time series becomes F(insertion): the insertion phase up to the
    deepest point, depths made increasing, forces >= 0; its peak sizes the match."""
    t = np.linspace(0.0, 4.0, 401)
    depth = np.clip(np.minimum(0.8 * t - 0.2, 2.0), 0.0, None)  # in at 0.8 m/s, then the crowd
    depth[300:] = depth[300] - 0.1 * (t[300:] - t[300])  # the crowd swings the edge back
    force = 3e5 * depth**1.25
    force[:10] = -50.0  # sensor noise before contact
    csv = tmp_path / "timeseries.csv"
    csv.write_text("time_s,insertion_depth_m,shovel_force_N\n"
                   + "".join(f"{a},{b},{c}\n" for a, b, c in zip(t, depth, force, strict=True)))
    history = ShovelForce.from_shovel_result(tmp_path)
    assert history.kind == "distance" and np.all(np.diff(history.axis) > 0)
    assert history.axis[-1] == pytest.approx(2.0)
    assert history.peak == pytest.approx(3e5 * 2.0**1.25)
    assert history(1.0, 0.0) == pytest.approx(3e5, rel=0.02)
    assert np.all(history.force >= 0)
    with pytest.raises(InputError, match="--shovel-result"):
        ShovelForce.from_shovel_result(tmp_path / "nothing")
