"""Reports of the scenarios as printed by ``wheelloader power ... --json`` (SI inside,
engineering units only in keys that say so, e.g. ``_kW``)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .dynamics import simulate
from .matching import PAPER_TABLE3, MatchResult
from .scenarios import ShovelForce, accelerate, shovel, v_cycle
from .strategies import STRATEGY_NAMES, Strategy
from .summary import WHEELS, RunSummary, peak
from .vehicle import Vehicle

__all__ = ["accelerate_report", "shovel_report", "cycle_report", "strategy_comparison", "cycle_summary",
           "match_report"]

_NAMES = {"fl": "front_left", "fr": "front_right", "rl": "rear_left", "rr": "rear_right"}


def _per_motor(values: dict, scale: float = 1.0) -> dict:
    return {_NAMES[w]: values[w] * scale for w in WHEELS}


def accelerate_report(summary: RunSummary) -> dict:
    """Fields of ``wheelloader power accelerate --json`` from a run summary."""
    return {
        "front_torque_share": summary.front_torque_share,
        "peak_motor_power_kW": _per_motor(summary.peak_motor_power_W, 1e-3),
        "peak_motor_torque_Nm": _per_motor(summary.peak_motor_torque_Nm),
        "max_slip_front": summary.max_slip_front,
        "max_slip_rear": summary.max_slip_rear,
        "energy_balance_error": summary.energy_balance_error,
        "peak_tractive_force_kN": summary.peak_tractive_force_N * 1e-3,
        "peak_total_motor_power_kW": summary.peak_total_motor_power_W * 1e-3,
        "peak_engine_power_kW": summary.peak_engine_power_W * 1e-3,
    }


def shovel_report(summary: RunSummary) -> dict:
    """Fields of ``wheelloader power shovel --json`` from a run summary."""
    return {
        "max_slip_front": summary.shovel_max_slip_front,
        "max_slip_rear": summary.shovel_max_slip_rear,
        "slip_energy_J": summary.shovel_slip_energy_J,
        "stalled": summary.stalled,
        "insertion_m": summary.insertion_m,
        "target_insertion_m": summary.target_insertion_m,
        "insertion_time_s": summary.insertion_time_s,
        "peak_tractive_force_kN": summary.peak_tractive_force_N * 1e-3,
        "peak_shovel_force_kN": summary.peak_shovel_force_N * 1e-3,
        "front_torque_share_at_peak": summary.front_torque_share,
        "max_adhesion_use_front": summary.max_adhesion_use_front,
        "max_adhesion_use_rear": summary.max_adhesion_use_rear,
        "energy_balance_error": summary.energy_balance_error,
    }


def cycle_summary(df: pd.DataFrame, payload: float) -> dict:
    """Cycle time [s], energy per cycle and per tonne (genset electrical output), peak and mean
    power [W] of every motor (four wheel motors, pump) and of the engine."""
    t = df["time_s"].to_numpy()
    span = float(t[-1] - t[0])
    e_gen = float(df["E_generator_out_J"].iloc[-1])
    motors = {}
    for w in WHEELS:
        p = df[f"motor_mech_power_{w}_W"].to_numpy()
        motors[_NAMES[w]] = {"peak_W": peak(p), "mean_W": float(np.trapezoid(p, t) / span),
                             "mean_abs_W": float(np.trapezoid(np.abs(p), t) / span)}
    pump = df["pump_power_W"].to_numpy()
    eng = df["engine_power_W"].to_numpy()
    motors["pump"] = {"peak_W": float(pump.max()), "mean_W": float(np.trapezoid(pump, t) / span)}
    return {
        "cycle_time_s": span,
        "energy_per_cycle_J": e_gen,
        "energy_per_cycle_kWh": e_gen / 3.6e6,
        "energy_per_tonne_kWh": e_gen / 3.6e6 / (payload / 1000.0),
        "engine": {"peak_W": peak(eng), "mean_W": float(np.trapezoid(eng, t) / span)},
        "motors": motors,
        "traction_energy_J": float(df["E_dc_traction_J"].iloc[-1]),
        "pump_energy_J": float(df["E_pump_J"].iloc[-1]),
        "braking_resistor_energy_J": float(df["E_resistor_J"].iloc[-1]),
        "slip_energy_J": float(df["E_slip_J"].iloc[-1]),
        "shortfall_energy_J": float(df["E_shortfall_J"].iloc[-1]),
        "phases": [{"name": p["name"], "duration_s": p["duration_s"]} for p in df.attrs["phases"]],
    }


def cycle_report(vehicle: Vehicle, strategy: Strategy | str = "load", force: ShovelForce | None = None,
                 dt: float = 0.05) -> tuple[dict, pd.DataFrame]:
    """Run the V-cycle; returns (fields of ``wheelloader power cycle --json``, time history)."""
    df = simulate(vehicle, v_cycle(vehicle, force), strategy, dt=dt)
    s = cycle_summary(df, vehicle.rated_payload)
    s["stalled"] = df.attrs["summary"].stalled
    s["energy_balance_error"] = df.attrs["summary"].energy_balance_error
    return s, df


def strategy_comparison(vehicle: Vehicle, force: ShovelForce | None = None, fill: bool = True,
                        front_share: float = 0.7, dt: float = 0.02,
                        ground: str | None = None) -> dict[str, dict]:
    """The shovel scenario for every strategy side by side: {name: shovel_report fields}."""
    out = {}
    for name in STRATEGY_NAMES:
        strat = Strategy(name, front_share=front_share)
        df = simulate(vehicle, shovel(vehicle, force, fill=fill, ground=ground), strat, dt=dt)
        out[strat.display_name] = shovel_report(df.attrs["summary"])
    return out


def run_accelerate(vehicle: Vehicle, load: str, strategy: Strategy | str = "load",
                   dt: float = 0.05) -> tuple[dict, pd.DataFrame]:
    """Accelerate scenario: (report fields, time history)."""
    df = simulate(vehicle, accelerate(vehicle, load), strategy, dt=dt)
    return accelerate_report(df.attrs["summary"]), df


def match_report(result: MatchResult) -> dict:
    """Fields of ``wheelloader power match --json``: per condition the total and each front and
    rear motor's peak power [kW] and the front torque share [-] (Table 3 form), the ratings,
    shares, shovel run, requirements and Pareto points (SI), and the paper's Table 3 [kW]."""
    table = {}
    for cond in ("no_load", "full_load"):
        row = result.table3[cond]
        table[cond] = {"total_kW": row["total_W"] / 1e3,
                       "front_motor_kW": {k: v / 1e3 for k, v in row["front_motor_W"].items()},
                       "rear_motor_kW": {k: v / 1e3 for k, v in row["rear_motor_W"].items()},
                       "front_torque_share": row["front_torque_share"]}
    paper = {cond: {"total_kW": PAPER_TABLE3[cond]["total_W"] / 1e3,
                    "front_motor_kW": PAPER_TABLE3[cond]["front_motor_W"] / 1e3,
                    "rear_motor_kW": PAPER_TABLE3[cond]["rear_motor_W"] / 1e3}
             for cond in ("no_load", "full_load")}
    return {**table, "ratings": result.ratings, "shares": result.shares, "shovel": result.shovel,
            "requirements": result.requirements, "pareto": result.pareto, "paper_table3_kW": paper}
