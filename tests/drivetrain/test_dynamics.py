"""Scenario physics: energy balance, step convergence, steady states, the design rule, strategies."""

from __future__ import annotations

import numpy as np
import pytest

from wheelloader.drivetrain import (
    WHEELS,
    axle_loads,
    energy_balance,
    load_ground,
    shovel,
    simulate,
)

# Issue 5 asks for 0.5 %; the balance is integrated with the states (rtol 1e-6) and holds to
# < 1e-6 of the electrical energy in, so a missing or mis-signed term of 1e-5 already fails.
BALANCE_TOL = 1e-5


def residual_share(bal) -> float:
    """|E_dc - sum of sinks| as a share of the electrical energy put in."""
    return abs(bal.residual_J) / abs(bal.electrical_in_J)


@pytest.mark.parametrize("load", ["none", "full"])
def test_energy_balance_of_the_acceleration_run(accel_runs, load):
    bal = energy_balance(accel_runs[load])
    assert residual_share(bal) < BALANCE_TOL
    sinks = bal.sinks_J
    # every term is physical: losses and dissipation positive, kinetic energy back to ~0 at standstill
    assert all(sinks[k] > 0 for k in ("rolling", "slip", "copper", "iron", "constant", "reducer", "inverter"))
    assert abs(sinks["kinetic"]) < 1e-3 * bal.electrical_in_J
    # the integrated DC energy agrees with a trapezoid of the sampled inverter powers
    df = accel_runs[load]
    p_dc = df[[f"inverter_dc_power_{w}_W" for w in WHEELS]].sum(axis=1)
    assert np.trapezoid(p_dc, df["time_s"]) == pytest.approx(bal.electrical_in_J, rel=1e-4)  # obs. 5e-6


def test_energy_balance_of_shoveling_includes_the_work_against_the_pile(shovel_runs):
    for name, df in shovel_runs.items():
        bal = energy_balance(df)
        assert residual_share(bal) < BALANCE_TOL, name
        # independent check of the shovel work: trapezoid of F v over the output samples
        work = np.trapezoid(df["shovel_force_N"] * df["speed_m_s"], df["time_s"])
        assert bal.sinks_J["shovel"] == pytest.approx(work, rel=1e-4), name  # observed < 6e-6


@pytest.mark.parametrize("load", ["none", "full"])
def test_full_throttle_settles_at_first_gear_speed_with_rolling_resistance_balance(vehicle, accel_runs, load):
    df = accel_runs[load]
    steady = df[(df.time_s > 35.0) & (df.time_s < 42.0)]
    assert steady["speed_m_s"].to_numpy() == pytest.approx(vehicle.first_gear_speed, rel=1e-6)
    f = load_ground(vehicle.ground).rolling_resistance
    mass = vehicle.empty_mass + (vehicle.rated_payload if load == "full" else 0.0)
    tractive = steady[[f"wheel_torque_{w}_Nm" for w in WHEELS]].sum(axis=1) / vehicle.tyre.rolling_radius
    # at constant speed the wheels push exactly against rolling resistance f m g
    assert tractive.to_numpy() == pytest.approx(f * mass * 9.81, rel=1e-6)
    # electric braking brings it to a standstill by 58 s
    assert abs(df["speed_m_s"].iloc[-1]) < 0.01
    assert df["time_s"].iloc[-1] == pytest.approx(58.0)


def test_halving_the_time_step_changes_peak_powers_by_less_than_half_a_percent(vehicle, accel_runs):
    from wheelloader.drivetrain import accelerate

    coarse = accel_runs["full"].attrs["summary"]
    fine = simulate(vehicle, accelerate(vehicle, "full"), "load", dt=0.025).attrs["summary"]
    for w in WHEELS:
        a, b = coarse.peak_motor_power_W[w], fine.peak_motor_power_W[w]
        assert abs(a - b) / b < 5e-3, w
    engine_c, engine_f = coarse.peak_engine_power_W, fine.peak_engine_power_W
    assert abs(engine_c - engine_f) / engine_f < 5e-3


@pytest.mark.parametrize("load, low, high", [("none", 0.47, 0.53), ("full", 0.70, 0.75)])
def test_design_rule_emerges_from_axle_loads_at_peak_tractive_effort(vehicle, accel_runs, load, low, high):
    """The paper's rule (50/50 no load, 70-75 % front full load) is not put into the model: the
    load-proportional VCU split follows the estimated normal loads, which come from the geometry
    and the load transfer at the acceleration of the peak tractive effort."""
    df = accel_runs[load]
    s = df.attrs["summary"]
    row = df.iloc[(df["time_s"] - s.time_of_peak_tractive_effort_s).abs().idxmin()]
    payload = vehicle.rated_payload if load == "full" else 0.0
    statics = axle_loads(vehicle, payload=payload, acceleration=float(row["acceleration_m_s2"]))
    assert s.front_torque_share == pytest.approx(statics.front_share, abs=5e-3)
    assert low <= s.front_torque_share <= high


def test_equal_split_spins_the_lighter_rear_axle_where_the_load_split_does_not(vehicle, shovel_runs):
    """Issue 5 expects the equal split to make the FRONT axle slip. For the bundled machine the
    full bucket and the downward pile reaction load the front axle, so under equal torque the
    lighter REAR axle runs out of adhesion first. Statics predicts it: at the peak shovel force
    half the needed traction exceeds mu_max N_rear but not mu_max N_front."""
    force = shovel(vehicle).meta["peak_force"]
    mu = load_ground(vehicle.ground).traction.mu_max
    ax = axle_loads(vehicle, payload=vehicle.rated_payload, shovel_horizontal=force, payload_inertial=False)
    need = force + load_ground(vehicle.ground).rolling_resistance * ax.total
    assert need / 2 > mu * ax.rear and need / 2 < mu * ax.front and need < mu * ax.total
    eq = shovel_runs["equal"].attrs["summary"]
    ld = shovel_runs["load"].attrs["summary"]
    assert eq.shovel_max_slip_rear > 0.5 and eq.max_adhesion_use_rear > 0.99   # rear spins
    assert eq.shovel_max_slip_front < 0.15
    assert ld.shovel_max_slip_front < 0.2 and ld.shovel_max_slip_rear < 0.2
    assert ld.shovel_slip_energy_J < 0.1 * eq.shovel_slip_energy_J
    assert not ld.stalled
    # slip control caps the rear slip near its target band instead of letting it spin
    sc = shovel_runs["slip-control"].attrs["summary"]
    assert sc.shovel_max_slip_rear < 0.15 + 0.10 + 0.02


def test_loader_stalls_on_gravel_when_the_pile_needs_more_than_the_traction_limit(vehicle):
    gravel = load_ground("gravel")
    sc = shovel(vehicle, ground="gravel")
    force = sc.meta["peak_force"]
    ax = axle_loads(vehicle, payload=vehicle.rated_payload, shovel_horizontal=force, payload_inertial=False)
    assert force > gravel.traction.mu_max * ax.total       # statics: cannot be pushed in
    s = simulate(vehicle, sc, "load", dt=0.05).attrs["summary"]
    assert s.stalled
    # held by the pile at creep speed (below the pile-reaction regularisation speed) for seconds
    assert s.stalled_time_s > 5.0
    assert s.insertion_time_s > 3 * simulate(vehicle, shovel(vehicle), "load", dt=0.05).attrs[
        "summary"].insertion_time_s


def test_dc_bus_power_limit_is_enforced_and_the_shortfall_reported(vehicle):
    from wheelloader.drivetrain import accelerate

    weak = vehicle.model_copy(deep=True)
    weak.engine.torque_curve_Nm = [x * 0.15 for x in vehicle.engine.torque_curve_Nm]
    genset = weak.genset_power()
    df = simulate(weak, accelerate(weak, "full"), "load", dt=0.05)
    assert df["bus_power_W"].max() <= genset * (1 + 1e-9)
    assert df["shortfall_W"].max() > 0.05 * genset
    assert residual_share(energy_balance(df)) < BALANCE_TOL


def test_overloaded_bucket_tips_the_machine_and_stops_the_run(vehicle):
    """Statics: the rear wheels lift when m_p d > m_e a (payload moment about the front axle
    exceeds the machine's); the simulation stops with a SimulationError rather than going on."""
    from wheelloader.drivetrain import Phase, Scenario
    from wheelloader.errors import SimulationError

    tipping = vehicle.empty_mass * vehicle.cog_behind_front_axle / vehicle.payload_ahead_of_front_axle
    assert axle_loads(vehicle, payload=0.99 * tipping).rear > 0
    assert axle_loads(vehicle, payload=1.01 * tipping).rear < 0
    sc = Scenario("overload", (Phase("hold", 1.0, "hold", payload=1.01 * tipping),))
    with pytest.raises(SimulationError, match="tips"):
        simulate(vehicle, sc, "load")


def test_scenarios_by_name(vehicle):
    from wheelloader.errors import InputError

    df = simulate(vehicle, "accelerate-none", "equal", dt=0.1)
    assert df.attrs["summary"].front_torque_share == pytest.approx(0.5, abs=1e-9)
    with pytest.raises(InputError, match="scenario"):
        simulate(vehicle, "drift", "equal")


def test_shovel_peaks_converge_and_radau_agrees_with_bdf(vehicle, shovel_runs):
    import wheelloader.drivetrain.dynamics as dyn

    coarse = shovel_runs["load"].attrs["summary"]
    fine = simulate(vehicle, shovel(vehicle), "load", dt=0.01).attrs["summary"]
    for w in WHEELS:
        a, b = coarse.peak_motor_power_W[w], fine.peak_motor_power_W[w]
        assert abs(a - b) / b < 5e-3, w
    slip_c, slip_f = coarse.shovel_slip_energy_J, fine.shovel_slip_energy_J
    assert abs(slip_c - slip_f) / slip_f < 5e-3
    # an independent stiff integrator (implicit Runge-Kutta) gives the same answer
    method = dyn._METHOD
    try:
        dyn._METHOD = "Radau"
        radau = simulate(vehicle, shovel(vehicle), "load", dt=0.02).attrs["summary"]
    finally:
        dyn._METHOD = method
    for w in WHEELS:
        assert radau.peak_motor_power_W[w] == pytest.approx(coarse.peak_motor_power_W[w], rel=1e-4)
    assert radau.insertion_time_s == pytest.approx(coarse.insertion_time_s, rel=1e-4)


def test_time_history_on_gravel_stalls_and_on_rock_does_not(vehicle):
    """A force-time history has no target depth: the loader stalls when the pile holds it at creep
    speed, which statics predicts for gravel (F_end > mu_max sum N) and excludes for broken rock."""
    import numpy as np

    from wheelloader.drivetrain import ShovelForce

    t = np.linspace(0.0, 5.0, 26)
    force = ShovelForce(kind="time", axis=t, force=6.5e5 * np.minimum(t / 3.0, 1.0), label="ramp")
    ax = axle_loads(vehicle, payload=vehicle.rated_payload, shovel_horizontal=6.5e5, payload_inertial=False)
    assert 6.5e5 > load_ground("gravel").traction.mu_max * ax.total
    assert 6.5e5 + 0.0275 * ax.total < 0.8 * load_ground("broken_rock").traction.mu_max * ax.total
    on_gravel = simulate(vehicle, shovel(vehicle, force, ground="gravel"), "load", dt=0.05).attrs["summary"]
    on_rock = simulate(vehicle, shovel(vehicle, force), "load", dt=0.05).attrs["summary"]
    assert on_gravel.stalled and not on_rock.stalled
    assert on_gravel.insertion_m < on_rock.insertion_m


def test_uphill_run_books_the_potential_energy(vehicle):
    """On a 10 % grade the balance gains a potential-energy term equal to m g sin(theta) times the
    distance travelled; the machine is held at standstill on the slope before and after."""
    import math

    from wheelloader.drivetrain import accelerate

    theta = math.atan(0.10)
    df = simulate(vehicle, accelerate(vehicle, "full", grade=theta), "load", dt=0.1)
    bal = energy_balance(df)
    assert residual_share(bal) < BALANCE_TOL
    distance = df["position_m"].iloc[-1] - df["position_m"].iloc[0]
    assert distance > 50.0
    expected = vehicle.loaded_mass * 9.81 * math.sin(theta) * distance
    assert bal.sinks_J["grade"] == pytest.approx(expected, rel=1e-6)
    assert abs(df.loc[df.time_s < 10.0, "speed_m_s"]).max() < 1e-3   # held on the slope


def test_electrical_side_of_the_run_follows_the_component_models(vehicle, accel_runs):
    """The energy balance books the reducer and inverter losses as differences of powers, so it
    cannot see a wrong loss model. Check every sample against the component classes (tested
    against the hand formulas in test_components): motor terminal power from
    TractionMotor.electrical_power, DC power from Inverter.dc_power, wheel torque through the
    reducer with the efficiency in the direction of the power flow. The V-cycle brakes hard
    enough to regenerate (terminal power < 0), the acceleration run does not."""
    from wheelloader.drivetrain import v_cycle

    i, eta = vehicle.reducer.ratio, vehicle.reducer.efficiency
    cycle = simulate(vehicle, v_cycle(vehicle), "load", dt=0.2)
    for df in (accel_runs["full"], cycle):
        for w, motor in zip(WHEELS, vehicle.motors(), strict=True):
            t_m, w_m = df[f"motor_torque_{w}_Nm"].to_numpy(), df[f"motor_speed_{w}_rad_s"].to_numpy()
            p_ac = df[f"motor_elec_power_{w}_W"].to_numpy()
            assert p_ac == pytest.approx(motor.electrical_power(t_m, w_m), rel=1e-9, abs=1e-6)
            assert df[f"inverter_dc_power_{w}_W"].to_numpy() == pytest.approx(
                vehicle.inverter.dc_power(p_ac), rel=1e-9, abs=1e-6)
            assert np.all(np.abs(t_m) <= motor.max_torque(w_m) * (1 + 1e-9) + 1e-9)
            motoring = t_m * w_m >= 0
            t_w = df[f"wheel_torque_{w}_Nm"].to_numpy()
            assert t_w[motoring] == pytest.approx(t_m[motoring] * i * eta, rel=1e-9, abs=1e-6)
            assert t_w[~motoring] == pytest.approx(t_m[~motoring] * i / eta, rel=1e-9, abs=1e-6)
    assert (cycle["motor_elec_power_fl_W"] < -1e4).any()  # regeneration is exercised


def test_shovel_uphill_books_the_weight_of_the_scooped_fill(vehicle):
    """The fill scooped during the insertion adds weight (not inertia): on a grade its downhill
    component g sin(theta) per kg is work done against gravity, W = g sin(theta) int (m + fill) v dt."""
    import math
    from dataclasses import replace

    theta = math.atan(0.05)
    df = simulate(vehicle, replace(shovel(vehicle), grade=theta), "load", dt=0.05)
    bal = energy_balance(df)
    assert residual_share(bal) < BALANCE_TOL
    mass = vehicle.empty_mass + df["bucket_fill_kg"]
    expected = 9.81 * math.sin(theta) * np.trapezoid(mass * df["speed_m_s"], df["time_s"])
    assert df["bucket_fill_kg"].iloc[-1] == pytest.approx(vehicle.rated_payload, rel=1e-9)
    assert bal.sinks_J["grade"] == pytest.approx(expected, rel=1e-4)
