"""End-to-end workflows behind the CLI: calibrate a material file, screen its factors.

They combine the virtual tests, the designs, the calibrators and the sweep store, and
write the files a user keeps: the calibrated material YAML, the table of all runs
(CSV and Parquet), and the PNG plots. The physics lives elsewhere; this is I/O and glue.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .calibrate import CalibrationResult, calibrate
from .material import BulkMaterial, CalibrationRecord, save_bulk_material

__all__ = [
    "calibrate_bulk_material",
    "check_calibration_request",
    "screen_material",
    "write_calibration_outputs",
    "calibration_record",
    "write_runs",
]


def calibration_record(result: CalibrationResult, method: str | None = None) -> CalibrationRecord:
    """The record a calibrated material file keeps of ``result`` (``method`` names it, default
    the calibrator's): targets, finite simulated outputs, runs, convergence, consistent ranges."""
    return CalibrationRecord(
        method=method or result.method,
        targets={t.name: t.value for t in result.targets},
        simulated={k: float(v) for k, v in result.simulated.items() if np.isfinite(v)},
        dem_runs=result.dem_runs,
        converged=result.converged,
        consistent_ranges={k: v for k, v in result.consistent_ranges.items() if np.all(np.isfinite(v))},
        note=result.note,
        tolerances={t.name: float(t.tolerance) for t in result.targets},
        bounds={k: (float(lo), float(hi)) for k, (lo, hi) in result.bounds.items()},
        runs=_finished_runs(result),
    )


def _finished_runs(result: CalibrationResult) -> list[dict[str, float]]:
    """The runs of ``result`` with finite factor values and outputs: factor and target columns."""
    cols = [*result.factors, *(t.name for t in result.targets)]
    runs = result.runs
    if runs is None or len(runs) == 0 or not all(c in runs for c in cols):
        return []
    table = runs[cols].to_numpy(dtype=float)
    return [dict(zip(cols, map(float, row), strict=True)) for row in table if np.all(np.isfinite(row))]


def write_runs(result: CalibrationResult, out_dir: Path) -> dict[str, str]:
    """Every run of ``result`` as ``runs.csv`` and ``runs.parquet`` under ``out_dir``; the paths."""
    result.runs.to_csv(out_dir / "runs.csv", index=False)
    result.runs.to_parquet(out_dir / "runs.parquet", index=False)
    return {"runs_csv": str(out_dir / "runs.csv"), "runs_parquet": str(out_dir / "runs.parquet")}


def write_calibration_outputs(
    cfg: BulkMaterial, result: CalibrationResult, out_dir: Path, *, truth: Mapping[str, float] | None = None
) -> dict[str, str]:
    """Write ``<name>-calibrated.yaml``, ``runs.csv``/``runs.parquet`` and the plots; return the paths."""
    from .plots import calibration_history_plot, consistent_set_plot

    out_dir.mkdir(parents=True, exist_ok=True)
    calibrated = cfg.with_factors(result.params).model_copy(update={"calibrated": calibration_record(result)})
    files = {"material": str(save_bulk_material(calibrated, out_dir / f"{cfg.name}-calibrated.yaml"))}
    files.update(write_runs(result, out_dir))
    runs = result.runs
    angle_target = next((t for t in result.targets if t.name == "repose_angle_deg"), None)
    if angle_target is not None and "repose_angle_deg" in runs:
        initial = int((runs["phase"].isin(["initial", "grid"])).sum())
        files["history_plot"] = str(
            calibration_history_plot(
                runs["repose_angle_deg"].to_numpy(dtype=float),
                angle_target.value,
                angle_target.tolerance,
                out_dir / "calibration_history.png",
                initial_runs=initial,
                title=f"{cfg.name}: {result.method} calibration",
            )
        )
    x = runs[result.factors].to_numpy(dtype=float)
    best = np.array([result.params[f] for f in result.factors])
    t = np.array([truth[f] for f in result.factors]) if truth else None
    files["consistent_set_plot"] = str(
        consistent_set_plot(
            result.consistent, result.factors, out_dir / "consistent_set.png", runs=x, best=best, truth=t
        )
    )
    return files


def check_calibration_request(
    method: str,
    repose_angle: float,
    tolerance: float,
    bulk_density: float | None = None,
    pedestal_angle: float | None = None,
    count: int | None = None,
) -> None:
    """InputError naming the field unless the calibration can start: ``method`` grid | bp | bayes,
    the measured angles [deg] in (0, 90) and ``tolerance`` [deg] > 0, ``bulk_density`` [kg/m^3] in
    (0, 25000), ``count`` >= 50 particles. Cheap: call it before any DEM run."""
    from ..errors import InputError
    from .calibrate import METHODS
    from .targets import make_targets

    if method not in METHODS:
        raise InputError(field="--method", value=method, allowed=f"one of {', '.join(METHODS)}")
    make_targets({"repose_angle_deg": repose_angle}, {"repose_angle_deg": tolerance})
    if bulk_density is not None:
        make_targets({"bulk_density_kg_m3": bulk_density})
    if pedestal_angle is not None:
        make_targets({"pedestal_angle_deg": pedestal_angle})
    check_count(count)


def check_count(count: int | None) -> None:
    """InputError unless ``count`` (particles per repose test) is None (the file's) or in the
    range of a material file's ``repose_test.count``, [50, 200000]."""
    from ..errors import InputError

    if count is not None and not 50 <= count <= 200_000:
        raise InputError(field="--count", value=count, allowed="50 to 200000 particles per repose test")


def calibrate_bulk_material(
    cfg: BulkMaterial,
    repose_angle: float,
    *,
    bulk_density: float | None = None,
    pedestal_angle: float | None = None,
    method: str = "bayes",
    budget: int | None = None,
    tolerance: float = 0.5,
    out_dir: str | Path = "out/calibration",
    seed: int = 0,
    count: int | None = None,
    workers: int | None = None,
    scheduler: Any = None,
    progress: bool = True,
    source: str | None = None,
    simulator: Callable[[dict], Mapping[str, Any]] | None = None,
) -> dict:
    """Paper steps 1 and 3: particle density from the bulk density, then the three coefficients
    from the repose angle [deg]. Returns the JSON summary the CLI prints (SI units, degrees)."""
    from .bulk_density import calibrate_particle_density
    from .repose import repose_simulation

    check_calibration_request(method, repose_angle, tolerance, bulk_density, pedestal_angle, count)
    out_dir = Path(out_dir)
    start = time.perf_counter()
    density_runs = 0
    density_history: list[dict] = []
    if bulk_density is not None:
        cfg, history = calibrate_particle_density(cfg, bulk_density, seed=seed, progress=progress)
        density_runs = len(history)
        density_history = [
            {"particle_density_kg_m3": h.particle_density_kg_m3, "bulk_density_kg_m3": h.bulk_density_kg_m3}
            for h in history
        ]
    fixed: dict[str, Any] = {"material": cfg.model_dump(mode="json", exclude={"calibrated"})}
    if count is not None:
        fixed["count"] = int(count)
    result = calibrate(
        simulator or repose_simulation,
        {"repose_angle_deg": repose_angle},
        method=method,
        bounds=cfg.calibration.bounds,
        budget=budget,
        tolerances={"repose_angle_deg": tolerance},
        fixed_params=fixed,
        seed=seed,
        store=out_dir / "store",
        workers=workers,
        scheduler=scheduler,
        progress=progress,
        seed_scatter=(
            {"repose_angle_deg": cfg.calibration.seed_scatter_deg}
            if cfg.calibration.seed_scatter_deg
            else None
        ),
        explore_runs=cfg.calibration.explore_runs if method == "bayes" else 0,
    )
    files = write_calibration_outputs(cfg, result, out_dir)
    summary = {
        "material": cfg.name,
        "source": source,
        "method": method,
        **{f: result.params[f] for f in result.factors},
        "particle_density_kg_m3": cfg.material.density_kg_m3,
        "repose_angle_deg": result.simulated.get("repose_angle_deg"),
        "target_repose_angle_deg": float(repose_angle),
        "pedestal_angle_deg": result.simulated.get("pedestal_angle_deg"),
        "target_pedestal_angle_deg": pedestal_angle,
        "tolerance_deg": float(tolerance),
        "converged": result.converged,
        "dem_runs": result.dem_runs,
        "density_dem_runs": density_runs,
        "target_bulk_density_kg_m3": bulk_density,
        "bulk_density_kg_m3": density_history[-1]["bulk_density_kg_m3"] if density_history else None,
        "density_iterations": density_history,
        "consistent_set": result.to_dict()["consistent_set"],
        "surrogate_error": result.surrogate_error,
        "note": result.note,
        "wall_s": time.perf_counter() - start,
        "files": files,
    }
    return summary


def screen_material(
    cfg: BulkMaterial,
    *,
    out_dir: str | Path = "out/screening",
    kind: str = "fractional",
    center_points: int = 3,
    seed: int = 0,
    count: int | None = None,
    workers: int | None = None,
    scheduler: Any = None,
    progress: bool = True,
    simulator: Callable[[dict], Mapping[str, Any]] | None = None,
) -> dict:
    """Paper step 2: six factors at 0.5x / 1.5x the file's values, effects on the repose angle, plots."""
    from .designs import analyse_screening, screening_design
    from .plots import interaction_plot, main_effects_plot
    from .repose import repose_simulation
    from .sweeps import Job, ResultStore, run_sweep

    check_count(count)
    out_dir = Path(out_dir)
    design = screening_design(cfg.factor_values(), kind=kind, center_points=center_points)
    fixed: dict[str, Any] = {"material": cfg.model_dump(mode="json", exclude={"calibrated"}), "seed": seed}
    if count is not None:
        fixed["count"] = int(count)
    jobs = [Job({**fixed, **run}, label="screening") for run in design.runs()]
    store = ResultStore(out_dir / "store")
    report = run_sweep(
        jobs,
        simulator or repose_simulation,
        store,
        workers=workers,
        scheduler=scheduler,
        progress=progress,
        description="screening",
    )
    angles = []
    for job in jobs:
        rec = store.get(job.key)
        angles.append(rec["results"]["repose_angle_deg"] if rec and rec["status"] == "ok" else np.nan)
    angles = np.asarray(angles, dtype=float)
    if not np.all(np.isfinite(angles)):
        from ..errors import SimulationError

        raise SimulationError(
            f"{int(np.sum(~np.isfinite(angles)))} screening runs failed; see {store.directory}"
        )
    result = analyse_screening(design, angles)
    files = {
        "main_effects_plot": str(main_effects_plot(result, out_dir / "main_effects.png")),
        "interaction_plot": str(interaction_plot(result, out_dir / "interactions.png")),
    }
    table = store.table()
    table.to_csv(out_dir / "screening_runs.csv", index=False)
    files["runs_csv"] = str(out_dir / "screening_runs.csv")
    return {**result.to_dict(), "runs": len(design), "sweep": report.to_dict(), "files": files}
