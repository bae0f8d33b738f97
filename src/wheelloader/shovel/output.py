"""Files of a shoveling pass: summary JSON, time series as CSV and Parquet, plots (SI in the
files; kN, MPa and t only on the plot axes)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..results import to_jsonable
from .simulate import SERIES_COLUMNS, ShovelResult

__all__ = ["write_outputs", "plot_pass", "plot_snapshot"]


def write_outputs(result: ShovelResult, out_dir: str | Path) -> dict[str, str]:
    """Write ``summary.json``, ``timeseries.csv``, ``timeseries.parquet``, ``pile.json`` and the
    plots into ``out_dir``; returns name -> path. Files are written whole (temporary name, then
    renamed), so an interrupted run leaves none half-written."""
    import pandas as pd

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: dict[str, str] = {}
    frame = pd.DataFrame({k: np.asarray(result.series[k]) for k in SERIES_COLUMNS})
    for name, writer in (
        ("timeseries.csv", lambda p: frame.to_csv(p, index=False, float_format="%.9g")),
        ("timeseries.parquet", lambda p: frame.to_parquet(p, index=False)),
    ):
        tmp = out / (name + ".part")
        writer(tmp)
        tmp.replace(out / name)
        paths[name] = str(out / name)
    for name, data in (
        ("summary.json", result.summary.to_dict()),
        ("pile.json", result.pile.to_dict()),
        ("trajectory.json", {**result.trajectory.to_dict(), **result.path.to_dict()}),
    ):
        tmp = out / (name + ".part")
        tmp.write_text(json.dumps(to_jsonable(data), indent=2), encoding="utf-8")
        tmp.replace(out / name)
        paths[name] = str(out / name)
    paths.update(plot_pass(result, out))
    paths["snapshot.png"] = plot_snapshot(result, out / "snapshot.png")
    return paths


def plot_pass(result: ShovelResult, out_dir: Path) -> dict[str, str]:
    """Force and cylinder pressures against time and against insertion depth, payload against
    time (PNG files in ``out_dir``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = result.series
    t = s["time_s"]
    paths = {}
    for xkey, xlabel, name in (
        ("time_s", "time [s]", "force_time.png"),
        ("insertion_depth_m", "insertion depth [m]", "force_depth.png"),
    ):
        x = s[xkey]
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
        a1.plot(x, s["shovel_force_raw_N"] / 1e3, color="0.75", lw=0.6, label="shovel force (raw sensor)")
        a1.plot(
            x,
            s["shovel_force_N"] / 1e3,
            color="C0",
            lw=1.6,
            label=f"shovel force ({result.summary.window_s:g} s average)",
        )
        a1.plot(x, s["vertical_force_N"] / 1e3, color="C1", lw=1.2, label="vertical force (up +)")
        if np.any(s["side_plate_force_N"]):
            a1.plot(x, s["side_plate_force_N"] / 1e3, color="C2", lw=1.0, ls="--", label="side plates' share")
        a1.set_ylabel("force [kN]")
        a1.legend(fontsize=8)
        a1.grid(alpha=0.3)
        a2.plot(x, s["lift_pressure_Pa"] / 1e6, color="C3", label="lift cylinder")
        a2.plot(x, s["tilt_pressure_Pa"] / 1e6, color="C4", label="tilt cylinder")
        a2.set_ylabel("pressure [MPa]")
        a2.set_xlabel(xlabel)
        a2.legend(fontsize=8)
        a2.grid(alpha=0.3)
        sm = result.summary
        fig.suptitle(
            f"{sm.machine} bucket in the pile ({sm.mode}, scale {sm.scale:g}): peak "
            f"{sm.peak_shovel_force_N / 1e3:.0f} kN at {sm.peak_insertion_depth_m:.2f} m"
        )
        fig.tight_layout()
        fig.savefig(out_dir / name, dpi=120)
        plt.close(fig)
        paths[name] = str(out_dir / name)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t, s["payload_kg"] / 1e3, color="C5")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("payload [t]")
    ax.grid(alpha=0.3)
    ax.set_title(
        f"payload {result.summary.payload_kg / 1e3:.2f} t, fill factor {result.summary.fill_factor:.2f}"
    )
    fig.tight_layout()
    fig.savefig(out_dir / "payload.png", dpi=120)
    plt.close(fig)
    paths["payload.png"] = str(out_dir / "payload.png")
    return paths


def plot_snapshot(result: ShovelResult, path: Path) -> str:
    """Side view (x-z) of the particles and the bucket section at the end of the pass."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection

    pos, rad = result.final_positions, result.final_radii
    fig, ax = plt.subplots(figsize=(9, 4.5))
    order = np.argsort(pos[:, 1])
    col = EllipseCollection(
        2 * rad[order],
        2 * rad[order],
        np.zeros(len(order)),
        units="xy",
        offsets=pos[order][:, [0, 2]],
        offset_transform=ax.transData,
        array=pos[order, 1],
        cmap="copper",
        alpha=0.8,
        linewidths=0,
    )
    ax.add_collection(col)
    out = result.bucket_outline
    ax.fill(out[:, 0], out[:, 1], color="C0", alpha=0.9, label="bucket section")
    ax.axhline(0.0, color="k", lw=1)
    ax.set_xlim(min(out[:, 0].min(), pos[:, 0].min()) - 0.1, pos[:, 0].max() + 0.1)
    ax.set_ylim(-0.05, max(out[:, 1].max(), pos[:, 2].max()) + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    sm = result.summary
    ax.set_title(f"{sm.machine}: end of the pass ({sm.simulated_time_s:.2f} s), colour = y across the width")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return str(path)


def summary_rows(result: Any) -> list[list[Any]]:
    """The summary table of ``wheelloader shovel simulate`` (report units: kN, t, MPa)."""
    s = result.summary
    return [
        ["peak shovel force [kN]", s.peak_shovel_force_N / 1e3],
        ["  at insertion depth [m]", s.peak_insertion_depth_m],
        ["  at time [s]", s.peak_time_s],
        ["peak vertical force [kN]", s.peak_vertical_force_N / 1e3],
        ["peak hinge torque [kN m]", s.peak_hinge_torque_Nm / 1e3],
        ["payload [t]", s.payload_kg / 1e3],
        ["fill factor (ISO 7546 heaped)", s.fill_factor],
        ["peak lift pressure [MPa]", s.peak_lift_pressure_Pa / 1e6],
        ["peak tilt pressure [MPa]", s.peak_tilt_pressure_Pa / 1e6],
        ["cylinder peak vs shovel-force peak [s]", s.cylinder_peak_lag_s],
        ["particles / spheres", f"{s.particles} / {s.spheres}"],
        ["DEM steps, dt [s]", f"{s.steps}, {s.dt_s:.3g}"],
        [
            "wall time [s] (pile build)",
            f"{s.wall_time_s:.1f} ({'cached' if s.pile_from_cache else f'{s.pile_wall_time_s:.1f}'})",
        ],
    ]
