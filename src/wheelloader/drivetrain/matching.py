"""Power matching of the four wheel motors (the paper's section 6 and Table 3).

Decision variables: front and rear motor peak torque T_f, T_r [N m] and rated power
P_f, P_r [W], the reduction ratio i (if free) and the front-axle share phi of the
tractive effort at the peak shovel force. Requirements, all from quasi-static
force balances on :func:`~.vehicle.axle_loads` (no paper number enters):

(a) shovel: at the peak shovel force with a full bucket, the tractive effort
    F = F_shovel + rolling resistance is split phi / (1 - phi); neither axle may need
    more than mu(s_allow) N_axle (traction limit at the allowed slip), and the motors
    must deliver it up to the insertion speed v_ins (P >= F_axle v_ins / (2 eta)).
(b) top speed (i <= omega_max r / v_top), gradeability (loaded, at low speed, load-
    proportional split), first-gear acceleration (no load and full load: F = m (a1 + f g)
    at the first-gear speed, load-proportional split at that acceleration) within
    the motor envelopes and the genset power.
(c) minimise installed power 2 P_f + 2 P_r plus ``slip_weight`` times the slip power at
    the shovel peak (and a tiny torque term that picks the largest admissible ratio).

Solved with ``scipy.optimize.minimize`` (SLSQP). :func:`pareto_front` sweeps
``slip_weight`` for the installed-power / slip-loss trade-off. :func:`match_power`
then simulates the matched machine (accelerate no/full load, shovel) and returns
the Table-3-form peak powers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize

from ..errors import InputError, SimulationError
from ..results import Result
from ..validation import check_range
from .dynamics import simulate
from .scenarios import ShovelForce, accelerate, shovel
from .strategies import Strategy
from .summary import RunSummary
from .vehicle import GRAVITY, Vehicle, axle_loads

__all__ = ["MatchRequirements", "MatchResult", "MotorSizing", "size_motors", "pareto_front", "match_power",
           "PAPER_TABLE3", "max_feasible_shovel_force", "slip_onset"]

PAPER_TABLE3 = {
    "no_load": {"total_W": 456e3, "front_motor_W": 114e3, "rear_motor_W": 114e3},
    "full_load": {"total_W": 576e3, "front_motor_W": 213e3, "rear_motor_W": 71e3},
    "field_test": {"no_load_motor_W": 112.7e3, "full_load_front_motor_W": 211.4e3,
                   "full_load_rear_motor_W": 72.1e3, "peak_motor_torque_Nm": 3500.0},
}
"""Table 3 and the field-test values of the paper (Research on Shovel-Force Prediction and
Power-Matching Optimization of a Large-Tonnage Electric Wheel Loader, Applied Sciences 2024,
section 6) in W and N m, for comparison only."""


@dataclass(frozen=True)
class MatchRequirements:
    """What the matched drive must do (SI).

    ``shovel_force`` [N] peak insertion resistance (None: empirical Eq. (1) for the bucket);
    ``allowed_slip`` [-] slip at which an axle's traction limit is taken; ``insertion_speed``
    [m/s] up to which full shovel torque is needed; ``slip_weight`` [-] weight of the slip
    power in the objective; ``ratio_bounds`` of the reducer (equal bounds fix it);
    ``power_margin`` [-] on the acceleration power (the speed controller's correction term
    asks for a few per cent above the quasi-static m (a1 + f g) v1).
    """

    shovel_force: float | None = None
    allowed_slip: float = 0.2
    insertion_speed: float = 0.5
    slip_weight: float = 1.0
    ratio_bounds: tuple[float, float] | None = None
    ground: str | None = None
    power_margin: float = 1.05

    def __post_init__(self) -> None:
        if self.shovel_force is not None:
            check_range("shovel_force", self.shovel_force, gt=0, unit="N")
        check_range("allowed_slip", self.allowed_slip, gt=0, lt=1)
        check_range("insertion_speed", self.insertion_speed, gt=0, unit="m/s")
        check_range("power_margin", self.power_margin, ge=1.0, le=2.0)
        check_range("slip_weight", self.slip_weight, ge=0)


@dataclass(frozen=True)
class MotorSizing(Result):
    """Optimised ratings of :func:`size_motors` (no simulation; SI).

    Peak torque [N m] and rated power [W] of a front and a rear motor, the reduction ratio [-],
    the optimised front share of the shovel effort and the front axle-load share there [-],
    the installed power of the four motors [W], the slip power at the shovel peak [W], the
    front share per acceleration case [-], and ``requirements``: the forces [N] the sizing
    answered (shovel force and its traction, the traction limit, the grade force, the
    acceleration force per case) and the largest ratio for the top speed [-].
    """

    front_motor_peak_torque_Nm: float
    rear_motor_peak_torque_Nm: float
    front_motor_rated_power_W: float
    rear_motor_rated_power_W: float
    reduction_ratio: float
    shovel_front_share: float
    shovel_load_share: float
    installed_power_W: float
    shovel_slip_power_W: float
    acceleration_load_share: dict[str, float]
    requirements: dict


@dataclass(frozen=True)
class MatchResult(Result):
    """Chosen ratings and the simulated Table 3 (see :func:`match_power`; SI).

    ``ratings``: peak torque [N m] and rated power [W] per motor, ratio, installed power [W],
    shovel front share; ``requirements``: as :attr:`MotorSizing.requirements`; ``table3``: per
    condition the total and per-motor peak powers [W]; ``shares``: front torque shares [-];
    ``shovel``: the shovel run's stall flag, slips, slip energy [J], insertion time [s] and
    peak force [N]; ``pareto``: :func:`pareto_front` points if asked. ``vehicle`` (the matched
    machine) and ``runs`` (time histories) stay out of ``to_dict()``, which adds the paper's
    :data:`PAPER_TABLE3`.
    """

    ratings: dict
    requirements: dict
    table3: dict = field(default_factory=dict)
    shares: dict = field(default_factory=dict)
    shovel: dict = field(default_factory=dict)
    pareto: list = field(default_factory=list)
    vehicle: Vehicle | None = None
    runs: dict = field(default_factory=dict)

    _dict_exclude = ("vehicle", "runs")

    def to_dict(self) -> dict:
        """The result as a plain, JSON-ready dict (SI), with the paper's Table 3 beside it."""
        return {**super().to_dict(), "paper_table3": PAPER_TABLE3}


class _Case:
    """The quasi-static load cases the sizing needs, computed once."""

    def __init__(self, v: Vehicle, req: MatchRequirements):
        self.v = v
        ground = v.ground_model(req.ground)
        self.curve = ground.traction
        self.f = ground.rolling_resistance
        self.mu_allow = float(self.curve.mu(req.allowed_slip))
        self.r = v.tyre.rolling_radius
        self.eta = v.reducer.efficiency
        F = req.shovel_force if req.shovel_force is not None else ShovelForce.empirical(v).peak
        self.F_shovel = F
        # (a) shovel peak: full bucket (weight, not inertia), peak force, quasi-steady
        ax = axle_loads(v, payload=v.rated_payload, shovel_horizontal=F, payload_inertial=False)
        self.N_sh = (ax.front, ax.rear)
        self.F_sh_req = F + self.f * ax.total
        # (b) gradeability, loaded, at low speed
        th = math.atan(v.gradeability)
        m = v.loaded_mass
        self.F_grade = m * GRAVITY * (math.sin(th) + self.f * math.cos(th))
        axg = axle_loads(v, payload=v.rated_payload, grade=th)
        self.grade_share = axg.front_share
        self.N_grade = (axg.front, axg.rear)
        # (b) top speed, loaded, level: rolling resistance at v_top, load-proportional split
        axt = axle_loads(v, payload=v.rated_payload)
        self.F_top = self.f * axt.total
        self.top_share = axt.front_share
        # first-gear acceleration, no load and full load, load-proportional split at a1
        a1, v1 = v.first_gear_acceleration, v.first_gear_speed
        self.acc = {}
        for name, payload in (("no_load", 0.0), ("full_load", v.rated_payload)):
            mass = v.empty_mass + payload
            axa = axle_loads(v, payload=payload, acceleration=a1)
            F_acc = mass * a1 + self.f * axa.total
            self.acc[name] = {"force": F_acc, "share": axa.front_share, "speed": v1,
                              "N": (axa.front, axa.rear)}
        self.v_ins = req.insertion_speed

    def slip_power(self, phi: float) -> float:
        """Slip power [W] at the shovel peak and insertion speed for a front share phi."""
        total = 0.0
        for share, N in ((phi, self.N_sh[0]), (1.0 - phi, self.N_sh[1])):
            F = share * self.F_sh_req
            s = self.curve.slip_for_mu(F / N) if F > 0 else 0.0
            s = min(s, 0.999)
            total += F * self.v_ins * s / (1.0 - s)
        return total


def size_motors(vehicle: Vehicle, req: MatchRequirements | None = None) -> MotorSizing:
    """Optimise the ratings for ``req`` (no simulation); returns ratings, shares and the objective."""
    req = req or MatchRequirements()
    c = _Case(vehicle, req)
    v = vehicle
    if c.F_grade > c.mu_allow * sum(c.N_grade):
        raise InputError(
            field="gradeability", value=v.gradeability,
            allowed=(f"needs {c.F_grade / 1e3:.0f} kN of traction on the grade, the tyres give at most "
                     f"{c.mu_allow * sum(c.N_grade) / 1e3:.0f} kN at {req.allowed_slip:.0%} slip"))
    if c.F_sh_req > c.mu_allow * sum(c.N_sh):
        raise InputError(
            field="shovel_force", value=c.F_shovel,
            allowed=(f"needs {c.F_sh_req / 1e3:.0f} kN of traction, the machine can transmit at most "
                     f"{c.mu_allow * sum(c.N_sh) / 1e3:.0f} kN at {req.allowed_slip:.0%} slip on this "
                     "ground: "
                     "no motor rating can push this bucket in"))
    w_max = min(v.front_motor.max_speed, v.rear_motor.max_speed)
    i_top = w_max * c.r / v.top_speed
    lo, hi = req.ratio_bounds if req.ratio_bounds is not None else (0.5 * v.reducer.ratio, i_top)
    hi = min(hi, i_top)
    if lo > hi:
        raise InputError(field="ratio_bounds", value=(lo, hi),
                         allowed=f"the top speed needs a ratio <= {i_top:.3g}")
    P_ref, T_ref = 1e5, 1e3

    def unpack(x):
        return x[0] * T_ref, x[1] * T_ref, x[2] * P_ref, x[3] * P_ref, x[4], x[5]

    def objective(x):
        Tf, Tr, Pf, Pr, phi, i = unpack(x)
        return (2 * Pf + 2 * Pr + req.slip_weight * c.slip_power(phi)) / P_ref + 1e-4 * (Tf + Tr) / T_ref

    def constraints(x):
        Tf, Tr, Pf, Pr, phi, i = unpack(x)
        wheel = 2 * i * c.eta / c.r            # axle force per unit motor torque
        g = []
        # (a) shovel: adhesion per axle, motor torque, power up to the insertion speed
        Ff, Fr = phi * c.F_sh_req, (1 - phi) * c.F_sh_req
        g += [c.mu_allow * c.N_sh[0] - Ff, c.mu_allow * c.N_sh[1] - Fr]
        g += [Tf * wheel - Ff, Tr * wheel - Fr]
        g += [2 * Pf * c.eta - Ff * c.v_ins, 2 * Pr * c.eta - Fr * c.v_ins]
        # (b) gradeability with the load-proportional split
        Fgf, Fgr = c.grade_share * c.F_grade, (1 - c.grade_share) * c.F_grade
        g += [Tf * wheel - Fgf, Tr * wheel - Fgr]
        # (b) first-gear acceleration power (mechanical, at the first-gear speed), both loads
        for case in c.acc.values():
            Fa_f, Fa_r = case["share"] * case["force"], (1 - case["share"]) * case["force"]
            pm = req.power_margin * case["speed"]
            g += [2 * Pf * c.eta - Fa_f * pm, 2 * Pr * c.eta - Fa_r * pm]
            g += [Tf * wheel - Fa_f, Tr * wheel - Fa_r]
        # top speed: rolling resistance power at v_top, loaded
        g += [2 * Pf * c.eta - c.top_share * c.F_top * v.top_speed,
              2 * Pr * c.eta - (1 - c.top_share) * c.F_top * v.top_speed]
        # the constant-power region must start below the motors' max speed
        g += [0.9 * w_max * Tf - Pf, 0.9 * w_max * Tr - Pr]
        return np.asarray(g) / 1e5  # N and W constraints scaled to order 1

    phi0 = c.N_sh[0] / sum(c.N_sh)
    i0 = min(max(v.reducer.ratio, lo), hi)
    x0 = np.array([v.front_motor.peak_torque / T_ref, v.rear_motor.peak_torque / T_ref,
                   v.front_motor.rated_power / P_ref, v.rear_motor.rated_power / P_ref, phi0, i0])
    bounds = [(0.05, 100.0), (0.05, 100.0), (0.05, 100.0), (0.05, 100.0), (0.0, 1.0), (lo, hi)]
    best = None
    for start in (x0, x0 * np.array([2, 2, 2, 2, 1, 1])):
        res = minimize(objective, start, method="SLSQP", bounds=bounds,
                       constraints=[{"type": "ineq", "fun": constraints}],
                       options={"maxiter": 300, "ftol": 1e-10})
        ok = res.success and np.all(constraints(res.x) >= -1e-6)
        if ok and (best is None or res.fun < best.fun):
            best = res
    if best is None:
        raise SimulationError(f"power matching did not converge: {res.message}")
    Tf, Tr, Pf, Pr, phi, i = (float(x) for x in unpack(best.x))
    return MotorSizing(
        front_motor_peak_torque_Nm=Tf, rear_motor_peak_torque_Nm=Tr,
        front_motor_rated_power_W=Pf, rear_motor_rated_power_W=Pr,
        reduction_ratio=i, shovel_front_share=phi,
        shovel_load_share=c.N_sh[0] / sum(c.N_sh),
        installed_power_W=2 * Pf + 2 * Pr,
        shovel_slip_power_W=c.slip_power(phi),
        acceleration_load_share={k: val["share"] for k, val in c.acc.items()},
        requirements={"shovel_force_N": c.F_shovel, "shovel_traction_N": c.F_sh_req,
                      "traction_limit_N": c.mu_allow * sum(c.N_sh),
                      "grade_force_N": c.F_grade,
                      "acceleration_force_N": {k: val["force"] for k, val in c.acc.items()},
                      "ratio_max_for_top_speed": i_top},
    )


def max_feasible_shovel_force(vehicle: Vehicle, req: MatchRequirements | None = None) -> float:
    """Largest peak shovel force [N] the tyres can push against at the allowed slip (full bucket),
    i.e. the root of F + f N(F) = mu(s_allow) N(F), N growing with the downward component."""
    from scipy.optimize import brentq

    req = req or MatchRequirements()
    ground = vehicle.ground_model(req.ground)
    mu = float(ground.traction.mu(req.allowed_slip))
    f = ground.rolling_resistance

    def margin(F: float) -> float:
        ax = axle_loads(vehicle, payload=vehicle.rated_payload, shovel_horizontal=F, payload_inertial=False)
        return mu * ax.total - F - f * ax.total

    hi = 10.0 * vehicle.loaded_mass * GRAVITY
    if margin(0.0) <= 0:
        return 0.0
    if margin(hi) > 0:
        return hi
    return float(brentq(margin, 0.0, hi, xtol=1.0))


def slip_onset(vehicle: Vehicle, req: MatchRequirements, front_share: float, force_max: float) -> dict:
    """Where each axle reaches its traction limit at the allowed slip as the shovel force rises
    (full bucket, quasi-steady, the tractive effort split ``front_share`` / 1 - ``front_share``):
    ``slip_onset_front_N`` and ``slip_onset_rear_N`` (None: not below ``force_max`` [N]) and
    ``first_slipping_axle`` (``front``, ``rear`` or None)."""
    from scipy.optimize import brentq

    ground = vehicle.ground_model(req.ground)
    mu = float(ground.traction.mu(req.allowed_slip))
    f = ground.rolling_resistance

    def margin(F: float, axle: int) -> float:
        ax = axle_loads(vehicle, payload=vehicle.rated_payload, shovel_horizontal=F, payload_inertial=False)
        share = front_share if axle == 0 else 1.0 - front_share
        return mu * (ax.front, ax.rear)[axle] - share * (F + f * ax.total)

    onset: list[float | None] = []
    for axle in (0, 1):
        if margin(0.0, axle) <= 0:
            onset.append(0.0)
        elif margin(force_max, axle) > 0:
            onset.append(None)
        else:
            onset.append(float(brentq(margin, 0.0, force_max, args=(axle,), xtol=1.0)))
    known = [(v, name) for v, name in zip(onset, ("front", "rear"), strict=True) if v is not None]
    return {"slip_onset_front_N": onset[0], "slip_onset_rear_N": onset[1],
            "first_slipping_axle": min(known)[1] if known else None}


def pareto_front(vehicle: Vehicle, req: MatchRequirements | None = None,
                 weights: tuple[float, ...] = (0.0, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0)) -> list[dict]:
    """Installed power [W] vs shovel slip power [W] for a sweep of ``slip_weight``."""
    req = req or MatchRequirements()
    out = []
    for w in weights:
        r = size_motors(vehicle, replace(req, slip_weight=w))
        out.append({"slip_weight": w, "installed_power_W": r.installed_power_W,
                    "slip_power_W": r.shovel_slip_power_W, "front_share": r.shovel_front_share})
    return out


def _table_row(summary: RunSummary) -> dict:
    p = summary.peak_motor_power_W
    return {"total_W": sum(p.values()), "front_motor_W": {"left": p["fl"], "right": p["fr"]},
            "rear_motor_W": {"left": p["rl"], "right": p["rr"]},
            "front_torque_share": summary.front_torque_share,
            "peak_motor_torque_Nm": summary.peak_motor_torque_Nm,
            "energy_balance_error": summary.energy_balance_error}


def match_power(vehicle: Vehicle, requirements: MatchRequirements | None = None, dt: float = 0.05,
                pareto: bool = False, shovel_force: ShovelForce | None = None) -> MatchResult:
    """Size the motors (:func:`size_motors`), then simulate the matched machine.

    Runs first-gear acceleration with no load and full load (load-proportional split)
    and the shovel scenario (fixed split at the optimised share phi), and returns the
    paper's Table 3 in the same form: per condition ``total_W`` (sum of the four motors'
    peak mechanical powers), each front and rear motor's peak power, plus the ratings.
    ``shovel_force`` (a history) overrides the empirical default; its peak is used for sizing.
    """
    req = requirements or MatchRequirements()
    if shovel_force is not None:
        req = replace(req, shovel_force=shovel_force.peak)
    requested = req.shovel_force if req.shovel_force is not None else ShovelForce.empirical(vehicle).peak
    transmittable = max_feasible_shovel_force(vehicle, req)
    limited = requested > transmittable
    # a force the tyres cannot transmit is a result: size for what they can, say which axle slips
    sized = size_motors(vehicle, replace(req, shovel_force=0.999 * transmittable) if limited else req)
    # round the ratings up to a buildable catalogue step (10 N m, 1 kW)
    Tf = math.ceil(sized.front_motor_peak_torque_Nm / 10) * 10
    Tr = math.ceil(sized.rear_motor_peak_torque_Nm / 10) * 10
    Pf = math.ceil(sized.front_motor_rated_power_W / 1e3) * 1e3
    Pr = math.ceil(sized.rear_motor_rated_power_W / 1e3) * 1e3
    matched = vehicle.with_motors(vehicle.front_motor.scaled(Tf, Pf), vehicle.rear_motor.scaled(Tr, Pr),
                                  ratio=sized.reduction_ratio)
    runs = {}
    table = {}
    for name, load in (("no_load", "none"), ("full_load", "full")):
        df = simulate(matched, accelerate(matched, load, ground=req.ground), "load", dt=dt)
        runs[name] = df
        table[name] = _table_row(df.attrs["summary"])
    force = shovel_force if shovel_force is not None else (
        ShovelForce.empirical(matched) if req.shovel_force is None
        else ShovelForce.empirical(matched).scaled_to_peak(req.shovel_force))
    split = Strategy("fixed", front_share=sized.shovel_front_share)
    df_sh = simulate(matched, shovel(matched, force, ground=req.ground), split, dt=min(dt, 0.02))
    runs["shovel"] = df_sh
    s = df_sh.attrs["summary"]
    ratings = {"front_motor": {"peak_torque_Nm": Tf, "rated_power_W": Pf},
               "rear_motor": {"peak_torque_Nm": Tr, "rated_power_W": Pr},
               "reduction_ratio": sized.reduction_ratio, "installed_power_W": 2 * Pf + 2 * Pr,
               "shovel_front_share": sized.shovel_front_share}
    traction = {
        "requested_shovel_force_N": requested,
        "transmittable_shovel_force_N": transmittable,
        "traction_limited": limited,
        **slip_onset(vehicle, req, sized.shovel_front_share, max(requested, transmittable)),
    }
    return MatchResult(
        ratings=ratings, requirements={**sized.requirements, **traction}, table3=table,
        shares={"no_load_acceleration": table["no_load"]["front_torque_share"],
                "full_load_acceleration": table["full_load"]["front_torque_share"],
                "shovel_optimised": sized.shovel_front_share,
                "shovel_axle_load": sized.shovel_load_share},
        shovel={"stalled": s.stalled, "max_slip_front": s.shovel_max_slip_front,
                "max_slip_rear": s.shovel_max_slip_rear, "slip_energy_J": s.shovel_slip_energy_J,
                "insertion_time_s": s.insertion_time_s, "peak_shovel_force_N": s.peak_shovel_force_N},
        pareto=pareto_front(vehicle, req) if pareto else [], vehicle=matched, runs=runs)
