"""The drivetrain stage of the end-to-end demo."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..results import Result
from .matching import PAPER_TABLE3, MatchRequirements, match_power, max_feasible_shovel_force
from .plots import plot_efficiency_map, plot_pareto, plot_run, plot_strategies, plot_traction
from .reports import shovel_report, strategy_comparison
from .scenarios import ShovelForce
from .vehicle import load_vehicle

__all__ = ["PowerDemoResult", "demo_stage"]


@dataclass(frozen=True)
class PowerDemoResult(Result):
    """What the drivetrain stage of the demo found (SI).

    ``table3``: per condition (no_load, full_load) the model's total and per-motor peak powers
    [W] and front torque share [-] beside the paper's; ``paper_table3``: the paper's Table 3 and
    field-test values; ``ratings``, ``shares``, ``pareto``: as :class:`~.matching.MatchResult`;
    ``shovel``: the shovel run's report (:func:`~.reports.shovel_report`); the peak shovel force
    simulated and the largest the tyres can take [N]; ``notes``; ``strategies``: the shovel run
    per torque strategy; ``files`` written; ``runtime_s`` [s].
    """

    table3: dict
    paper_table3: dict
    ratings: dict
    shares: dict
    shovel: dict
    shovel_force_peak_N: float
    max_feasible_shovel_force_N: float
    notes: tuple[str, ...]
    strategies: dict
    pareto: list
    files: tuple[str, ...]
    runtime_s: float


def demo_stage(out_dir: Path, quick: bool = False, shovel_force_N: float | None = None) -> PowerDemoResult:
    """Match the 35 t EWL's motors and write plots and the Table-3 comparison under ``out_dir/power/``.

    Runs first-gear acceleration with no load and full load, the shovel scenario against
    the peak shovel force ``shovel_force_N`` [N] (default: the empirical Eq. (1) for the
    35 t bucket; a given value rescales that force-vs-insertion profile), the four
    torque strategies side by side, and :func:`~.matching.match_power`. Returns the
    model's Table 3 [W] next to the paper's; ``summary.json`` holds its ``to_dict()``.
    """
    t_start = time.perf_counter()
    out = Path(out_dir) / "power"
    out.mkdir(parents=True, exist_ok=True)
    vehicle = load_vehicle("35t")
    force = ShovelForce.empirical(vehicle)
    if shovel_force_N is not None:
        force = force.scaled_to_peak(float(shovel_force_N))
    dt = 0.1 if quick else 0.05
    notes = []
    sizing_force = force
    limit = max_feasible_shovel_force(vehicle)
    if force.peak > limit:
        # no rating can push this bucket in: say so, size for the largest force the tyres can take,
        # and still simulate the given force (it shows the stall)
        notes.append(f"shovel force {force.peak / 1e3:.0f} kN exceeds what the tyres can transmit "
                     f"({limit / 1e3:.0f} kN at the allowed slip): motors sized for "
                     f"{0.99 * limit / 1e3:.0f} kN")
        sizing_force = force.scaled_to_peak(0.99 * limit)
    try:
        result = match_power(vehicle, MatchRequirements(shovel_force=sizing_force.peak), dt=dt,
                             pareto=not quick, shovel_force=sizing_force)
    except InputError as exc:      # e.g. a gradeability the ground cannot give
        raise InputError(f"drivetrain demo: {exc}") from None
    matched = result.vehicle
    strategies = strategy_comparison(matched, force, dt=0.1 if quick else 0.02)
    shovel_given = result.runs["shovel"]
    if sizing_force is not force:
        from .dynamics import simulate
        from .scenarios import shovel
        from .strategies import Strategy

        shovel_given = simulate(matched, shovel(matched, force),
                                Strategy("fixed", front_share=result.ratings["shovel_front_share"]),
                                dt=0.05 if quick else 0.02)
    files = [
        plot_run(result.runs["no_load"], out / "accelerate_no_load.png", "first-gear acceleration, no load"),
        plot_run(result.runs["full_load"], out / "accelerate_full_load.png",
                 "first-gear acceleration, full load (35 t)"),
        plot_traction(result.runs["full_load"], out / "traction_full_load.png"),
        plot_traction(shovel_given, out / "traction_shovel.png"),
        plot_strategies(strategies, out / "shovel_strategies.png"),
        plot_efficiency_map(matched.front_motor, out / "efficiency_front_motor.png", "matched front motor"),
        plot_efficiency_map(matched.rear_motor, out / "efficiency_rear_motor.png", "matched rear motor"),
    ]
    if result.pareto:
        files.append(plot_pareto(result.pareto, out / "pareto.png"))
    rows = ["condition,total_kW,front_motor_kW,rear_motor_kW,front_torque_share,paper_total_kW,"
            "paper_front_motor_kW,paper_rear_motor_kW"]
    table3 = {}
    for cond in ("no_load", "full_load"):
        row = result.table3[cond]
        paper = PAPER_TABLE3[cond]
        table3[cond] = {"total_W": row["total_W"], "front_motor_W": row["front_motor_W"]["left"],
                        "rear_motor_W": row["rear_motor_W"]["left"],
                        "front_torque_share": row["front_torque_share"],
                        "paper_total_W": paper["total_W"], "paper_front_motor_W": paper["front_motor_W"],
                        "paper_rear_motor_W": paper["rear_motor_W"]}
        rows.append(f"{cond},{row['total_W'] / 1e3:.1f},{row['front_motor_W']['left'] / 1e3:.1f},"
                    f"{row['rear_motor_W']['left'] / 1e3:.1f},{row['front_torque_share']:.3f},"
                    f"{paper['total_W'] / 1e3:.0f},{paper['front_motor_W'] / 1e3:.0f},"
                    f"{paper['rear_motor_W'] / 1e3:.0f}")
    table_path = out / "table3.csv"
    table_path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    files.append(table_path)
    summary = PowerDemoResult(
        table3=table3,
        paper_table3=PAPER_TABLE3,
        ratings=result.ratings,
        shares=result.shares,
        shovel=shovel_report(shovel_given.attrs["summary"]),
        shovel_force_peak_N=force.peak,
        max_feasible_shovel_force_N=limit,
        notes=tuple(notes),
        strategies=strategies,
        pareto=result.pareto,
        files=tuple(str(f) for f in files),
        runtime_s=time.perf_counter() - t_start,
    )
    (out / "summary.json").write_text(json.dumps(summary.to_dict(), indent=2), encoding="utf-8")
    return summary
