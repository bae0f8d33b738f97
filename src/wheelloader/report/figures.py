"""The project report's figures (matplotlib, PNG): plots of numbers the stages computed.

Each function takes plain numbers (SI, as the stages store them), converts to the report's
units on the axes only (kN, kW, MPa, degrees) and writes one PNG; none computes anything the
stages did not.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "fnum",
    "calibration_history",
    "calibrated_set",
    "density_iterations",
    "force_by_class",
    "force_curves",
    "pressure_curves",
    "cosim_panels",
    "table3_bars",
]


def fnum(v: Any) -> float:
    """A stored number as float: NaN for None, "nan" strings and anything not a number."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    _plt().close(fig)
    return path


def calibration_history(
    angles: Sequence[float], target: float, tolerance: float, path: Path, scatter: float | None = None
) -> Path:
    """Repose angle [deg] of every DEM run in order, the measured angle and its tolerance band."""
    plt = _plt()
    a = np.array([fnum(v) for v in angles])
    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    ax.axhspan(
        target - tolerance, target + tolerance, color="C2", alpha=0.2, label=f"target +/- {tolerance:g} deg"
    )
    ax.axhline(target, color="C2", lw=1.2)
    idx = np.arange(1, len(a) + 1)
    if scatter:
        ax.errorbar(
            idx,
            a,
            yerr=scatter,
            fmt="o",
            color="C0",
            capsize=3,
            label=f"DEM run (+/- {scatter:g} deg seed scatter)",
        )
    else:
        ax.plot(idx, a, "o", color="C0", label="DEM run")
    ax.set_xlabel("DEM run")
    ax.set_ylabel("angle of repose [deg]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def calibrated_set(
    runs: Sequence[Mapping[str, float]],
    best: Mapping[str, float],
    ranges: Mapping[str, Sequence[float]],
    bounds: Mapping[str, Sequence[float]],
    path: Path,
) -> Path:
    """The runs in the (static friction, rolling friction) plane coloured by their repose angle
    [deg], the calibrated point and the consistent set's ranges (a box)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    xs = [fnum(r.get("static_friction")) for r in runs]
    ys = [fnum(r.get("rolling_friction")) for r in runs]
    cs = [fnum(r.get("repose_angle_deg")) for r in runs]
    if xs:
        sc = ax.scatter(xs, ys, c=cs, cmap="viridis", s=36, label="DEM runs")
        fig.colorbar(sc, ax=ax, label="angle of repose [deg]")
    if "static_friction" in ranges and "rolling_friction" in ranges:
        (x0, x1), (y0, y1) = ([fnum(v) for v in ranges[k]] for k in ("static_friction", "rolling_friction"))
    else:
        x0 = x1 = y0 = y1 = math.nan
    if all(math.isfinite(v) for v in (x0, x1, y0, y1)):
        ax.add_patch(
            plt.Rectangle(
                (x0, y0), x1 - x0, y1 - y0, fill=False, ls="--", color="C3", label="consistent ranges"
            )
        )
    ax.plot(
        [fnum(best.get("static_friction"))],
        [fnum(best.get("rolling_friction"))],
        "r*",
        ms=14,
        label="calibrated",
    )
    if "static_friction" in bounds:
        ax.set_xlim(*bounds["static_friction"])
    if "rolling_friction" in bounds:
        ax.set_ylim(*bounds["rolling_friction"])
    ax.set_xlabel("static friction [-]")
    ax.set_ylabel("rolling friction [-]")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def density_iterations(iterations: Sequence[Mapping[str, float]], target: float, path: Path) -> Path:
    """Bulk density [kg/m^3] of each test of the density calibration against the measured one."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 3.0))
    b = [fnum(i["bulk_density_kg_m3"]) for i in iterations]
    ax.plot(range(1, len(b) + 1), b, "o-", label="DEM bulk-density test")
    ax.axhspan(0.99 * target, 1.01 * target, color="C2", alpha=0.2, label="measured +/- 1 %")
    ax.set_xlabel("iteration")
    ax.set_ylabel("bulk density [kg/m^3]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def force_by_class(rows: Sequence[Mapping[str, Any]], path: Path, scatter: float = 0.025) -> Path:
    """Peak shovel force [kN] per class: DEM (with its run-to-run scatter as error bar), Eq. 1
    with the paper's K, Eq. 1 refitted, the analytic model and the measured values."""
    plt = _plt()
    names = [r["class"] for r in rows]
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(6.6, 3.8))
    dem = np.array([fnum(r["dem_force_N"]) for r in rows]) / 1e3
    ax.errorbar(x, dem, yerr=scatter * dem, fmt="o-", color="C0", capsize=4, label="DEM")
    for key, label, style in (
        ("empirical_paper_K_N", "Eq. 1, paper K", "s--"),
        ("empirical_refit_N", "Eq. 1, refitted", "^:"),
        ("analytic_N", "analytic F1-F5", "d-."),
    ):
        ax.plot(x, np.array([fnum(r[key]) for r in rows]) / 1e3, style, label=label)
    meas = np.array([fnum(r["measured_N"]) for r in rows]) / 1e3
    if np.any(np.isfinite(meas)):
        ax.plot(x, meas, "k*", ms=12, label="measured")
    ax.set_xticks(x, names)
    ax.set_yscale("log")
    ax.set_xlabel("loader class")
    ax.set_ylabel("peak shovel force [kN]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return _save(fig, path)


def force_curves(curves: Mapping[str, Mapping[str, Sequence[float]]], path: Path) -> Path:
    """Shovel force and lift/tilt cylinder forces [kN] against time of each class's DEM pass."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for i, (name, c) in enumerate(curves.items()):
        t = np.asarray(c["time_s"], float)
        colour = f"C{i}"
        axes[0].plot(t, np.asarray(c["shovel_force_N"], float) / 1e3, color=colour, label=name)
        axes[1].plot(t, np.asarray(c["lift_force_N"], float) / 1e3, color=colour, label=f"{name} lift")
        axes[1].plot(
            t, np.asarray(c["tilt_force_N"], float) / 1e3, color=colour, ls="--", label=f"{name} tilt"
        )
    axes[0].set_ylabel("shovel force [kN]")
    axes[1].set_ylabel("cylinder force [kN]")
    for ax in axes:
        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    return _save(fig, path)


def pressure_curves(series: Mapping[str, Sequence[float]], title: str, path: Path) -> Path:
    """Shovel force [kN] and lift/tilt cylinder pressures [MPa] against insertion depth [m] and
    time [s] of one DEM pass."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    t = np.asarray(series["time_s"], float)
    axes[0].plot(
        np.asarray(series["insertion_depth_m"], float), np.asarray(series["shovel_force_N"], float) / 1e3
    )
    axes[0].set_xlabel("insertion depth [m]")
    axes[0].set_ylabel("shovel force [kN]")
    axes[1].plot(t, np.asarray(series["lift_pressure_Pa"], float) / 1e6, label="lift cylinder")
    axes[1].plot(t, np.asarray(series["tilt_pressure_Pa"], float) / 1e6, label="tilt cylinder")
    axes[1].set_xlabel("time [s]")
    axes[1].set_ylabel("pressure [MPa]")
    axes[1].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=9)
    return _save(fig, path)


def cosim_panels(series: Mapping[str, Mapping[str, Any]], path: Path) -> Path:
    """Speed [m/s], front/rear slip [-], front/rear axle motor power [kW] and the pump motor's
    power [kW] against time, one colour per torque strategy."""
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for i, (name, s) in enumerate(series.items()):
        c = f"C{i}"
        t = np.asarray(s["time_s"], float)
        axes[0, 0].plot(t, s["speed_m_s"], color=c, label=name)
        axes[0, 1].plot(t, s["slip_front"], color=c, label=f"{name} front")
        axes[0, 1].plot(t, s["slip_rear"], color=c, ls="--", label=f"{name} rear")
        axes[1, 0].plot(t, np.asarray(s["front_motor_power_W"], float) / 1e3, color=c, label=f"{name} front")
        axes[1, 0].plot(
            t, np.asarray(s["rear_motor_power_W"], float) / 1e3, color=c, ls="--", label=f"{name} rear"
        )
        if "pump_time_s" in s:
            axes[1, 1].plot(s["pump_time_s"], np.asarray(s["pump_power_W"], float) / 1e3, color=c, label=name)
    for ax, label in zip(
        axes.flat, ("speed [m/s]", "slip [-]", "axle motor power [kW]", "pump motor power [kW]"), strict=True
    ):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    return _save(fig, path)


def table3_bars(ours: Mapping[str, float], paper: Mapping[str, float], path: Path) -> Path:
    """Table 3 as bars [kW]: the matched machine's peak powers beside the paper's."""
    plt = _plt()
    labels = list(ours)
    x = np.arange(len(labels))
    fig, ax = plt.subplots(figsize=(7, 3.4))
    ax.bar(x - 0.2, [fnum(ours[k]) / 1e3 for k in labels], 0.4, label="this project")
    ax.bar(x + 0.2, [fnum(paper.get(k)) / 1e3 for k in labels], 0.4, label="paper Table 3")
    ax.set_xticks(x, labels, fontsize=8)
    ax.set_ylabel("peak power [kW]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    return _save(fig, path)
