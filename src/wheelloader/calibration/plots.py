"""Plots of the calibration (matplotlib, Agg backend, PNG files).

* :func:`main_effects_plot` - the paper's main-effects plot: mean response at each
  level of each factor, one panel per factor, common y axis.
* :func:`interaction_plot` - the paper's interaction plot: for every pair (a, b) the
  mean response against a's level, one line per level of b (non-parallel lines =
  interaction).
* :func:`calibration_history_plot` - simulated angle of every DEM run against the run
  number, with the target band.
* :func:`consistent_set_plot` - pairwise scatter of the parameter sets consistent with
  the target(s).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .designs import ScreeningResult  # noqa: E402

__all__ = [
    "main_effects_plot",
    "interaction_plot",
    "calibration_history_plot",
    "consistent_set_plot",
    "curve_match_plot",
]


def _level_means(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    levels = np.unique(x)
    return levels, np.array([y[x == v].mean() for v in levels])


def _save(fig, path: str | Path) -> Path:
    """Lay out, write (PNG, 120 dpi, folders made) and close ``fig``; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main_effects_plot(
    result: ScreeningResult, path: str | Path, *, ylabel: str = "repose angle [deg]"
) -> Path:
    """Write the main-effects plot of a screening analysis to ``path`` (PNG)."""
    design, y = result.design, result.response
    k = len(design.factors)
    fig, axes = plt.subplots(1, k, figsize=(2.2 * k, 3.2), sharey=True, squeeze=False)
    for j, (ax, name) in enumerate(zip(axes[0], design.factors, strict=True)):
        lv, means = _level_means(design.values[:, j], y)
        ax.plot(lv, means, "o-", color="C0")
        ax.axhline(y.mean(), color="0.6", lw=0.8, ls="--")
        ax.set_title(f"{name}\n(effect {result.main_effects[name]:+.2f})", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.ticklabel_format(axis="x", style="sci", scilimits=(-2, 3))
    axes[0][0].set_ylabel(ylabel)
    fig.suptitle("Main effects", fontsize=10)
    return _save(fig, path)


def interaction_plot(
    result: ScreeningResult, path: str | Path, *, ylabel: str = "repose angle [deg]"
) -> Path:
    """Write the interaction plot (upper triangle of factor pairs) to ``path`` (PNG)."""
    design, y = result.design, result.response
    factorial = np.any(design.coded != 0, axis=1)
    k = len(design.factors)
    fig, axes = plt.subplots(k - 1, k - 1, figsize=(1.9 * (k - 1), 1.7 * (k - 1)), sharey=True, squeeze=False)
    for ax in axes.ravel():
        ax.set_visible(False)
    for a, b in itertools.combinations(range(k), 2):
        ax = axes[a][b - 1]
        ax.set_visible(True)
        xa, xb, yy = design.coded[factorial, a], design.coded[factorial, b], y[factorial]
        for level, style in ((-1.0, "o--"), (1.0, "s-")):
            sel = xb == level
            lv, means = _level_means(xa[sel], yy[sel])
            ax.plot(lv, means, style, ms=3, label=f"{design.factors[b]} {'low' if level < 0 else 'high'}")
        key = (design.factors[a], design.factors[b])
        effect = result.interactions.get(key, float("nan"))
        ax.set_title(f"{design.factors[a][:10]} x {design.factors[b][:10]}\n({effect:+.2f})", fontsize=6)
        ax.set_xticks([-1, 1], ["low", "high"], fontsize=6)
        ax.tick_params(labelsize=6)
    axes[0][0].set_ylabel(ylabel, fontsize=7)
    handles = [
        plt.Line2D([], [], ls="--", marker="o", color="C0"),
        plt.Line2D([], [], ls="-", marker="s", color="C1"),
    ]
    fig.legend(handles, ["second factor low", "second factor high"], loc="lower left", fontsize=8)
    fig.suptitle("Two-factor interactions (first factor on x, lines: second factor low/high)", fontsize=8)
    return _save(fig, path)


def calibration_history_plot(
    angles_deg: Sequence[float],
    target_deg: float,
    tolerance_deg: float,
    path: str | Path,
    *,
    initial_runs: int = 0,
    title: str = "Calibration runs",
) -> Path:
    """Simulated repose angle [deg] of every run against the run number, with the target band."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    a = np.asarray(angles_deg, dtype=float)
    n = np.arange(1, a.size + 1)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.axhspan(
        target_deg - tolerance_deg,
        target_deg + tolerance_deg,
        color="C2",
        alpha=0.2,
        label=f"target {target_deg:.1f} +/- {tolerance_deg:.1f} deg",
    )
    if initial_runs:
        ax.plot(n[:initial_runs], a[:initial_runs], "o", color="C0", label="initial design")
    ax.plot(n[initial_runs:], a[initial_runs:], "s", color="C1", label="sequential / verification")
    best = np.minimum.accumulate(np.abs(a - target_deg))
    ax2 = ax.twinx()
    ax2.plot(n, best, "k-", lw=1, label="best |error|")
    ax2.set_ylabel("best |error| [deg]")
    ax.set_xlabel("DEM run")
    ax.set_ylabel("repose angle [deg]")
    ax.set_title(title)
    ax.legend(fontsize=7, loc="lower right")
    return _save(fig, path)


def consistent_set_plot(
    samples: np.ndarray,
    names: Sequence[str],
    path: str | Path,
    *,
    runs: np.ndarray | None = None,
    best: np.ndarray | None = None,
    truth: np.ndarray | None = None,
) -> Path:
    """Pairwise scatter of the consistent parameter set (samples (n, k)), runs and best point."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    k = len(names)
    pairs = list(itertools.combinations(range(k), 2)) or [(0, 0)]
    fig, axes = plt.subplots(1, len(pairs), figsize=(3.2 * len(pairs), 3.0), squeeze=False)
    for ax, (i, j) in zip(axes[0], pairs, strict=True):
        if len(samples):
            ax.plot(samples[:, i], samples[:, j], ".", ms=2, color="C2", alpha=0.4, label="consistent")
        if runs is not None and len(runs):
            ax.plot(runs[:, i], runs[:, j], "x", color="0.3", ms=4, label="DEM runs")
        if best is not None:
            ax.plot(best[i], best[j], "*", color="C3", ms=12, label="calibrated")
        if truth is not None:
            ax.plot(truth[i], truth[j], "P", color="k", ms=9, label="truth")
        ax.set_xlabel(names[i])
        ax.set_ylabel(names[j])
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Parameter sets consistent with the target(s)", fontsize=9)
    return _save(fig, path)


def curve_match_plot(
    path: str | Path,
    simulated: dict[str, np.ndarray],
    measured: object | None = None,
    *,
    title: str = "",
    shovel_force: float | None = None,
) -> Path:
    """The calibrated run's cylinder forces against the measured curves (PNG, forces in kN).

    ``simulated`` holds ``curve_time_s`` [s] and ``curve_lift_force_N``,
    ``curve_tilt_force_N``, ``curve_shovel_force_N`` [N]; ``measured`` a
    :class:`~wheelloader.calibration.curves.MeasuredCurves` (mean and a band of two standard
    deviations of the repeats), or None with ``shovel_force`` [N] the measured peak shovel force.
    """
    t = np.asarray(simulated["curve_time_s"])
    panels = ("lift", "tilt", "shovel")
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.4), squeeze=False)
    for ax, name in zip(axes[0], panels, strict=True):
        ax.plot(t, np.asarray(simulated[f"curve_{name}_force_N"]) / 1e3, color="C0", label="DEM, calibrated")
        if measured is not None and name != "shovel":
            mt = np.asarray(measured.time)
            mean = np.asarray(getattr(measured, f"{name}_force")) / 1e3
            sd = np.asarray(getattr(measured, f"{name}_force_std")) / 1e3
            ax.plot(mt, mean, color="k", lw=1.0, label=f"measured (mean of {measured.repeats})")
            if np.any(sd > 0):
                ax.fill_between(mt, mean - 2 * sd, mean + 2 * sd, color="0.7", alpha=0.5, label="+-2 sd")
        if name == "shovel" and shovel_force is not None:
            ax.axhline(shovel_force / 1e3, color="k", ls="--", lw=1.0, label="measured peak")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{name} {'cylinder ' if name != 'shovel' else ''}force [kN]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    if title:
        fig.suptitle(title, fontsize=9)
    return _save(fig, path)
