"""Driving scenarios: phases of speed references, payload, pump power and shovel force.

A :class:`Scenario` is a list of :class:`Phase` objects run one after another. The
driver is modelled as a speed reference that the VCU's speed controller follows
(full throttle in first gear = the first-gear pick-up ramp to the first-gear
speed; when the pile resists, the speed error drives the torque demand up to the
motor envelope, as a full pedal does).

Builders: :func:`accelerate` (the paper's field test: full throttle 10-42 s, electric
braking to standstill by 58 s), :func:`shovel` (drive into the pile against a
:class:`ShovelForce`), :func:`v_cycle` (S1 shovel, S2 loaded reverse and travel with
boom raising, S3 dump, S4 empty return).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np

from ..errors import InputError
from ..tables import Column, read_csv
from ..validation import check_range
from .vehicle import Vehicle

__all__ = ["ShovelForce", "Phase", "Scenario", "accelerate", "shovel", "v_cycle", "EMPIRICAL_K",
           "EMPIRICAL_k", "JERK_TIME"]

EMPIRICAL_K = 4.7318
"""K of Eq. (1) from the 5 t calibration example of section 3 of "Research on Shovel-Force
Prediction and Power-Matching Optimization of a Large-Tonnage Electric Wheel Loader" (Applied
Sciences, 2024)."""
EMPIRICAL_k = 1.013
"""Bucket-depth coefficient k of Eq. (2) from the same example."""


@dataclass(frozen=True)
class ShovelForce:
    """Horizontal insertion resistance [N] against insertion distance [m] or time [s].

    ``kind`` is ``"distance"`` (force vs insertion depth into the pile) or ``"time"``
    (force vs time since the bucket reached the pile face). Linear interpolation; the
    last value is held. For ``distance`` the insertion ends at the last tabulated depth.
    """

    kind: Literal["distance", "time"]
    axis: np.ndarray
    force: np.ndarray
    label: str = ""

    def __post_init__(self) -> None:
        if self.kind not in ("distance", "time"):
            raise InputError(field="shovel force kind", value=self.kind, allowed="'distance' or 'time'")
        a, f = np.asarray(self.axis, float), np.asarray(self.force, float)
        if a.ndim != 1 or a.size < 2 or a.size != f.size:
            raise InputError("shovel force history needs at least 2 (axis, force) points of equal length")
        if np.any(np.diff(a) <= 0):
            raise InputError(field=f"shovel force {self.kind}", value=float(a[np.argmin(np.diff(a)) + 1]),
                             allowed="must be strictly increasing")
        if np.any(f < 0) or not np.all(np.isfinite(f)):
            raise InputError(field="shovel force", value=float(f[np.argmin(f)]),
                             allowed="must be finite, >= 0 N")

    @property
    def peak(self) -> float:
        """Largest force [N]."""
        return float(np.max(self.force))

    @property
    def target_insertion(self) -> float | None:
        """Insertion depth [m] at which the driver stops pushing (distance histories only)."""
        return float(self.axis[-1]) if self.kind == "distance" else None

    @property
    def duration(self) -> float | None:
        """Length [s] of a time history."""
        return float(self.axis[-1]) if self.kind == "time" else None

    def __call__(self, insertion: float, time: float) -> float:
        """Force [N] at insertion depth [m] (``distance``) or time since contact [s] (``time``)."""
        if insertion <= 0.0:
            return 0.0
        q = insertion if self.kind == "distance" else time
        return float(np.interp(q, self.axis, self.force))

    def scaled_to_peak(self, peak: float) -> ShovelForce:
        """The same shape with its maximum set to ``peak`` [N]."""
        check_range("shovel_force_N", peak, gt=0, unit="N")
        return replace(self, force=self.force * (peak / self.peak),
                       label=f"{self.label} scaled to {peak:.0f} N")

    @classmethod
    def from_csv(cls, path: str | Path) -> ShovelForce:
        """Read ``distance_m,force_N`` or ``time_s,force_N`` (first axis column found)."""
        path = Path(path)
        try:
            header = next(ln for ln in path.read_text(encoding="utf-8").splitlines()
                          if ln.strip() and not ln.lstrip().startswith("#"))
        except FileNotFoundError:
            raise InputError(f"{path}: file not found") from None
        except StopIteration:
            raise InputError(f"{path}: file is empty (expected a header row and data rows)") from None
        except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
            raise InputError(f"{path}: cannot read ({exc.__class__.__name__})") from None
        names = [h.strip() for h in header.split(",")]
        axes = [n for n in ("distance_m", "time_s") if n in names]
        if len(axes) != 1:
            raise InputError(f"{path}: needs exactly one of the columns 'distance_m' or 'time_s' "
                             f"(columns present: {', '.join(names)})")
        axis_name = axes[0]
        table = read_csv(path, [Column(axis_name, axis_name.split("_")[1], ge=0),
                                Column("force_N", "N", ge=0, lt=1e9)], increasing=axis_name, min_rows=2)
        kind = "distance" if axis_name == "distance_m" else "time"
        return cls(kind=kind, axis=np.asarray(table[axis_name]), force=np.asarray(table["force_N"]),
                   label=str(path))

    @classmethod
    def from_shovel_result(cls, path: str | Path) -> ShovelForce:
        """The force against insertion depth of a DEM shoveling pass: ``path`` is the pass's
        ``timeseries.csv`` (``wheelloader shovel simulate`` or ``shovel cosim``) or a folder
        holding it. The insertion phase up to the deepest point, the depth made strictly
        increasing (its running maximum, repeated depths dropped), the smoothed shovel force."""
        path = Path(path)
        for candidate in (path, path / "timeseries.csv", path / "shovel" / "timeseries.csv"):
            if candidate.is_file():
                path = candidate
                break
        else:
            raise InputError(field="--shovel-result", value=str(path),
                             allowed="a shoveling pass's timeseries.csv or the folder that holds it")
        table = read_csv(path, [Column("time_s", "s"), Column("insertion_depth_m", "m", ge=0),
                                Column("shovel_force_N", "N", lt=1e9)], increasing="time_s", min_rows=2)
        depth = np.asarray(table["insertion_depth_m"])
        force = np.asarray(table["shovel_force_N"])
        end = int(np.argmax(depth)) + 1
        depth, force = np.maximum.accumulate(depth[:end]), np.maximum(force[:end], 0.0)
        keep = np.concatenate([[True], np.diff(depth) > 1e-6])
        if np.count_nonzero(keep) < 2:
            raise InputError(field="insertion_depth_m", value=float(depth.max()), source=str(path),
                             allowed="a pass whose bucket goes into the pile (insertion depth > 0)")
        return cls(kind="distance", axis=depth[keep], force=force[keep], label=f"DEM pass {path}")

    @classmethod
    def empirical(cls, vehicle: Vehicle, K: float = EMPIRICAL_K, k: float = EMPIRICAL_k,
                  points: int = 60) -> ShovelForce:
        """Force along the insertion from the paper's Eq. (1)-(2), F(L) = 9.8 K L^1.25 B kN,
        up to L = k L1 for the vehicle's bucket (width B, depth L1)."""
        from ..empirical import EmpiricalModel

        model = EmpiricalModel(k=k, K=K)
        depth = model.insertion_depth(vehicle.bucket_depth)
        x = np.linspace(0.0, depth, points)
        f = model.force_along_insertion(vehicle.bucket_width, x)
        return cls(kind="distance", axis=x, force=np.asarray(f, float),
                   label=f"empirical Eq. (1), K={K:g}, k={k:g}, B={vehicle.bucket_width:g} m")


JERK_TIME = 0.5
"""s, time over which the VCU ramps the acceleration reference in and out (jerk limit)."""


def _s_curve(tau: float, dv: float, accel: float) -> tuple[float, float]:
    """Speed change [m/s] and acceleration [m/s^2] at ``tau`` [s] of a jerk-limited ramp that
    changes the speed by ``dv`` at ``accel``, the acceleration rising and falling linearly over
    JERK_TIME (continuous acceleration: no step in the torque demand)."""
    if dv == 0.0 or tau <= 0.0:
        return 0.0, 0.0
    sgn, dv = math.copysign(1.0, dv), abs(dv)
    tj = min(JERK_TIME, dv / accel)
    total = dv / accel + tj
    if tau >= total:
        return sgn * dv, 0.0
    if tau < tj:
        return sgn * accel * tau * tau / (2.0 * tj), sgn * accel * tau / tj
    if tau <= total - tj:
        return sgn * (accel * tj / 2.0 + accel * (tau - tj)), sgn * accel
    rest = total - tau
    return sgn * (dv - accel * rest * rest / (2.0 * tj)), sgn * accel * rest / tj


@dataclass(frozen=True)
class Phase:
    """One part of a scenario.

    ``reference``: ``hold`` (v_ref = 0), ``ramp`` (from the speed at the phase start to
    ``target_speed`` [m/s, signed] at ``acceleration`` [m/s^2]), ``stop`` (linear ramp to
    standstill in ``stop_time`` [s]), ``travel`` (move ``distance`` [m, signed] at up to
    ``cruise_speed`` [m/s] with ``acceleration`` and a braking curve sqrt(2 a d_left)).
    ``payload`` [kg] is carried (weight and inertia); ``fill_payload`` [kg] is scooped
    during a shovel phase, its weight growing with the insertion (not its inertia: the
    insertion resistance already contains the momentum given to the material).
    ``pump_power`` [W] is drawn from the DC bus by the working-device pump.
    """

    name: str
    duration: float
    reference: Literal["hold", "ramp", "stop", "travel"] = "hold"
    target_speed: float = 0.0
    acceleration: float = 1.0
    stop_time: float = 1.0
    distance: float = 0.0
    cruise_speed: float = 1.0
    payload: float = 0.0
    fill_payload: float = 0.0
    pump_power: float = 0.0
    shovel: ShovelForce | None = None

    def __post_init__(self) -> None:
        check_range(f"{self.name}.duration", self.duration, gt=0, unit="s")
        for name in ("payload", "fill_payload", "pump_power"):
            check_range(f"{self.name}.{name}", getattr(self, name), ge=0)
        if self.acceleration <= 0 or self.stop_time <= 0 or self.cruise_speed <= 0:
            raise InputError(field=f"{self.name}.acceleration/stop_time/cruise_speed",
                             value=(self.acceleration, self.stop_time, self.cruise_speed),
                             allowed="must be > 0")

    def speed_reference(self, tau: float, travelled: float, v_start: float) -> tuple[float, float]:
        """(v_ref [m/s], a_ref [m/s^2]) at time ``tau`` [s] into the phase, ``travelled`` [m] since
        its start, ``v_start`` [m/s] the speed when it began."""
        if self.reference == "hold":
            return 0.0, 0.0
        if self.reference == "ramp":
            dv, a = _s_curve(tau, self.target_speed - v_start, self.acceleration)
            return v_start + dv, a
        if self.reference == "stop":
            jerk_time = min(JERK_TIME, 0.5 * self.stop_time)
            a_mean = abs(v_start) / (self.stop_time - jerk_time) if v_start != 0 else 1.0
            dv, a = _s_curve(tau, -v_start, a_mean)
            return v_start + dv, a
        # travel: jerk-limited trapezoid (ramp up, cruise, ramp down) that covers ``distance`` from
        # standstill; planned in time (the speed controller tracks it), smooth acceleration reference
        sgn = math.copysign(1.0, self.distance) if self.distance != 0 else 1.0
        v_top, ramp, cruise = self.travel_plan()
        up_dv, up_a = _s_curve(tau, v_top, self.acceleration)
        dn_dv, dn_a = _s_curve(tau - ramp - cruise, v_top, self.acceleration)
        return sgn * (up_dv - dn_dv), sgn * (up_a - dn_a)

    def travel_plan(self) -> tuple[float, float, float]:
        """(top speed [m/s], ramp time [s], cruise time [s]) of a ``travel`` phase. A jerk-limited
        ramp from 0 to V lasts T = V/a + t_j and covers V T / 2 (it is point-symmetric)."""
        d, a = abs(self.distance), self.acceleration
        v_top = self.cruise_speed
        tj = min(JERK_TIME, v_top / a)
        if v_top * (v_top / a + tj) > d:          # too short to reach the cruise speed
            tj = JERK_TIME
            v_top = 0.5 * a * (-tj + math.sqrt(tj * tj + 4.0 * d / a))
            tj = min(JERK_TIME, v_top / a)
        ramp = v_top / a + tj
        cruise = max(d - v_top * ramp, 0.0) / v_top if v_top > 0 else 0.0
        return v_top, ramp, cruise


@dataclass(frozen=True)
class Scenario:
    """A named sequence of phases on one ground and grade [rad], starting at ``initial_speed`` [m/s]."""

    name: str
    phases: tuple[Phase, ...]
    ground: str | None = None
    grade: float = 0.0
    initial_speed: float = 0.0
    meta: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        if not self.phases:
            raise InputError("a scenario needs at least one phase")
        check_range("grade", self.grade, gt=-0.6, lt=0.6, unit="rad")


def accelerate(vehicle: Vehicle, load: Literal["none", "full"] = "none", ground: str | None = None,
               grade: float = 0.0) -> Scenario:
    """First-gear straight-line acceleration as the paper's field test: standstill to 10 s,
    full throttle (first-gear ramp) 10-42 s, electric braking to standstill by 58 s
    (reference reaches zero at 56 s). ``load``: ``none`` or ``full`` (rated payload)."""
    if load not in ("none", "full"):
        raise InputError(field="load", value=load, allowed="'none' or 'full'")
    payload = vehicle.rated_payload if load == "full" else 0.0
    phases = (
        Phase("standstill", 10.0, "hold", payload=payload),
        Phase("full throttle", 32.0, "ramp", target_speed=vehicle.first_gear_speed,
              acceleration=vehicle.first_gear_acceleration, payload=payload),
        Phase("electric braking", 16.0, "stop", stop_time=14.0, payload=payload),
    )
    return Scenario(f"accelerate ({load} load)", phases, ground=ground, grade=grade,
                    meta={"load": load, "payload": payload})


def shovel(vehicle: Vehicle, force: ShovelForce | None = None, fill: bool = True,
           approach_speed: float = 1.0, max_time: float = 20.0, ground: str | None = None) -> Scenario:
    """Drive into the pile at full throttle (first gear) from the face at ``approach_speed`` [m/s]
    against ``force`` (default: the empirical Eq. (1) for the vehicle's bucket). With ``fill``
    the bucket fills to the rated payload as the insertion proceeds (the full-load case)."""
    force = ShovelForce.empirical(vehicle) if force is None else force
    if approach_speed < 0 or approach_speed > vehicle.first_gear_speed * 1.5:
        raise InputError(field="approach_speed", value=approach_speed,
                         allowed=f"must be in [0, {1.5 * vehicle.first_gear_speed:.3g}] m/s")
    duration = force.duration if force.kind == "time" else max_time
    phase = Phase("S1 insertion", float(duration), "ramp", target_speed=vehicle.first_gear_speed,
                  acceleration=vehicle.first_gear_acceleration,
                  fill_payload=vehicle.rated_payload if fill else 0.0, shovel=force)
    return Scenario("shovel", (phase,), ground=ground, initial_speed=approach_speed,
                    meta={"force": force.label, "peak_force": force.peak, "fill": fill})


def v_cycle(vehicle: Vehicle, force: ShovelForce | None = None, travel_distance: float = 10.0,
            travel_speed: float = 2.5, lift_height: float = 5.0, ground: str | None = None) -> Scenario:
    """V-type work cycle: S1 insertion + crowd/lift, S2 loaded reverse and forward travel to the
    truck while the boom rises, S3 dump, S4 empty reverse and return to the pile.

    ``travel_distance`` [m] each leg, ``travel_speed`` [m/s], ``lift_height`` [m] of the boom
    between carry and dump (10 % during the crowd, the rest during S2)."""
    if travel_distance <= 0 or travel_speed <= 0 or lift_height < 0:
        raise InputError(field="travel_distance/travel_speed/lift_height",
                         value=(travel_distance, travel_speed, lift_height),
                         allowed="must be > 0 (lift >= 0)")
    force = ShovelForce.empirical(vehicle) if force is None else force
    m = vehicle.rated_payload
    a = vehicle.first_gear_acceleration
    probe = Phase("probe", 1.0, "travel", distance=travel_distance, cruise_speed=travel_speed, acceleration=a)
    v_top, ramp, cruise = probe.travel_plan()
    leg = 2 * ramp + cruise + 1.5        # the plan plus time to settle at standstill
    crowd = 3.0
    p_crowd = vehicle.pump.lift_power(m, 0.1 * lift_height, crowd)
    p_raise = vehicle.pump.lift_power(m, 0.9 * lift_height, 2 * leg)
    p_idle = 0.05 * vehicle.pump.rated_power
    duration = force.duration if force.kind == "time" else 20.0
    phases = (
        Phase("S1 insertion", float(duration), "ramp", target_speed=vehicle.first_gear_speed,
              acceleration=a, fill_payload=m, shovel=force, pump_power=p_idle),
        Phase("S1 crowd and lift", crowd, "hold", payload=m, pump_power=p_crowd),
        Phase("S2 loaded reverse", leg, "travel", distance=-travel_distance, cruise_speed=travel_speed,
              acceleration=a, payload=m, pump_power=p_raise),
        Phase("S2 loaded travel", leg, "travel", distance=travel_distance, cruise_speed=travel_speed,
              acceleration=a, payload=m, pump_power=p_raise),
        Phase("S3 dump", 3.0, "hold", payload=m, pump_power=p_idle),
        Phase("S4 empty reverse", leg, "travel", distance=-travel_distance, cruise_speed=travel_speed,
              acceleration=a, pump_power=p_idle),
        Phase("S4 empty return", leg, "travel", distance=travel_distance, cruise_speed=travel_speed,
              acceleration=a, pump_power=p_idle),
    )
    return Scenario("V-cycle", phases, ground=ground, initial_speed=1.0,
                    meta={"payload": m, "force": force.label, "lift_height": lift_height})
