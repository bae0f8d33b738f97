"""The two-way co-simulation of traction and pile, checked with known force laws in place of the DEM.

Truths: the drivetrain-only replay of the same force law (the vehicle model solved in one
piece, with an event at the insertion depth); the conservation of energy (wheel-torque work
against the kinetic energy change and the work on the bucket, rolling resistance and slip,
each integrated from the time histories); the front tyres' traction limit from the axle
statics and the traction curve, solved by hand. The DEM runs of the same coupling are in
``test_cosim_dem.py``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq
from typer.testing import CliRunner

from wheelloader.bucket import load_class
from wheelloader.cli import app
from wheelloader.drivetrain import dynamics
from wheelloader.drivetrain.scenarios import ShovelForce, shovel
from wheelloader.drivetrain.summary import WHEELS
from wheelloader.drivetrain.tyre import Ground, TractionCurve
from wheelloader.drivetrain.vehicle import Vehicle, axle_loads, load_vehicle
from wheelloader.errors import InputError
from wheelloader.shovel.cosim import ForceLawPile, S1Command, check_interval, cosimulate, vehicle_for
from wheelloader.shovel.path import PassSpec

MACHINE = load_class("35t")
VEHICLE = load_vehicle("35t")
DEPTH = S1Command(MACHINE, PassSpec()).insertion_depth
C = 600e3 / DEPTH**2  # F = C x^2: 600 kN at the insertion depth


def square_law(x: float, t: float) -> float:
    return C * min(x, DEPTH) ** 2


def at_depth(df, depth: float = DEPTH) -> dict[str, float]:
    """Time [s], speed [m/s] and slip energy [J] where the vehicle has travelled ``depth`` [m]."""
    x = df["position_m"].to_numpy()
    i = int(np.searchsorted(x, depth))
    seg = slice(i - 1, i + 1)
    keys = ("time_s", "speed_m_s", "E_slip_J")
    return {k: float(np.interp(depth, x[seg], df[k].to_numpy()[seg])) for k in keys}


@pytest.mark.parametrize("strategy", ["equal", "slip-control"])
def test_coupled_law_matches_the_drivetrain_replay(strategy) -> None:
    x = np.linspace(0.0, DEPTH, 400)
    replay = dynamics.simulate(
        VEHICLE, shovel(VEHICLE, ShovelForce("distance", x, C * x * x), fill=False, approach_speed=1.0),
        strategy, dt=0.005,
    )
    pile = ForceLawPile(square_law, VEHICLE.shovel_vertical_fraction)
    coupled = cosimulate(MACHINE, VEHICLE, pile, strategy=strategy, interval=0.01)
    a, b = at_depth(coupled.vehicle), at_depth(replay)
    for key in a:
        assert a[key] == pytest.approx(b[key], rel=0.005), key
    # the held force reached the law's value at the depth
    assert coupled.summary["peak_shovel_force_N"] == pytest.approx(600e3, rel=0.005)


def energy_terms(df, vehicle: Vehicle) -> tuple[float, float, float]:
    """Over a run's time history ``df``: the work of the wheel torques (the energy the drivetrain
    delivers to the wheels: DC input less the motor, reducer and inverter losses), the kinetic
    energy change from the speeds of the last and first rows (vehicle and rotating parts), and
    the work on the bucket, rolling resistance, slip and grade together [J]."""
    end = df.iloc[-1]
    losses = sum(end[f"E_{k}_J"] for k in ("copper", "iron", "constant", "reducer", "inverter"))
    rotors = np.array([m.rotor_inertia for m in vehicle.motors()])
    J = vehicle.tyre.wheel_inertia + rotors * vehicle.reducer.ratio**2
    omega = df[[f"wheel_speed_{w}_rad_s" for w in WHEELS]].to_numpy()
    ke = 0.5 * vehicle.empty_mass * df["speed_m_s"].to_numpy() ** 2 + 0.5 * (J * omega**2).sum(axis=1)
    sinks = sum(end[f"E_{k}_J"] for k in ("shovel", "rolling", "slip", "grade"))
    return float(end["E_dc_traction_J"] - losses), float(ke[-1] - ke[0]), float(sinks)


def test_energy_is_conserved_over_the_pass() -> None:
    """Work of the wheel torques = kinetic energy change + work on the bucket + rolling
    resistance + slip losses, over the pass (:func:`energy_terms`); the work on the bucket
    also against the trapezoid of the held force times speed."""
    pile = ForceLawPile(square_law, VEHICLE.shovel_vertical_fraction)
    df = cosimulate(MACHINE, VEHICLE, pile, strategy="equal", interval=0.01).vehicle
    wheel_work, ke_change, sinks = energy_terms(df, VEHICLE)
    end = df.iloc[-1]
    assert end["E_shovel_J"] > 4e5  # the pile took most of the work
    assert wheel_work == pytest.approx(ke_change + sinks, rel=0.01)
    t = df["time_s"].to_numpy()
    assert np.trapezoid(df["shovel_power_W"].to_numpy(), t) == pytest.approx(end["E_shovel_J"], rel=0.01)


def peaked_vehicle() -> Vehicle:
    """The 35 t loader on a ground with a peaked traction curve (Burckhardt 1993, wet cobblestone:
    c1 0.4004, c2 33.708, c3 0.1204; mu peak 0.34 at 14 % slip) and rear motors as strong as
    the front ones, so that neither a motor nor the driver's demand saturates before the front
    tyres reach their traction limit."""
    ground = Ground(
        description="peaked traction curve", source="Burckhardt (1993), wet cobblestone",
        traction=TractionCurve(model="burckhardt", c1=0.4004, c2=33.708, c3=0.1204),
        rolling_resistance=0.0275,
    )
    data = VEHICLE.with_motors(VEHICLE.front_motor, VEHICLE.front_motor).model_dump()
    data["custom_grounds"] = {"peaked": ground.model_dump()}
    data["ground"] = "peaked"
    return Vehicle.model_validate(data)


@pytest.mark.parametrize("strategy, front_share, slipping", [("equal", 0.5, "rear"), ("fixed", 0.8, "front")])
def test_slip_starts_at_the_traction_limit(strategy, front_share, slipping) -> None:
    """A pile force rising at a constant rate: each axle pushes its share of the total (equal
    split: half; fixed split: ``front_share`` at the front); slip runs away on the axle that
    first reaches mu_peak times its load - under equal split the rear, lighter on this machine
    (45 % of the static load), under an 80 % front split the front. By hand: the total = pile
    force + rolling resistance + m a, with the deceleration a = -tau rate / m that the driver's
    speed controller (gain m / tau) settles to under a force ramp, and the axle loads of the
    statics (vehicle.axle_loads) with that deceleration's load transfer."""
    from wheelloader.drivetrain.dynamics import _SPEED_TAU
    from wheelloader.drivetrain.strategies import Strategy

    vehicle = peaked_vehicle()
    s_peak, mu_peak = vehicle.ground_model().traction.peak()
    fv = vehicle.shovel_vertical_fraction
    f_rr = vehicle.ground_model().rolling_resistance
    rate = 50e3  # N/s
    m = vehicle.empty_mass
    acc = -_SPEED_TAU * rate / m

    def margins(force: float) -> tuple[float, float]:
        loads = axle_loads(vehicle, acceleration=acc, shovel_horizontal=force, shovel_vertical=fv * force)
        total = force + f_rr * (m * 9.81 + fv * force) + m * acc
        return mu_peak * loads.front - front_share * total, mu_peak * loads.rear - (1 - front_share) * total

    onsets = [brentq(lambda f, k=k: margins(f)[k], 1e3, 5e6) for k in (0, 1)]
    axle = int(np.argmin(onsets))  # 0 front, 1 rear
    assert ("front", "rear")[axle] == slipping
    pile = ForceLawPile(lambda x, t: rate * t, fv)
    spec = PassSpec(insertion_depth=100.0)
    split = Strategy(strategy, front_share=front_share)
    r = cosimulate(MACHINE, vehicle, pile, strategy=split, interval=0.01, pass_spec=spec,
                   approach_speed=vehicle.first_gear_speed, max_insertion_time=1.2 * min(onsets) / rate)
    df, c = r.vehicle, r.coupling
    slips = [df[cols].max(axis=1).to_numpy() for cols in (["slip_fl", "slip_fr"], ["slip_rl", "slip_rr"])]
    i = int(np.argmax(slips[axle] > s_peak))
    assert slips[axle][i] > s_peak and slips[1 - axle][i] < s_peak  # the predicted axle slips first
    onset = float(np.interp(df["time_s"].iloc[i], c["time_s"], c["shovel_force_N"]))
    assert onset == pytest.approx(onsets[axle], rel=0.02)


def test_halving_the_interval_changes_little_on_a_law() -> None:
    runs = [
        cosimulate(MACHINE, VEHICLE, ForceLawPile(square_law, 0.2), strategy="load", interval=h).summary
        for h in (0.02, 0.01)
    ]
    for key in ("peak_shovel_force_N", "insertion_slip_energy_J"):
        assert runs[1][key] == pytest.approx(runs[0][key], rel=0.02), key


def test_bad_input_is_refused() -> None:
    with pytest.raises(InputError, match="--interval"):
        check_interval(0.06)
    with pytest.raises(InputError, match="DEM time step"):
        check_interval(1e-5, dt=1e-4)
    with pytest.raises(InputError, match="drivetrain"):
        vehicle_for(load_class("5t"))
    with pytest.raises(InputError, match="strategy"):
        cosimulate(MACHINE, VEHICLE, ForceLawPile(square_law), strategy="fastest")


runner = CliRunner()


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--class", "5t"], "drivetrain"),
        (["--interval", "0.1"], "--interval"),
        (["--interval", "0"], "--interval"),
        (["--strategy", "fastest"], "--strategy"),
        (["--scale", "0.5"], "--scale"),
    ],
)
def test_cli_bad_input_exits_2(args, needle, tmp_path) -> None:
    r = runner.invoke(
        app, ["shovel", "cosim", "--material", "examples/materials/ore.yaml", *args, "--out", str(tmp_path)]
    )
    assert r.exit_code == 2, r.output
    assert needle in r.output
    assert "Traceback" not in r.output
