"""Longitudinal dynamics of the four-wheel-drive loader and its electric power flow.

State (per phase, integrated with scipy ``solve_ivp``, stiff method ``BDF``; ``Radau`` agrees):
x [m], v [m/s], omega_fl..omega_rr [rad/s], a_f [m/s^2] (the VCU's filtered
accelerometer signal), and the running integrals [J] of every power in the balance,
so the energy check uses the integrator's own quadrature.

Equations (wheel i, radius r, effective inertia J = J_wheel + J_rotor i_g^2):
    J d(omega_i)/dt = T_wheel,i - mu(s_i) N_i r
    m dv/dt         = sum_i mu(s_i) N_i - R - F_shovel - (m + m_fill) g sin(theta)
    N_i             = N0_i + k_i dv/dt      (quasi-static load transfer, solved exactly:
                                             the algebraic loop is linear in dv/dt)
(m_fill: material scooped in a shovel phase, weight without inertia) with the regularised
slip s_i of :mod:`.tyre`, rolling resistance
R = f sum N tanh(v / v_reg), and the pile resistance F_shovel = F(x_ins) clip(v / v_s, 0, 1)
(a Coulomb-like reaction: it resists forward motion and never pushes the loader out).

Power flow per wheel: motor shaft P_m = T_m omega_m; reducer T_wheel = i eta T_m
(motoring) or i T_m / eta (braking); motor terminal power P_ac = P_m + copper + iron +
constant losses; DC side P_dc = P_ac / eta_inv (motoring) or P_ac eta_inv. The DC
bus: pump + sum P_dc <= genset power; if the traction demand exceeds what is left
after the pump, all motoring torques are scaled by one factor (solved from the
quadratic loss model) and the shortfall is recorded. Regenerated power the genset
cannot take goes to the braking resistor (recorded).

Energy balance (checked): E_dc = dKE + E_grade + E_rolling + E_slip + E_shovel
+ E_copper + E_iron + E_constant + E_reducer + E_inverter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

from ..errors import InputError, SimulationError
from ..validation import check_range
from .components import torque_envelope
from .scenarios import Phase, Scenario
from .strategies import Strategy, StrategyContext, make_strategy
from .summary import ENERGY_TERMS, WHEELS, RunSummary, energy_balance, peak, summarize
from .tyre import Ground, regularised_slip
from .vehicle import GRAVITY, Vehicle, axle_loads

__all__ = ["simulate", "simulate_wheel", "peak", "named_scenario", "SCENARIO_NAMES", "WHEELS", "ENERGY_TERMS",
           "energy_balance", "summarize", "RunSummary"]

_N_DYN = 7
_USE_SPARSITY = True   # finite-difference Jacobian only over the 7 dynamic states
_METHOD = "BDF"        # stiff, variable-order; Radau gives the same results, ~2x slower
_SPEED_TAU = 0.5       # s, VCU speed-controller time constant (P gain m / tau)
_ACCEL_FILTER_TAU = 0.2  # s, accelerometer filter of the normal-load estimate
_PILE_CREEP_SPEED = 0.005  # m/s, speed over which the pile reaction builds up (regularised Coulomb)


@dataclass
class _Consts:
    """Plain floats/arrays extracted once from the vehicle (fast access in the RHS)."""

    m_e: float
    fv: float
    r: float
    v_reg: float
    f_rr: float
    ratio: float
    eta_g: float
    eta_inv: float
    J: np.ndarray
    t_peak: np.ndarray
    p_rated: np.ndarray
    w_max: np.ndarray
    k_cu: np.ndarray
    k_fe: np.ndarray
    p0: np.ndarray
    genset: float
    ground: Ground

    @classmethod
    def build(cls, v: Vehicle, ground: Ground) -> _Consts:
        motors = v.motors()
        i = v.reducer.ratio
        return cls(
            m_e=v.empty_mass, fv=v.shovel_vertical_fraction, r=v.tyre.rolling_radius,
            v_reg=v.tyre.slip_regularisation_speed, f_rr=ground.rolling_resistance, ratio=i,
            eta_g=v.reducer.efficiency, eta_inv=v.inverter.efficiency,
            J=np.array([v.tyre.wheel_inertia + m.rotor_inertia * i * i for m in motors]),
            t_peak=np.array([m.peak_torque for m in motors]),
            p_rated=np.array([m.rated_power for m in motors]),
            w_max=np.array([m.max_speed for m in motors]),
            k_cu=np.array([m.copper_coefficient for m in motors]),
            k_fe=np.array([m.speed_loss_coefficient for m in motors]),
            p0=np.array([m.constant_loss for m in motors]),
            genset=v.genset_power(), ground=ground,
        )

    def motor_limit(self, w_m: np.ndarray) -> np.ndarray:
        """Envelope |T| [N m] of the four motors at shaft speeds w_m [rad/s]."""
        return torque_envelope(w_m, self.t_peak, self.p_rated, self.w_max)


class _PhaseModel:
    """Right-hand side and diagnostics of one phase."""

    def __init__(self, c: _Consts, vehicle: Vehicle, phase: Phase, strategy: Strategy, grade: float,
                 x0: float, v0: float):
        self.c, self.phase, self.strategy = c, phase, strategy
        self.grade = grade
        self.gn, self.gt = GRAVITY * math.cos(grade), GRAVITY * math.sin(grade)
        self.x0, self.v0 = x0, v0
        self.m = c.m_e + phase.payload
        target = phase.shovel.target_insertion if phase.shovel is not None else None
        self.target = target
        self.mu = c.ground.traction.mu_function()
        self.mu_peak = c.ground.traction.mu_peak
        self.vehicle = vehicle
        # load transfer per unit acceleration [kg], by difference of the (linear) axle statics
        still = axle_loads(vehicle, payload=phase.payload, grade=grade)
        moving = axle_loads(vehicle, payload=phase.payload, acceleration=1.0, grade=grade)
        kf, kr = moving.front - still.front, moving.rear - still.rear
        self._dn_da = np.array([kf, kf, kr, kr]) * 0.5

    # -- loads ---------------------------------------------------------------------------------
    def _fill(self, x_ins: float, t_rel: float) -> float:
        """Scooped mass [kg]: grows with insertion depth (distance histories) or time (time histories)."""
        if self.phase.fill_payload <= 0.0 or self.phase.shovel is None:
            return 0.0
        if self.target:
            frac = x_ins / self.target
        else:
            frac = t_rel / self.phase.shovel.duration
        return self.phase.fill_payload * min(max(frac, 0.0), 1.0)

    def loads(self, fill: float, f_h: float) -> tuple[np.ndarray, np.ndarray]:
        """Per-wheel normal loads N0 [N] at zero acceleration and dN/da [kg] (fl, fr, rl, rr).

        Both from :func:`~.vehicle.axle_loads` (the statics the tests check): the scooped
        ``fill`` [kg] adds weight and pitching moment on the grade; the load transfer dN/da
        is that of the machine and the payload carried from the start of the phase.
        """
        ax = axle_loads(self.vehicle, payload=self.phase.payload + fill, shovel_horizontal=f_h,
                        shovel_vertical=self.c.fv * f_h, grade=self.grade)
        n0 = np.array([ax.front, ax.front, ax.rear, ax.rear]) * 0.5
        return n0, self._dn_da

    # -- the model -------------------------------------------------------------------------------
    def evaluate(self, t_rel: float, y: np.ndarray, full: bool = False):
        c, ph = self.c, self.phase
        x, v, a_f = y[0], y[1], y[6]
        w = y[2:6]
        travelled = x - self.x0
        x_ins = travelled if ph.shovel is not None else 0.0
        f_pile = ph.shovel(x_ins, t_rel) if ph.shovel is not None else 0.0
        f_h = f_pile * min(max(v / _PILE_CREEP_SPEED, 0.0), 1.0)
        fill = self._fill(x_ins, t_rel)
        n0, k = self.loads(fill, f_h)

        # driver (speed reference) and VCU speed controller -> total wheel torque demand
        v_ref, a_ref = ph.speed_reference(t_rel, travelled, self.v0)
        m_est = self.m + fill
        roll_ff = c.f_rr * m_est * self.gn * math.tanh(v_ref / c.v_reg)
        f_dem = m_est * (a_ref + (v_ref - v) / _SPEED_TAU) + roll_ff + m_est * self.gt
        w_m = w * c.ratio
        lim_m = c.motor_limit(w_m)
        lim_w = lim_m * c.ratio * c.eta_g
        n_est = n0 + k * a_f
        u = w * c.r
        s = regularised_slip(u, v, c.v_reg)
        ctx = StrategyContext(normal_load_estimate=n_est, slip=s, wheel_torque_limit=lim_w)
        t_w_dem = self.strategy.allocate(f_dem * c.r, ctx)

        # wheel torque demand -> motor torque (reducer efficiency in the power-flow direction)
        motoring = t_w_dem * w >= 0.0
        t_m = np.where(motoring, t_w_dem / (c.ratio * c.eta_g), t_w_dem * c.eta_g / c.ratio)
        t_m = np.clip(t_m, -lim_m, lim_m)

        p_pump = ph.pump_power
        t_m, cu, fe, p_ac, p_dc, shortfall = self._bus_limited(t_m, w_m, p_pump)
        motoring = t_m * w_m >= 0.0
        t_w = np.where(motoring, t_m * c.ratio * c.eta_g, t_m * c.ratio / c.eta_g)

        # tyre forces with the exact (linear) solution of the load-transfer loop
        mu = self.mu(s)
        n_sum = float(n0.sum())
        roll = c.f_rr * n_sum * math.tanh(v / c.v_reg)
        # the scooped fill adds weight (normal loads and the downhill component), not inertia
        acc = (float(mu @ n0) - roll - f_h - (self.m + fill) * self.gt) / (self.m - float(mu @ k))
        n = n0 + k * acc
        if np.any(n < 0.0):
            raise SimulationError(f"phase '{ph.name}': a wheel lost ground contact (normal loads "
                                  f"{np.array2string(n, precision=0)} N): the machine tips")
        fx = mu * n
        dw = (t_w - fx * c.r) / c.J

        p_mech = t_m * w_m
        p_wheel = t_w * w
        p_slip = float(fx @ (u - v))
        bus = float(p_dc.sum()) + p_pump
        gen_out = min(max(bus, 0.0), c.genset)
        resistor = max(-bus, 0.0)
        dy = np.empty_like(y)
        dy[0] = v
        dy[1] = acc
        dy[2:6] = dw
        dy[6] = (acc - a_f) / _ACCEL_FILTER_TAU
        # the powers whose integrals are the ENERGY_TERMS, in that order
        dy[_N_DYN:] = (float(p_dc.sum()), roll * v, p_slip, f_h * v, (self.m + fill) * self.gt * v,
                       float(cu.sum()), float(fe.sum()), float(c.p0.sum()), float((p_mech - p_wheel).sum()),
                       float((p_dc - p_ac).sum()), p_pump, gen_out, resistor, shortfall)
        if not full:
            return dy
        f_env = float(lim_w.sum()) / c.r
        diag = {
            "speed_ref_m_s": v_ref, "force_demand_N": f_dem,
            "throttle": min(max(f_dem / f_env, 0.0), 1.0) if f_env > 0 else 0.0,
            "electric_brake": min(max(-f_dem / f_env, 0.0), 1.0) if f_env > 0 else 0.0,
            "acceleration_m_s2": acc, "insertion_m": x_ins, "bucket_fill_kg": fill,
            "shovel_force_N": f_h, "shovel_force_available_N": f_pile,
            "rolling_resistance_N": roll, "bus_power_W": bus, "pump_power_W": p_pump,
            "generator_power_W": gen_out, "engine_power_W": gen_out / max(self._eta_gen, 1e-12),
            "resistor_power_W": resistor, "shortfall_W": shortfall,
            "slip_power_W": p_slip, "rolling_power_W": roll * v, "shovel_power_W": f_h * v,
            "loss_copper_W": float(cu.sum()), "loss_iron_W": float(fe.sum()),
            "loss_constant_W": float(c.p0.sum()), "loss_reducer_W": float((p_mech - p_wheel).sum()),
            "loss_inverter_W": float((p_dc - p_ac).sum()),
            "traction_demand_front_N": float(t_w[:2].sum()) / c.r,
            "traction_demand_rear_N": float(t_w[2:].sum()) / c.r,
            "traction_limit_front_N": float(n[:2].sum()) * self.mu_peak,
            "traction_limit_rear_N": float(n[2:].sum()) * self.mu_peak,
            "tractive_force_front_N": float(fx[:2].sum()), "tractive_force_rear_N": float(fx[2:].sum()),
        }
        tot = float(t_w.sum())
        diag["front_torque_share"] = float(t_w[:2].sum()) / tot if abs(tot) > 1e-6 else math.nan
        per_wheel = {"wheel_torque_{}_Nm": t_w, "motor_torque_{}_Nm": t_m, "wheel_speed_{}_rad_s": w,
                     "motor_speed_{}_rad_s": w_m, "slip_{}": s, "normal_load_{}_N": n,
                     "motor_mech_power_{}_W": p_mech, "motor_elec_power_{}_W": p_ac,
                     "inverter_dc_power_{}_W": p_dc}
        for j, name in enumerate(WHEELS):
            for column, values in per_wheel.items():
                diag[column.format(name)] = float(values[j])
        return dy, diag

    def _bus_limited(self, t_m: np.ndarray, w_m: np.ndarray, p_pump: float):
        """DC bus: pump first, traction scaled to what the genset has left.

        Returns the motor torques [N m] (motoring ones scaled by one factor if the demand
        exceeds the genset), copper and iron losses, terminal and DC powers [W] per motor, and
        the power shortfall [W] (0 when the genset covers the demand).
        """
        c = self.c
        cu = c.k_cu * t_m * t_m
        fe = c.k_fe * np.abs(w_m)
        p_ac = t_m * w_m + cu + fe + c.p0
        p_dc = np.where(p_ac >= 0.0, p_ac / c.eta_inv, p_ac * c.eta_inv)
        demand = float(p_dc.sum()) + p_pump
        shortfall = max(demand - c.genset, 0.0)
        if shortfall > 0.0:
            drive = (t_m * w_m > 0.0)
            avail = c.genset - p_pump
            qa = float((c.k_cu * t_m * t_m)[drive].sum()) / c.eta_inv
            qb = float((t_m * w_m)[drive].sum()) / c.eta_inv
            fixed = float(((fe + c.p0) / c.eta_inv)[drive].sum() + p_dc[~drive].sum())
            qc = fixed - avail
            if qa > 0.0:
                disc = qb * qb - 4.0 * qa * qc
                lam = (-qb + math.sqrt(max(disc, 0.0))) / (2.0 * qa)
            else:
                lam = -qc / qb if qb > 0 else 0.0
            lam = min(max(lam, 0.0), 1.0)
            t_m = np.where(drive, t_m * lam, t_m)
            cu = c.k_cu * t_m * t_m
            p_ac = t_m * w_m + cu + fe + c.p0
            p_dc = np.where(p_ac >= 0.0, p_ac / c.eta_inv, p_ac * c.eta_inv)
        return t_m, cu, fe, p_ac, p_dc, shortfall

    _eta_gen = 1.0


def phase_frame(
    model: _PhaseModel, t0: float, t_rel: np.ndarray, ys: np.ndarray, rows: list[dict] | None = None
) -> pd.DataFrame:
    """The output rows of one phase: the model's diagnostics at the phase times ``t_rel`` (S,) [s]
    for the states ``ys`` (n, S) (or ``rows``, the diagnostics recorded as the run went), on the
    run clock (``t0`` [s] + ``t_rel``), with the kinetic energy and the running energy integrals [J]."""
    if rows is None:
        rows = [model.evaluate(float(tr), ys[:, j], full=True)[1] for j, tr in enumerate(t_rel)]
    df = pd.DataFrame(rows)
    df.insert(0, "time_s", t0 + t_rel)
    df.insert(1, "phase", model.phase.name)
    df.insert(2, "position_m", ys[0])
    df.insert(3, "speed_m_s", ys[1])
    df["E_kinetic_J"] = 0.5 * model.m * ys[1] ** 2 + 0.5 * (model.c.J[:, None] * ys[2:6] ** 2).sum(axis=0)
    for j, name in enumerate(ENERGY_TERMS):
        df[f"E_{name}_J"] = ys[_N_DYN + j]
    return df


def _jac_sparsity(n: int) -> np.ndarray:
    sp = np.zeros((n, n), dtype=bool)
    sp[:, :_N_DYN] = True
    return sp


SCENARIO_NAMES = ("accelerate-none", "accelerate-full", "shovel", "cycle")


def named_scenario(vehicle: Vehicle, name: str) -> Scenario:
    """A built-in scenario by name: ``accelerate-none``, ``accelerate-full``, ``shovel`` (full
    load, empirical force) or ``cycle`` (V-cycle)."""
    from .scenarios import accelerate, shovel, v_cycle

    if name == "accelerate-none":
        return accelerate(vehicle, "none")
    if name == "accelerate-full":
        return accelerate(vehicle, "full")
    if name == "shovel":
        return shovel(vehicle)
    if name == "cycle":
        return v_cycle(vehicle)
    raise InputError(field="scenario", value=name, allowed=f"one of {', '.join(SCENARIO_NAMES)}")


def simulate(vehicle: Vehicle, scenario: Scenario | str, strategy: Strategy | str = "load",
             dt: float = 0.05, rtol: float = 1e-6, max_step: float | None = None) -> pd.DataFrame:
    """Run ``scenario`` (a :class:`Scenario` or a name of :data:`SCENARIO_NAMES`) with ``strategy``
    (a :class:`Strategy` or its name) and return the time history as a DataFrame.

    ``dt`` [s] is the output interval; ``max_step`` [s] the largest integrator step
    (default 5 dt; the adaptive Radau step is otherwise set by ``rtol``). Columns (SI):
    ``time_s``, ``phase``, ``position_m``, ``speed_m_s``, per wheel ``wheel_torque_<w>_Nm``,
    ``motor_torque_<w>_Nm``, ``wheel_speed_<w>_rad_s``, ``slip_<w>``, ``normal_load_<w>_N``,
    ``motor_mech_power_<w>_W``, ``motor_elec_power_<w>_W`` (w in fl, fr, rl, rr), ``bus_power_W``,
    ``loss_copper_W``, ``loss_iron_W``, ``loss_constant_W``, ``loss_reducer_W``,
    ``loss_inverter_W``, ``slip_power_W``, the traction demand and limit per axle, and the
    running energies ``E_<term>_J`` and ``E_kinetic_J``. ``df.attrs["summary"]`` holds the
    :class:`~.summary.RunSummary` of :func:`summarize`.
    """
    if isinstance(strategy, str):
        strategy = make_strategy(strategy)
    if isinstance(scenario, str):
        scenario = named_scenario(vehicle, scenario)
    check_range("dt", dt, gt=0.0, le=1.0, unit="s")
    max_step = 5.0 * dt if max_step is None else max_step
    check_range("max_step", max_step, gt=0, unit="s")
    ground = vehicle.ground_model(scenario.ground)
    c = _Consts.build(vehicle, ground)
    n_state = _N_DYN + len(ENERGY_TERMS)
    y = np.zeros(n_state)
    v0 = scenario.initial_speed
    y[1] = v0
    y[2:6] = v0 / c.r
    t0 = 0.0
    frames: list[pd.DataFrame] = []
    phase_info = []
    atol = np.concatenate([np.full(_N_DYN, 1e-7), np.full(len(ENERGY_TERMS), 1e-2)])
    sparsity = _jac_sparsity(n_state)
    for phase in scenario.phases:
        model = _PhaseModel(c, vehicle, phase, strategy, scenario.grade, x0=float(y[0]), v0=float(y[1]))
        model._eta_gen = vehicle.generator.efficiency
        events = None
        if model.target is not None:
            def reached(t, yy, _m=model):
                return (yy[0] - _m.x0) - _m.target
            reached.terminal = True
            reached.direction = 1.0
            events = [reached]
        sol = solve_ivp(lambda t, yy, _m=model: _m.evaluate(t, yy), (0.0, phase.duration), y, method=_METHOD,
                        max_step=max_step, rtol=rtol, atol=atol, dense_output=True, events=events,
                        jac_sparsity=sparsity if _USE_SPARSITY else None)
        if sol.status < 0 or not np.all(np.isfinite(sol.y[:, -1])):
            raise SimulationError(f"phase '{phase.name}' of '{scenario.name}' failed: {sol.message}",
                                  step=int(sol.t.size))
        t_end = float(sol.t[-1])
        n_out = max(int(math.ceil(t_end / dt - 1e-9)), 1)
        t_rel = np.linspace(0.0, t_end, n_out + 1)
        ys = sol.sol(t_rel)
        ys[:, 0] = y
        ys[:, -1] = sol.y[:, -1]
        df = phase_frame(model, t0, t_rel, ys)
        ke = df["E_kinetic_J"].to_numpy()
        frames.append(df)
        phase_info.append({"name": phase.name, "start_s": t0, "duration_s": t_end,
                           "ke_start_J": float(ke[0]), "ke_end_J": float(ke[-1]),
                           "terminated": bool(sol.status == 1), "target_insertion_m": model.target,
                           "shovel": phase.shovel is not None})
        y = sol.y[:, -1].copy()
        t0 += t_end
    out = pd.concat(frames, ignore_index=True)
    out.attrs["phases"] = phase_info
    out.attrs["scenario"] = scenario.name
    out.attrs["strategy"] = strategy.display_name
    out.attrs["summary"] = summarize(out, vehicle)
    return out


def simulate_wheel(vehicle: Vehicle, ground: Ground, normal_load: float, wheel_torque: float,
                   ground_speed: float, duration: float, omega0: float | None = None) -> pd.DataFrame:
    """One wheel on a test rig: the axle moves at a fixed ``ground_speed`` [m/s] under
    ``normal_load`` [N] while ``wheel_torque`` [N m] is applied; returns time, omega, slip, Fx.

    Uses the same slip regularisation and traction curve as :func:`simulate`; for
    checking the steady slip against mu(s) = T / (N r) and the spin-up above the limit.
    """
    r = vehicle.tyre.rolling_radius
    v_reg = vehicle.tyre.slip_regularisation_speed
    J = vehicle.tyre.wheel_inertia + vehicle.front_motor.rotor_inertia * vehicle.reducer.ratio ** 2
    curve = ground.traction

    def rhs(t, y):
        s = regularised_slip(y[0] * r, ground_speed, v_reg)
        return [(wheel_torque - float(curve.mu(s)) * normal_load * r) / J]

    w0 = ground_speed / r if omega0 is None else omega0
    t_eval = np.linspace(0.0, duration, 401)
    sol = solve_ivp(rhs, (0.0, duration), [w0], method="Radau", t_eval=t_eval, rtol=1e-9, atol=1e-10)
    s = regularised_slip(sol.y[0] * r, ground_speed, v_reg)
    return pd.DataFrame({"time_s": sol.t, "omega_rad_s": sol.y[0], "slip": s,
                         "force_N": np.asarray(curve.mu(s)) * normal_load})
