"""Two-way co-simulation: the loader's traction drives the bucket into the pile, the pile pushes back.

The vehicle (:class:`wheelloader.drivetrain.coupling.VehicleStepper`: longitudinal dynamics,
wheel slip, the torque-split strategy, the DC bus) and a pile model - the DEM pile
(:class:`DEMPile`) or a known force law (:class:`ForceLawPile`, for the checks) - advance in
turns over a coupling interval ``h``:

1. the bucket's travel over [t, t + h] is predicted from the vehicle's position, speed and
   acceleration at t (second order; five knots), its tilt and lift strokes follow the
   crowd/lift command, through the class's Z-bar linkage;
2. the pile model advances over [t, t + h] with the bucket on that path; its full-width
   reaction (horizontal force opposing travel, downward force on the bucket) averaged over the
   interval is held (zero-order hold, as EDEM's couplings to RecurDyn and Adams pass forces);
3. the vehicle advances from t to t + h against that reaction (the downward force shifts the
   axle loads).

The force is the one the pile gave over the same interval (no lag); what is explicit is the
bucket's path, whose error against the vehicle's (third order in h: well under a micrometre at
10 ms) is closed in the next interval, so bucket and vehicle never drift apart.

Default ``h`` = 10 ms (:data:`COUPLING_INTERVAL`): the bucket moves 6-19 mm at
0.6-1.9 m/s (a fifth of a coarse particle), the force rises over ~1 s and is averaged over
0.1 s, and the tyre's slip dynamics (wheel inertia over the traction curve's slope, tens of
ms) are integrated inside the vehicle step, so the explicit path and the held force are a small
share of every time scale. Halving h changes the slip energy and the payload by well under
2 %; the DEM's peak force moves by the 1.5-2.5 % of its own run-to-run scatter.

The bucket is driven on its path whatever it meets (the DEM's bucket is kinematic), but the
machine can press it down only up to its tipping load: a downward reaction larger than the
one that leaves the rear axle 10 % of its empty load is cut there before it reaches the
vehicle, and the time it was cut is reported (``tipping_time_s``; a real machine would tip
forward or its cylinders would reach their relief pressure).

The command (the standard S1 pass, :func:`~wheelloader.shovel.path.standard_pass`): full
throttle in first gear into the pile (the drivetrain's shovel scenario) until the cutting edge
reaches the insertion depth L = k L1 - or the machine stalls (speed under 0.02 m/s for 1 s) or
the insertion time runs out - then the vehicle holds (brakes to standstill) while the bucket
crowds and the boom lifts at the cylinders' rated speeds. The pump motor's power is the
cylinders' hydraulic power (circuit force times stroke rate, where positive) over the
hydraulic and motor efficiencies of the vehicle's pump.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from ..errors import InputError
from ..results import Result
from ..validation import check_range
from .measure import to_world_xz
from .path import PassSpec, Trajectory, bucket_path, standard_pass

__all__ = [
    "coupled_pass",
    "run_strategies",
    "write_comparison",
    "plot_strategies",
    "COUPLING_INTERVAL",
    "MAX_COUPLING_INTERVAL",
    "STALL_SPEED",
    "check_interval",
    "vehicle_for",
    "S1Command",
    "ForceLawPile",
    "DEMPile",
    "CosimResult",
    "cosimulate",
]

#: default coupling interval [s] (see the module doc)
COUPLING_INTERVAL = 0.01
#: largest coupling interval [s]: the force's rise and the tyres' slip dynamics need finer exchange
MAX_COUPLING_INTERVAL = 0.05
#: below this speed [m/s] for :data:`STALL_TIME` the machine is held by the pile: the crowd starts
STALL_SPEED = 0.02
STALL_TIME = 1.0
#: knots of the bucket path per interval (the predicted travel sampled at them)
_KNOTS = 5


def check_interval(interval: float, dt: float | None = None) -> float:
    """The coupling interval [s] if it lies in [``dt`` (the DEM step [s]), 50 ms]; InputError otherwise."""
    lo = dt if dt is not None else 0.0
    if not (math.isfinite(interval) and lo <= interval <= MAX_COUPLING_INTERVAL and interval > 0):
        where = f"the DEM time step {dt:.4g} s" if dt is not None else "0"
        raise InputError(
            field="--interval",
            value=interval,
            allowed=f"from {where} to {MAX_COUPLING_INTERVAL:g} s (the force and the tyre slip change "
            "within tens of milliseconds)",
        )
    return float(interval)


def vehicle_for(machine: Any) -> Any:
    """The drivetrain of loader class ``machine`` (a :class:`~wheelloader.bucket.Machine`): the
    bundled vehicle defined on that class (its masses and geometry are the class's,
    :func:`~wheelloader.drivetrain.vehicle.machine_figures`). InputError for a class without a
    drivetrain, or a machine whose figures differ from the ones the drivetrain was defined on."""
    from ..drivetrain.vehicle import _BUNDLED, load_vehicle, machine_figures

    if machine.name not in _BUNDLED:
        raise InputError(
            field="--class",
            value=machine.name,
            allowed=f"a class with a drivetrain definition: {', '.join(sorted(_BUNDLED))}",
        )
    vehicle = load_vehicle(machine.name)
    if vehicle.machine != machine.name:
        raise InputError(field="machine", value=vehicle.machine, source=f"drivetrain of {machine.name}",
                         allowed=f"the loader class {machine.name}")
    for path, (value, _) in machine_figures(machine).items():
        have = vehicle
        for part in path.split("."):
            have = getattr(have, part)
        if not math.isclose(have, value, rel_tol=1e-9, abs_tol=1e-12):
            raise InputError(field=path, value=value, source=f"machine {machine.name}",
                             allowed=f"the drivetrain of {machine.name} is defined on the catalog class "
                                     f"({vehicle.machine}: {have:.6g}); use that machine")
    return vehicle


class S1Command:
    """The operator's crowd/lift command of the standard S1 pass: the dig strokes while the
    bucket goes in, then the pass's crowd and lift profiles (:func:`standard_pass`) from the
    moment the insertion ends. ``duration`` [s] of the crowd and hold."""

    def __init__(self, machine: Any, spec: PassSpec) -> None:
        self.nominal = standard_pass(machine, spec)
        self.insertion_depth = float(spec.depth(machine))
        self.drive_time = spec.drive_time(machine)
        self.duration = float(self.nominal.time[-1] - self.drive_time)

    def strokes(self, t: np.ndarray, crowd_start: float | None) -> tuple[np.ndarray, np.ndarray]:
        """Lift and tilt strokes [m] at pass times ``t`` [s]; the crowd began at ``crowd_start``."""
        t = np.asarray(t, float)
        tau = np.zeros_like(t) if crowd_start is None else np.maximum(t - crowd_start, 0.0)
        q = self.drive_time + tau
        nom = self.nominal
        return np.interp(q, nom.time, nom.lift_stroke), np.interp(q, nom.time, nom.tilt_stroke)


class ForceLawPile:
    """A pile given as a force law: ``law(insertion [m], time [s]) -> horizontal force [N]``,
    with ``downward_fraction`` of it pressing the bucket down; the insertion is the travel
    beyond ``gap`` [m]. The interval's reaction is the trapezoidal mean over its knots."""

    def __init__(
        self, law: Callable[[float, float], float], downward_fraction: float = 0.2, gap: float = 0.0
    ) -> None:
        self.law = law
        self.downward_fraction = float(downward_fraction)
        self.gap = float(gap)
        self.insertion = 0.0
        self.dt = None

    def advance(
        self, t: np.ndarray, travel: np.ndarray, lift: np.ndarray, tilt: np.ndarray
    ) -> tuple[float, float]:
        """The interval's mean horizontal and downward force [N] at pass times ``t`` [s]."""
        ins = np.maximum(np.asarray(travel) - self.gap, 0.0)
        f = np.array([self.law(float(x), float(tt)) for x, tt in zip(ins, t, strict=True)])
        self.insertion = float(ins[-1])
        mean = float(np.trapezoid(f, t) / (t[-1] - t[0]))
        return mean, self.downward_fraction * mean

    def finish(self, trajectory: Trajectory, window: float = 0.1) -> None:
        """A force law leaves no shoveling pass to assemble."""
        return None


class _GrowingPath:
    """The bucket's pose so far on the pass clock (what the payload probe reads)."""

    def __init__(self, start: Any) -> None:
        self.time = np.zeros(1)
        self.position = np.array(start.position[:1])
        self.bucket_angle = np.array(start.bucket_angle[:1])

    def extend(self, t: np.ndarray, position: np.ndarray, angle: np.ndarray) -> None:
        keep = t > (self.time[-1] if self.time.size else -np.inf)
        self.time = np.concatenate([self.time, t[keep]])
        self.position = np.vstack([self.position, position[keep]])
        self.bucket_angle = np.concatenate([self.bucket_angle, angle[keep]])


class DEMPile:
    """The DEM pile as the co-simulation's pile model: the pile's particles, the ground and
    back wall, and the bucket mesh whose motion is set one interval at a time from the
    vehicle's travel and the strokes. ``nominal`` is the pass the domain, the time step and
    the case checks are sized for (:func:`~wheelloader.shovel.simulate.prepare_case`); the
    reaction of an interval is the mean of the bucket sensor over it, for the full width
    (slice forces times B / w plus the side plates' share)."""

    def __init__(
        self,
        machine: Any,
        pile: Any,
        nominal: Trajectory,
        pass_spec: PassSpec,
        *,
        threads: int | None = None,
        relax_time: float = 0.05,
        sensor_every: int = 10,
        probe_interval: float = 0.02,
        vtk_dir: Any = None,
        vtk_every: float = 0.1,
    ) -> None:
        from .simulate import SidePlates, _attach_reporters, _pass_simulation, prepare_case

        self.t_wall = time.perf_counter()
        self.machine, self.pile, self.pass_spec = machine, pile, pass_spec
        self.case = prepare_case(machine, pile, nominal, pass_spec, relax_time=relax_time)
        self.path = _GrowingPath(self.case.path)
        self.sim, self.wall = _pass_simulation(
            pile, self.case, threads=threads, failure_dir=vtk_dir, sensor_every=sensor_every,
            motion=self.case.shifted_path().motion(),
        )
        self.probe = _attach_reporters(
            self.sim, machine, self.case, probe_interval, vtk_dir, vtk_every, prefix="cosim", path=self.path
        )
        self.dt = self.case.dt
        self.factor = machine.bucket_width / pile.width if self.case.slice_mode else 1.0
        self.sides = SidePlates(machine, pile) if self.case.slice_mode else None
        self.insertion = 0.0
        self._knots: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self.steps0 = self.sim.step_count
        self.sim.run(relax_time, progress=False)
        self.wall.history.clear()

    def _poses(self, t: np.ndarray, travel: np.ndarray, lift: np.ndarray, tilt: np.ndarray):
        from ..bucket import bucket_motion

        p = self.case.path
        m = bucket_motion(self.machine, t, lift, tilt, travel, start_x=p.start_x)
        pos = m["position"].copy()
        pos[:, 2] += p.z_shift
        return pos, m["quaternion"], m["bucket_angle"]

    def advance(
        self, t: np.ndarray, travel: np.ndarray, lift: np.ndarray, tilt: np.ndarray
    ) -> tuple[float, float]:
        """Move the bucket through the knots (pass times ``t`` [s], vehicle travel and strokes
        [m]) and run the DEM over them; the full-width mean horizontal and downward force [N]."""
        from ..dem import PrescribedMotion

        pos, quat, angle = self._poses(t, travel, lift, tilt)
        self.path.extend(t, pos, angle)
        relax = self.case.relax_time
        if self._knots is None:  # before the first interval the bucket stood at its start pose
            tk, xk, qk = t, pos, quat
        else:  # the last knots of the interval before keep the spline's velocity continuous
            t0, x0, q0 = self._knots
            tk, xk, qk = np.concatenate([t0, t[1:]]), np.vstack([x0, pos[1:]]), np.vstack([q0, quat[1:]])
        self._knots = (t[-3:], pos[-3:], quat[-3:])
        self.wall.motion = PrescribedMotion(tk + relax, xk, qk)
        n0 = len(self.wall.history.time)
        steps = max(1, int(round((t[-1] - t[0]) / self.dt)))
        self.sim.step(steps)
        force = np.asarray(self.wall.history.force)[n0:]
        fx, fz = (float(force[:, k].mean()) * self.factor if len(force) else 0.0 for k in (0, 2))
        if self.sides is not None:
            sf, _ = self.sides.load(pos[:, 0], pos[:, 2], angle, float(t[1] - t[0]))
            fx += float(np.mean(sf[:, 0]))
            fz += float(np.mean(sf[:, 1]))
        tip = to_world_xz(np.atleast_2d(self.machine.bucket.cutting_edge), pos[-1, 0], pos[-1, 2], angle[-1])
        self.insertion = max(float(tip[0, 0]) - self.pile.toe_x, 0.0)
        return -fx, -fz

    def finish(self, trajectory: Trajectory, window: float = 0.1) -> Any:
        """The pass as a :class:`~wheelloader.shovel.simulate.ShovelResult` (the actual path)."""
        from .simulate import finish_pass

        path = bucket_path(self.machine, trajectory, toe_x=self.pile.toe_x, gap=self.pass_spec.gap,
                           edge_height=self.case.edge_height)
        case = dataclasses.replace(self.case, path=path)
        return finish_pass(self.machine, self.pile, case, trajectory, self.sim, self.wall, self.probe,
                           self.steps0, self.t_wall, window)


@dataclass(frozen=True)
class CosimResult(Result):
    """One coupled pass (SI units): ``vehicle`` the drivetrain time history (one row per
    interval; columns of :func:`wheelloader.drivetrain.dynamics.simulate`), ``coupling`` the
    exchanged quantities per interval (``time_s``, ``travel_m``, ``insertion_m``,
    ``shovel_force_N`` and ``downward_force_N`` the pile model's interval means, the downward
    force the vehicle could react, ``downward_force_applied_N`` (at most its tipping load),
    ``speed_m_s``),
    ``shovel`` the DEM pass (:class:`~wheelloader.shovel.simulate.ShovelResult`, None for a
    force law), ``pump`` the pump motor's power per DEM sample (``time_s``, ``hydraulic_W``,
    ``electrical_W``), ``summary`` the figures of :func:`coupled_summary`."""

    strategy: str
    interval_s: float
    vehicle: pd.DataFrame = field(repr=False)
    coupling: pd.DataFrame = field(repr=False)
    shovel: Any = field(repr=False)
    pump: pd.DataFrame | None = field(repr=False)
    summary: dict

    _dict_exclude = ("vehicle", "coupling", "shovel", "pump")


def cosimulate(
    machine: Any,
    vehicle: Any,
    pile_model: Any,
    *,
    strategy: Any = "load",
    pass_spec: PassSpec | None = None,
    interval: float = COUPLING_INTERVAL,
    approach_speed: float = 1.0,
    max_insertion_time: float | None = None,
    progress: bool = False,
    window: float = 0.1,
) -> CosimResult:
    """Drive ``vehicle`` with its bucket (class ``machine``) into ``pile_model`` (a
    :class:`DEMPile` or a :class:`ForceLawPile`) under ``strategy``, exchanging forces every
    ``interval`` [s] (rounded to whole DEM steps). ``approach_speed`` [m/s] at the face;
    ``max_insertion_time`` [s] (default three times the S1 drive at ``approach_speed``) ends
    the insertion if the depth is not reached. Returns a :class:`CosimResult`."""
    from ..drivetrain.coupling import VehicleStepper
    from ..drivetrain.scenarios import Phase

    spec = pass_spec or PassSpec()
    dt = getattr(pile_model, "dt", None)
    h = check_interval(interval, dt)
    if dt is not None:
        h = max(1, round(h / dt)) * dt
    command = S1Command(machine, spec)
    depth = command.insertion_depth
    t_max = max_insertion_time or 3.0 * (spec.gap + depth) / max(approach_speed, 0.1) + 2.0
    stepper = VehicleStepper(vehicle, strategy, initial_speed=approach_speed)
    insert = Phase("S1 insertion", 1e3, "ramp", target_speed=vehicle.first_gear_speed,
                   acceleration=vehicle.first_gear_acceleration)
    stepper.begin(insert, target_insertion=depth, insertion=True)
    rows: list[dict] = []
    knots: dict[str, list[np.ndarray]] = {"t": [], "travel": [], "lift": [], "tilt": []}
    t, crowd_start, slow_since = 0.0, None, None
    bar = _progress(progress, t_max + command.duration)
    t_wall = time.perf_counter()
    bucket_travel = 0.0  # where the pile model's bucket stands (the vehicle's travel, predicted)
    while True:
        tk = t + h * np.linspace(0.0, 1.0, _KNOTS)
        travel = _predicted_travel(stepper, bucket_travel, tk - t)
        lift, tilt = command.strokes(tk, crowd_start)
        f_h, f_down = pile_model.advance(tk, travel, lift, tilt)
        stepper.reaction.horizontal = max(f_h, 0.0)
        # the bucket is driven on its path whatever it meets; the machine can press it down only
        # up to its tipping load (the rear axle lifting), which is what reaches the vehicle
        f_applied = min(f_down, stepper.max_downward_force())
        stepper.reaction.downward = f_applied
        stepper.advance(h)
        t, bucket_travel = float(tk[-1]), float(travel[-1])
        for key, values in zip(knots, (tk, travel, lift, tilt), strict=True):
            knots[key].append(values if not knots[key] else values[1:])
        rows.append({"time_s": t, "travel_m": stepper.position, "bucket_travel_m": bucket_travel,
                     "insertion_m": pile_model.insertion, "shovel_force_N": f_h, "downward_force_N": f_down,
                     "downward_force_applied_N": f_applied,
                     "speed_m_s": stepper.speed, "phase": "insertion" if crowd_start is None else "crowd"})
        if bar is not None:
            bar[0].update(bar[1], completed=t, rate=f"{t / max(time.perf_counter() - t_wall, 1e-9):.3f}")
        if crowd_start is None:
            slow = stepper.speed < STALL_SPEED
            slow_since = (t if slow_since is None else slow_since) if slow else None
            stalled = slow_since is not None and t - slow_since >= STALL_TIME
            if pile_model.insertion >= depth or stalled or t >= t_max:
                crowd_start = t
                stepper.begin(Phase("crowd and lift", 1e3, "hold"))
        elif t - crowd_start >= command.duration:
            break
    if bar is not None:
        bar[0].stop()
    trajectory = Trajectory(*(np.concatenate(knots[k]) for k in knots), source="co-simulation")
    shovel = pile_model.finish(trajectory, window)
    veh = stepper.frame()
    coupling = pd.DataFrame(rows)
    pump = _pump_power(shovel, vehicle) if shovel is not None else None
    summary = coupled_summary(veh, coupling, shovel, pump, depth, crowd_start)
    summary["wall_time_s"] = time.perf_counter() - t_wall
    name = stepper.strategy.name
    return CosimResult(name, h, veh, coupling, shovel, pump, summary)


def _predicted_travel(stepper: Any, bucket_travel: float, tau: np.ndarray) -> np.ndarray:
    """The bucket's travel [m] over the next interval (``tau`` [s] from its start): the vehicle's
    position extrapolated from its speed and acceleration (second order), starting where the
    bucket stands and closing any gap to the vehicle by the interval's end."""
    x, v, a = stepper.position, stepper.speed, stepper.acceleration
    gap = bucket_travel - x
    return x + v * tau + 0.5 * a * tau * tau + gap * (1.0 - tau / tau[-1])


def _progress(enabled: bool, total: float):
    if not enabled:
        return None
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(
        TextColumn("co-simulation"), BarColumn(), TextColumn("{task.completed:.2f}/{task.total:.2f} s"),
        TextColumn("{task.fields[rate]} s/s"), TimeRemainingColumn(),
    )
    bar.start()
    return bar, bar.add_task("cosim", total=total, rate="-")


def _pump_power(shovel: Any, vehicle: Any) -> pd.DataFrame:
    """Hydraulic power of the lift and tilt circuits (force times stroke rate, where the
    cylinders do work) [W] and the pump motor's electrical power over its efficiencies [W]."""
    s = shovel.series
    t = np.asarray(s["time_s"])
    hyd = np.zeros_like(t)
    for cyl in ("lift", "tilt"):
        rate = np.gradient(np.asarray(s[f"{cyl}_stroke_m"]), t)
        hyd += np.maximum(np.asarray(s[f"{cyl}_force_N"]) * rate, 0.0)
    eta = vehicle.pump.hydraulic_efficiency * vehicle.pump.motor_efficiency
    return pd.DataFrame({"time_s": t, "hydraulic_W": hyd, "electrical_W": hyd / eta})


def coupled_summary(
    veh: pd.DataFrame, coupling: pd.DataFrame, shovel: Any, pump: pd.DataFrame | None, depth: float,
    crowd_start: float | None,
) -> dict[str, Any]:
    """The pass's figures (SI): the drivetrain's run summary (slip energy, peak motor powers
    per wheel, adhesion use), the speed drop, the insertion reached, the peak exchanged shovel
    force, the payload and fill at the end (DEM), the pump motor's peak and mean power, and
    the energy balance of the vehicle over the pass."""
    from ..drivetrain.summary import WHEELS

    rs = veh.attrs["summary"]
    ins = veh[veh["phase"] == "S1 insertion"]
    mech = {w: veh[f"motor_mech_power_{w}_W"] for w in WHEELS}
    out: dict[str, Any] = {
        "peak_shovel_force_N": float(coupling["shovel_force_N"].max()),
        "insertion_reached_m": float(coupling["insertion_m"].max()),
        "target_insertion_m": float(depth),
        "insertion_time_s": float(crowd_start) if crowd_start is not None else math.nan,
        "entry_speed_m_s": float(ins["speed_m_s"].iloc[0]),
        "min_insertion_speed_m_s": float(ins["speed_m_s"].min()),
        "slip_energy_J": float(rs.slip_energy_J),
        "insertion_slip_energy_J": float(ins["E_slip_J"].iloc[-1] - ins["E_slip_J"].iloc[0]),
        "max_slip_front": float(rs.max_slip_front),
        "max_slip_rear": float(rs.max_slip_rear),
        "peak_front_motor_power_W": float((mech["fl"] + mech["fr"]).max()),
        "peak_rear_motor_power_W": float((mech["rl"] + mech["rr"]).max()),
        "peak_total_motor_power_W": float(rs.peak_total_motor_power_W),
        "peak_motor_torque_Nm": {w: float(v) for w, v in rs.peak_motor_torque_Nm.items()},
        "max_adhesion_use_front": float(rs.max_adhesion_use_front),
        "max_adhesion_use_rear": float(rs.max_adhesion_use_rear),
        "stalled": bool(rs.stalled),
        "tipping_time_s": float(
            np.sum(coupling["downward_force_N"] > coupling["downward_force_applied_N"] + 1.0)
            * (coupling["time_s"].iloc[1] - coupling["time_s"].iloc[0] if len(coupling) > 1 else 0.0)
        ),
        "energy_balance_error": float(rs.energy_balance_error),
        "duration_s": float(veh["time_s"].iloc[-1]),
    }
    if shovel is not None:
        s = shovel.summary
        out.update(dem_peak_shovel_force_N=s.peak_shovel_force_N, payload_kg=s.payload_kg,
                   fill_factor=s.fill_factor, peak_lift_force_N=s.peak_lift_force_N,
                   peak_tilt_force_N=s.peak_tilt_force_N, dem_wall_time_s=s.wall_time_s,
                   particles=s.particles)
    if pump is not None:
        t = pump["time_s"].to_numpy()
        out["peak_pump_power_W"] = float(pump["electrical_W"].max())
        out["mean_pump_power_W"] = float(np.trapezoid(pump["electrical_W"], t) / max(t[-1] - t[0], 1e-12))
    return out


def strategy_rows(results: Sequence[CosimResult]) -> pd.DataFrame:
    """One row per strategy of the figures a comparison needs (kN, kW, kJ at this report edge)."""
    rows = []
    for r in results:
        s = r.summary
        rows.append({
            "strategy": r.strategy,
            "peak shovel force [kN]": s["peak_shovel_force_N"] / 1e3,
            "insertion [m]": s["insertion_reached_m"],
            "min speed [m/s]": s["min_insertion_speed_m_s"],
            "slip energy [kJ]": s["insertion_slip_energy_J"] / 1e3,
            "max slip front": s["max_slip_front"],
            "max slip rear": s["max_slip_rear"],
            "front motors peak [kW]": s["peak_front_motor_power_W"] / 1e3,
            "rear motors peak [kW]": s["peak_rear_motor_power_W"] / 1e3,
            "payload [t]": s.get("payload_kg", math.nan) / 1e3,
            "fill factor": s.get("fill_factor", math.nan),
        })
    return pd.DataFrame(rows)


def cosim_nominal_pass(
    machine: Any, vehicle: Any, pile: Any, spec: PassSpec | None = None
) -> tuple[PassSpec, Trajectory]:
    """The pass (and its trajectory) a coupled run's DEM case is sized and checked for: the S1
    pass at the vehicle's first-gear speed, the fastest the bucket can travel."""
    from .simulate import start_clearance

    spec = start_clearance(spec or PassSpec(), pile)
    fast = dataclasses.replace(spec, speed=max(spec.speed, vehicle.first_gear_speed))
    return spec, standard_pass(machine, fast)


def coupled_pass(
    machine: Any,
    vehicle: Any,
    pile: Any,
    *,
    strategy: Any = "load",
    interval: float = COUPLING_INTERVAL,
    approach_speed: float = 1.0,
    pass_spec: PassSpec | None = None,
    threads: int | None = None,
    progress: bool = False,
    vtk_dir: Any = None,
) -> CosimResult:
    """One coupled S1 pass of ``vehicle`` with class ``machine``'s bucket in the DEM ``pile``
    (:class:`~wheelloader.shovel.pile.Pile`; the pile is copied, never changed)."""
    spec, nominal = cosim_nominal_pass(machine, vehicle, pile, pass_spec)
    model = DEMPile(machine, pile, nominal, spec, threads=threads, vtk_dir=vtk_dir)
    return cosimulate(machine, vehicle, model, strategy=strategy, pass_spec=spec, interval=interval,
                      approach_speed=approach_speed, progress=progress)


#: front share of the fixed split [-]: the paper's full-load power split, 213 / (213 + 71) kW
FIXED_FRONT_SHARE = 0.75


def run_key(material: Any, machine: Any, vehicle: Any, pile_spec: Any, strategy: str, interval: float,
            approach_speed: float, front_share: float | None = None) -> str:
    """Hash [hex] of everything a coupled pass depends on (the material, the machine and its
    drivetrain, the pile, strategy, interval, approach speed and the engine and shovel code): a
    stored pass is reused only under the same key."""
    import hashlib
    import json

    from .pile import code_version

    data = {
        "material": material.model_dump(mode="json", exclude={"description"}),
        "machine": machine.config.model_dump(mode="json", exclude={"description", "provenance"}),
        "vehicle": vehicle.model_dump(mode="json", exclude={"name", "sources"}),
        "pile": pile_spec.model_dump(mode="json"), "strategy": strategy,
        "interval": float(interval), "approach_speed": float(approach_speed), "code": code_version(),
    }
    if front_share is not None:
        data["front_share"] = float(front_share)
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:24]


def run_strategies(
    machine: Any,
    material: Any,
    strategies: Sequence[str],
    out_dir: Any,
    *,
    scale: float = 5.0,
    pile_cache: Any = None,
    interval: float = COUPLING_INTERVAL,
    approach_speed: float = 1.0,
    threads: int | None = None,
    progress: bool = False,
    front_share: float = FIXED_FRONT_SHARE,
) -> dict[str, Any]:
    """The coupled pass of ``machine`` (a catalog :class:`~wheelloader.bucket.Machine`) in the
    default pile of ``material`` for each torque strategy (names of
    :data:`~wheelloader.drivetrain.strategies.STRATEGY_NAMES`), every pass on the same pile.
    ``front_share`` [-] of the ``fixed`` split (default :data:`FIXED_FRONT_SHARE`). Each finished
    pass is written under ``out_dir/<strategy>`` with its key and reused when the
    same command runs again (an interrupted comparison resumes). Writes the comparison table
    (CSV, Markdown), the plots and ``summary.json``; returns the summary (SI units)."""
    from pathlib import Path

    from ..drivetrain.strategies import STRATEGY_NAMES, Strategy
    from .pile import build_pile, default_pile_spec

    for name in strategies:
        if name not in STRATEGY_NAMES:
            raise InputError(field="--strategy", value=name, allowed=f"one of {', '.join(STRATEGY_NAMES)}")
    check_interval(interval)
    if not (math.isfinite(approach_speed) and 0.05 <= approach_speed <= 3.0):
        raise InputError(field="--approach-speed", value=approach_speed, allowed="0.05 to 3 m/s")
    check_range("--front-share", front_share, ge=0.0, le=1.0)
    vehicle = vehicle_for(machine)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    spec = default_pile_spec(machine, material, scale=scale)
    pile = None
    results = []
    for name in strategies:
        share = front_share if name == "fixed" else None
        key = run_key(material, machine, vehicle, spec, name, interval, approach_speed, share)
        stored = _load_pass(out / name, key)
        if stored is None:
            if pile is None:
                pile = build_pile(spec, material, cache_dir=pile_cache, threads=threads, progress=progress)
            strategy = Strategy(name, front_share=front_share) if share is not None else name
            r = coupled_pass(machine, vehicle, pile, strategy=strategy, interval=interval,
                             approach_speed=approach_speed, threads=threads, progress=progress)
            stored = _save_pass(out / name, key, r)
        results.append(stored)
    return write_comparison(machine.name, material.name, results, out)


def _save_pass(folder: Any, key: str, r: CosimResult) -> CosimResult:
    import json

    from ..results import to_jsonable
    from .output import write_outputs

    folder.mkdir(parents=True, exist_ok=True)
    r.vehicle.to_csv(folder / "vehicle.csv", index=False)
    r.coupling.to_csv(folder / "coupling.csv", index=False)
    if r.pump is not None:
        r.pump.to_csv(folder / "pump.csv", index=False)
    if r.shovel is not None:
        write_outputs(r.shovel, folder / "shovel")
    data = {"key": key, "strategy": r.strategy, "interval_s": r.interval_s, "summary": r.summary}
    (folder / "summary.json").write_text(json.dumps(to_jsonable(data), indent=2))
    return r


def _load_pass(folder: Any, key: str) -> CosimResult | None:
    """A pass stored under ``folder`` with the same ``key``, or None."""
    import json

    try:
        data = json.loads((folder / "summary.json").read_text())
        if data.get("key") != key:
            return None
        veh = pd.read_csv(folder / "vehicle.csv")
        coupling = pd.read_csv(folder / "coupling.csv")
        pump = pd.read_csv(folder / "pump.csv") if (folder / "pump.csv").exists() else None
    except (OSError, ValueError, KeyError):
        return None
    return CosimResult(
        data["strategy"], float(data["interval_s"]), veh, coupling, None, pump, data["summary"]
    )


def write_comparison(
    machine: str, material: str, results: Sequence[CosimResult], out: Any
) -> dict[str, Any]:
    """The strategy comparison under ``out``: ``comparison.csv`` / ``.md``, ``strategies.png``
    (speed, slip, motor torque and power, shovel force against time) and ``summary.json``."""
    import json

    from ..results import to_jsonable

    table = strategy_rows(results)
    table.to_csv(out / "comparison.csv", index=False)
    (out / "comparison.md").write_text(_markdown(table))
    files = {"comparison_csv": str(out / "comparison.csv"), "comparison_md": str(out / "comparison.md"),
             "plot": str(plot_strategies(results, out / "strategies.png", f"{machine}, {material}"))}
    base = next((r for r in results if r.strategy == "equal"), results[0])
    savings = {
        r.strategy: {
            "slip_energy_saved_J": base.summary["insertion_slip_energy_J"]
            - r.summary["insertion_slip_energy_J"],
            "fill_change": r.summary.get("fill_factor", math.nan) - base.summary.get("fill_factor", math.nan),
        }
        for r in results
    }
    summary = {"machine": machine, "material": material, "reference_strategy": base.strategy,
               "strategies": {r.strategy: r.summary for r in results}, "against_reference": savings,
               "interval_s": base.interval_s, "files": files}
    (out / "summary.json").write_text(json.dumps(to_jsonable(summary), indent=2))
    files["summary"] = str(out / "summary.json")
    return summary


def _markdown(table: pd.DataFrame) -> str:
    """A DataFrame as a Markdown table (numbers to 4 significant digits)."""

    def cell(v: Any) -> str:
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    lines = ["| " + " | ".join(table.columns) + " |", "|" + "---|" * len(table.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in table.itertuples(index=False)]
    return "\n".join(lines) + "\n"


def plot_strategies(results: Sequence[CosimResult], path: Any, title: str = "") -> Any:
    """Speed, front and rear slip, front and rear motor torque and power, and the shovel force
    against time, one colour per strategy; written to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    panels = [
        ("speed [m/s]", lambda v, c: [("", v["speed_m_s"])]),
        ("shovel force [kN]", lambda v, c: [("", c["shovel_force_N"] / 1e3)]),
        ("slip", lambda v, c: [("front", v[["slip_fl", "slip_fr"]].max(axis=1)),
                               ("rear", v[["slip_rl", "slip_rr"]].max(axis=1))]),
        ("motor torque [kN m]", lambda v, c: [("front", v["motor_torque_fl_Nm"] / 1e3),
                                              ("rear", v["motor_torque_rl_Nm"] / 1e3)]),
        ("motor power, axle [kW]", lambda v, c: [
            ("front", (v["motor_mech_power_fl_W"] + v["motor_mech_power_fr_W"]) / 1e3),
            ("rear", (v["motor_mech_power_rl_W"] + v["motor_mech_power_rr_W"]) / 1e3)]),
        ("slip energy [kJ]", lambda v, c: [("", v["E_slip_J"] / 1e3)]),
    ]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (label, get) in zip(axes.flat, panels, strict=True):
        for i, r in enumerate(results):
            t_v, t_c = r.vehicle["time_s"], r.coupling["time_s"]
            for part, y in get(r.vehicle, r.coupling):
                x = t_c if label.startswith("shovel") else t_v
                ax.plot(x, y, color=colours[i % len(colours)], ls="--" if part == "rear" else "-",
                        label=f"{r.strategy} {part}".strip())
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=8)
    axes[1, 0].legend(fontsize=7, ncol=2)
    fig.suptitle(f"co-simulation: {title} (dashed: rear axle)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
