"""Key numbers of a drivetrain run: peaks per motor, slips, torque shares, energies, stall.

:func:`summarize` reads a time history of :func:`~wheelloader.drivetrain.dynamics.simulate`
and returns a :class:`RunSummary` (SI units); :func:`energy_balance` checks the energy terms.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import pandas as pd

from ..results import Result
from .vehicle import Vehicle

__all__ = ["WHEELS", "ENERGY_TERMS", "EnergyBalance", "RunSummary", "energy_balance", "peak", "summarize"]

WHEELS = ("fl", "fr", "rl", "rr")
"""The four driven wheels: front left, front right, rear left, rear right."""
ENERGY_TERMS = ("dc_traction", "rolling", "slip", "shovel", "grade", "copper", "iron", "constant",
                "reducer", "inverter", "pump", "generator_out", "resistor", "shortfall")
"""The energy terms integrated over a run [J] (columns ``E_<term>_J`` of the time history)."""

_STALL_TIME = 1.0       # s held by the pile that counts as a stall
_HELD_FORCE_SHARE = 0.95  # pile reaction below this share of the available resistance: held
_HELD_SPEED = 0.05      # m/s, below the pile reaction's regularisation speed


@dataclass(frozen=True)
class EnergyBalance(Result):
    """Energy terms of a run [J] and the relative balance error [-].

    ``electrical_in_J``: DC energy into the traction inverters; ``sinks_J``: kinetic-energy
    change and every sink (grade, rolling, slip, shovel, copper, iron, constant, reducer,
    inverter); ``residual_J`` = in - sum of sinks; ``relative_error`` = |residual| / sum of |terms|.
    """

    electrical_in_J: float
    sinks_J: dict[str, float]
    residual_J: float
    relative_error: float


def energy_balance(df: pd.DataFrame) -> EnergyBalance:
    """Energy terms [J] of the run and the relative balance error.

    error = |E_dc - (dKE + grade + rolling + slip + shovel + losses)| / (sum of |terms|).
    dKE sums the kinetic-energy change of each phase (the mass changes between phases at
    standstill when the bucket is filled or dumped).
    """
    last = df.iloc[-1]
    dke = sum(p["ke_end_J"] - p["ke_start_J"] for p in df.attrs.get("phases", []))
    terms = {name: float(last[f"E_{name}_J"]) for name in ENERGY_TERMS}
    sinks = {"kinetic": dke, "grade": terms["grade"], "rolling": terms["rolling"], "slip": terms["slip"],
             "shovel": terms["shovel"], "copper": terms["copper"], "iron": terms["iron"],
             "constant": terms["constant"], "reducer": terms["reducer"], "inverter": terms["inverter"]}
    lhs = terms["dc_traction"]
    rhs = sum(sinks.values())
    scale = abs(lhs) + sum(abs(x) for x in sinks.values())
    return EnergyBalance(electrical_in_J=lhs, sinks_J=sinks, residual_J=lhs - rhs,
                         relative_error=abs(lhs - rhs) / scale if scale > 0 else 0.0)


def peak(values: pd.Series | np.ndarray) -> float:
    """Maximum of a sampled signal, refined by a parabola through the largest sample and its
    neighbours (so that a peak between two output samples is not under-read)."""
    y = np.asarray(values, dtype=float)
    j = int(np.argmax(y))
    if 0 < j < y.size - 1:
        y0, y1, y2 = y[j - 1], y[j], y[j + 1]
        curv = y0 - 2.0 * y1 + y2
        if curv < 0.0:
            return float(y1 - 0.125 * (y2 - y0) ** 2 / curv)
    return float(y[j])


@dataclass(frozen=True)
class RunSummary(Result):
    """Key numbers of a drivetrain run (SI).

    Whole run: ``front_torque_share`` [-] at the peak tractive effort, ``peak_tractive_force_N``
    and its time [s]; per wheel motor (fl, fr, rl, rr) the peak mechanical and electrical power
    [W] and torque [N m]; largest slips [-] per axle; peak total motor, bus and engine power and
    mean engine power [W]; slip and shortfall energy [J]; largest shortfall [W]; duration [s];
    ``energy_balance_error`` [-] and the energy terms [J] of :func:`energy_balance`.

    Shovel phase (None without one): insertion reached and its target [m], ``stalled`` and the
    longest time held by the pile [s], the peak pile reaction [N], the insertion time [s], slips
    [-] and slip energy [J] in the phase, and the largest use of the adhesion per axle [-].
    ``to_dict()`` leaves the shovel fields out when the run has no shovel phase.
    """

    front_torque_share: float
    peak_tractive_force_N: float
    time_of_peak_tractive_effort_s: float
    peak_motor_power_W: dict[str, float]
    peak_motor_elec_power_W: dict[str, float]
    peak_motor_torque_Nm: dict[str, float]
    max_slip_front: float
    max_slip_rear: float
    peak_total_motor_power_W: float
    peak_bus_power_W: float
    peak_engine_power_W: float
    mean_engine_power_W: float
    slip_energy_J: float
    shortfall_energy_J: float
    max_shortfall_W: float
    duration_s: float
    energy_balance_error: float
    energy_terms_J: dict[str, float]
    insertion_m: float | None = None
    target_insertion_m: float | None = None
    stalled_time_s: float | None = None
    stalled: bool | None = None
    peak_shovel_force_N: float | None = None
    insertion_time_s: float | None = None
    shovel_max_slip_front: float | None = None
    shovel_max_slip_rear: float | None = None
    shovel_slip_energy_J: float | None = None
    max_adhesion_use_front: float | None = None
    max_adhesion_use_rear: float | None = None

    @property
    def has_shovel_phase(self) -> bool:
        """True if the run had a shovel phase (its fields are then set)."""
        return self.stalled is not None

    def to_dict(self) -> dict:
        """The summary as a plain, JSON-ready dict (SI), shovel fields only with a shovel phase."""
        data = super().to_dict()
        if not self.has_shovel_phase:
            for f in _SHOVEL_FIELDS:
                data.pop(f)
        return data


_SHOVEL_FIELDS = tuple(f.name for f in fields(RunSummary) if f.default is None)


def _longest_held(seg: pd.DataFrame) -> tuple[float, bool]:
    """Longest time [s] the loader was held by the pile in a shovel phase, and whether it was
    held at the end. Held: it could not mobilise the pile's resistance (it was kept at creep
    speed, below the regularisation speed of the pile reaction)."""
    held = ((seg["shovel_force_N"] < _HELD_FORCE_SHARE * seg["shovel_force_available_N"])
            & (seg["speed_m_s"] < _HELD_SPEED)).to_numpy()
    t_seg = seg["time_s"].to_numpy()
    longest, start = 0.0, None
    for j, flag in enumerate(held):
        if flag and start is None:
            start = t_seg[j]
        if start is not None:
            longest = max(longest, t_seg[j] - start)
            if not flag:
                start = None
    return float(longest), bool(held[-1])


def _shovel_figures(df: pd.DataFrame, phase: dict) -> dict:
    """The shovel-phase fields of :class:`RunSummary` for ``phase`` (an entry of attrs["phases"])."""
    sel = df["phase"] == phase["name"]
    ins = float(df.loc[sel, "insertion_m"].max())
    target = phase["target_insertion_m"]
    seg = df.loc[sel]
    longest, held_at_end = _longest_held(seg)
    reached = target is not None and ins >= target - 1e-6
    slip_f = seg[["slip_fl", "slip_fr"]].abs().max(axis=1)
    slip_r = seg[["slip_rl", "slip_rr"]].abs().max(axis=1)
    util_f = seg["tractive_force_front_N"] / seg["traction_limit_front_N"]
    util_r = seg["tractive_force_rear_N"] / seg["traction_limit_rear_N"]
    return {
        "insertion_m": ins,
        "target_insertion_m": target,
        "stalled_time_s": longest,
        # stalled: held for at least 1 s or the insertion ended short (a time history has no
        # target depth: there, being held by the pile at its end also counts)
        "stalled": bool(longest >= _STALL_TIME or held_at_end or (target is not None and not reached)),
        "peak_shovel_force_N": float(seg["shovel_force_N"].max()),
        "insertion_time_s": float(phase["duration_s"]),
        "shovel_max_slip_front": float(slip_f.max()),
        "shovel_max_slip_rear": float(slip_r.max()),
        "shovel_slip_energy_J": float(seg["E_slip_J"].iloc[-1] - seg["E_slip_J"].iloc[0]),
        "max_adhesion_use_front": float(util_f.max()),
        "max_adhesion_use_rear": float(util_r.max()),
    }


def summarize(df: pd.DataFrame, vehicle: Vehicle) -> RunSummary:
    """Key numbers of a run (SI): peaks per motor, slips, shares, energies, stall flag."""
    tot = df[[f"wheel_torque_{w}_Nm" for w in WHEELS]].sum(axis=1)
    i_pk = int(tot.idxmax())
    bal = energy_balance(df)
    shovel_phases = [p for p in df.attrs.get("phases", []) if p.get("shovel")]
    return RunSummary(
        front_torque_share=float(df.loc[i_pk, "front_torque_share"]),
        peak_tractive_force_N=float(tot.max()) / vehicle.tyre.rolling_radius,
        time_of_peak_tractive_effort_s=float(df.loc[i_pk, "time_s"]),
        peak_motor_power_W={w: peak(df[f"motor_mech_power_{w}_W"]) for w in WHEELS},
        peak_motor_elec_power_W={w: peak(df[f"motor_elec_power_{w}_W"]) for w in WHEELS},
        peak_motor_torque_Nm={w: peak(df[f"motor_torque_{w}_Nm"].abs()) for w in WHEELS},
        max_slip_front=float(df[["slip_fl", "slip_fr"]].abs().max().max()),
        max_slip_rear=float(df[["slip_rl", "slip_rr"]].abs().max().max()),
        peak_total_motor_power_W=peak(df[[f"motor_mech_power_{w}_W" for w in WHEELS]].sum(axis=1)),
        peak_bus_power_W=peak(df["bus_power_W"]),
        peak_engine_power_W=peak(df["engine_power_W"]),
        mean_engine_power_W=float(np.trapezoid(df["engine_power_W"], df["time_s"])
                                  / max(df["time_s"].iloc[-1] - df["time_s"].iloc[0], 1e-12)),
        slip_energy_J=float(df["E_slip_J"].iloc[-1]),
        shortfall_energy_J=float(df["E_shortfall_J"].iloc[-1]),
        max_shortfall_W=float(df["shortfall_W"].max()),
        duration_s=float(df["time_s"].iloc[-1] - df["time_s"].iloc[0]),
        energy_balance_error=bal.relative_error,
        energy_terms_J={"electrical_in": bal.electrical_in_J, **bal.sinks_J},
        **(_shovel_figures(df, shovel_phases[0]) if shovel_phases else {}),
    )
