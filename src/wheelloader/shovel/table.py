"""The shovel-force table of the loader classes (the paper's Table 2 form).

One calibrated material, the standard S1 pass of every class (:func:`~wheelloader.shovel.standard_pass`,
insertion L = k L1) in its default pile (:func:`~wheelloader.shovel.default_pile_spec`, a
periodic slice), run as one resumable sweep (:func:`~wheelloader.calibration.sweeps.run_sweep`:
local processes or Dask; finished classes are never rerun). Per class the table sets beside
the DEM's peak shovel force:

* the empirical formula, Eq. 1-2 of the paper (F = 9.8 K L^1.25 B, L = k L1; Hou et al.,
  "Power matching of a large electric wheel loader", as restated in PAPER section 3) with
  the paper's 5 t calibration K = 4.7318, k = 1.013;
* the same formula with K and k refitted (:func:`wheelloader.empirical.calibrate`) to the
  measured rows the user gives (the bundled table holds only the 5 t row, 160 kN);
* the analytic bucket-force model (:mod:`wheelloader.shovel.force_model`: the paper's
  section 4 decomposition on the fundamental earthmoving equation), with the pile's bulk
  density and face angle and the material's bucket friction;
* the measured force where given, and the errors.

Forces in N, lengths in m (kN only in the printed table and the plots).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..results import Result

__all__ = [
    "ClassTable",
    "TableRow",
    "class_table",
    "check_classes",
    "check_scale",
    "table_jobs",
    "table_plots",
    "write_table",
    "PAPER_K",
    "PAPER_K_DEPTH",
    "TABLE_COLUMNS",
]

#: the paper's 5 t calibration of Eq. 1-2 (PAPER section 3): K and k
PAPER_K = 4.7318
PAPER_K_DEPTH = 1.013

#: CSV columns of the table (SI)
TABLE_COLUMNS = (
    "class",
    "bucket_width_m",
    "bucket_depth_m",
    "insertion_depth_m",
    "dem_force_N",
    "dem_peak_insertion_m",
    "empirical_paper_K_N",
    "empirical_refit_N",
    "analytic_N",
    "measured_N",
    "dem_error",
    "empirical_paper_K_error",
    "empirical_refit_error",
    "analytic_vs_dem",
    "payload_kg",
    "fill_factor",
    "particles",
    "wall_time_s",
)


@dataclass(frozen=True)
class TableRow(Result):
    """One class of the table (forces [N], lengths [m]; errors as fractions, NaN if no measurement)."""

    machine: str
    bucket_width_m: float
    bucket_depth_m: float
    insertion_depth_m: float
    dem_force_N: float
    dem_peak_insertion_m: float
    empirical_paper_K_N: float
    empirical_refit_N: float
    analytic_N: float
    measured_N: float
    dem_error: float
    empirical_paper_K_error: float
    empirical_refit_error: float
    analytic_vs_dem: float
    payload_kg: float
    fill_factor: float
    particles: int
    wall_time_s: float
    analytic_shares: dict[str, float]


@dataclass(frozen=True)
class ClassTable(Result):
    """The table (:class:`TableRow` per class), the refitted K and k, the sweep's counts."""

    material: str
    scale: float
    rows: tuple[TableRow, ...]
    refit_K: float
    refit_k: float
    refit_source: str
    executed: int
    reused: int
    failed: dict[str, str]
    wall_s: float
    notes: tuple[str, ...]

    def frame(self):
        """The table as a pandas DataFrame (columns :data:`TABLE_COLUMNS`, SI)."""
        import pandas as pd

        rows = []
        for r in self.rows:
            d = r.to_dict()
            d["class"] = d.pop("machine")
            d.pop("analytic_shares", None)
            rows.append({c: d.get(c) for c in TABLE_COLUMNS})
        return pd.DataFrame(rows, columns=list(TABLE_COLUMNS))


def table_jobs(
    material: Any,
    classes: Sequence[str],
    *,
    scale: float = 5.0,
    window: float = 0.1,
) -> list[Any]:
    """One sweep job per class: the standard pass in the class's default pile (the job input of
    :func:`~wheelloader.calibration.mechanical.shovel_simulation`; the pile cache and threads are
    run settings, given to the runner, so they do not enter the job's key)."""
    from ..bucket import load_class
    from ..calibration.sweeps import Job
    from .pile import code_version, default_pile_spec

    base = material.model_dump(mode="json", exclude={"bucket_calibrated", "description"})
    jobs = []
    for name in classes:
        machine = load_class(name)
        params: dict[str, Any] = {
            "material": base,
            "machine": machine.name,
            "pile": default_pile_spec(machine, material, scale=scale).model_dump(mode="json"),
            "trajectory": None,
            "window": float(window),
            "code": code_version(),
        }
        jobs.append(Job(params, label=machine.name))
    return jobs


def check_classes(classes: Sequence[str]) -> list[str]:
    """The class names, stripped and deduplicated (InputError naming ``--classes`` otherwise)."""
    from ..bucket.catalog import CLASS_NAMES

    out: list[str] = []
    for c in classes:
        c = c.strip()
        if c not in CLASS_NAMES:
            raise InputError(
                field="--classes", value=c, allowed=f"classes of the catalog: {', '.join(CLASS_NAMES)}"
            )
        if c not in out:
            out.append(c)
    if not out:
        raise InputError(field="--classes", value="", allowed="at least one class")
    return out


def _num(res: Mapping[str, Any], key: str) -> float:
    """A stored result as float: NaN where it is missing or stored as None (a NaN result)."""
    v = res.get(key)
    return math.nan if v is None else float(v)


def check_scale(scale: float) -> float:
    """The coarse-graining factor [1] (InputError naming ``--scale`` unless in [1, 20])."""
    if not (math.isfinite(float(scale)) and 1.0 <= float(scale) <= 20.0):
        raise InputError(field="--scale", value=scale, allowed="1 to 20")
    return float(scale)


def _analytic(machine: Any, material: Any, res: Mapping[str, Any], depth: float, phi: float | None):
    """The analytic model's force [N] and shares at insertion ``depth`` [m], or NaN."""
    try:
        from . import force_model
    except ImportError:  # pragma: no cover - the module ships with the package
        return math.nan, {}
    params = force_model.material_parameters(material)
    rho = res.get("pile_bulk_density_kg_m3")
    face = res.get("pile_face_angle_deg")
    if rho is not None and math.isfinite(rho):
        params["bulk_density"] = float(rho)
    if face is not None and math.isfinite(face):
        params["face_angle_deg"] = float(face)
    height = res.get("pile_height_m")
    if height is not None and math.isfinite(height):
        params["pile_height"] = float(height)
    if phi is not None:
        params["friction_angle_deg"] = float(phi)
    b = force_model.bucket_force(machine, depth, **params)
    return b.shovel_force_N, dict(b.shares)


def _relative_error(v: float, ref: float) -> float:
    """``v / ref - 1``, NaN where either is NaN or ``ref`` is 0."""
    return v / ref - 1.0 if math.isfinite(v) and math.isfinite(ref) and ref != 0 else math.nan


def _table_row(
    name: str,
    material: Any,
    rec: Mapping[str, Any],
    res: Mapping[str, Any],
    models: tuple[Any, Any],
    measured_force: float,
    friction_angle_deg: float | None,
) -> TableRow:
    """The row of class ``name`` from its sweep record ``rec`` and results ``res`` (empty when
    the run failed), the (paper, refitted) empirical ``models`` and the measured force [N]."""
    from ..bucket import load_class
    from ..calibration.mechanical import FORCE_TARGET

    machine = load_class(name)
    B, L1 = machine.bucket_width, machine.bucket_depth
    depth = PAPER_K_DEPTH * L1
    dem = _num(res, FORCE_TARGET)
    emp, emp_re = (m.predict(B, L1) for m in models)
    ana, shares = (
        _analytic(machine, material, res, depth, friction_angle_deg) if math.isfinite(dem) else (math.nan, {})
    )
    return TableRow(
        machine=name,
        bucket_width_m=B,
        bucket_depth_m=L1,
        insertion_depth_m=depth,
        dem_force_N=dem,
        dem_peak_insertion_m=_num(res, "peak_insertion_depth_m"),
        empirical_paper_K_N=emp,
        empirical_refit_N=emp_re,
        analytic_N=ana,
        measured_N=measured_force,
        dem_error=_relative_error(dem, measured_force),
        empirical_paper_K_error=_relative_error(emp, measured_force),
        empirical_refit_error=_relative_error(emp_re, measured_force),
        analytic_vs_dem=_relative_error(ana, dem),
        payload_kg=_num(res, "payload_kg"),
        fill_factor=_num(res, "fill_factor"),
        particles=int(res.get("particles", 0) or 0),
        wall_time_s=float(rec.get("runtime_s", math.nan)) if rec else math.nan,
        analytic_shares=shares,
    )


def class_table(
    material: Any,
    classes: Sequence[str] | None = None,
    *,
    measured: Sequence[Any] | None = None,
    scale: float = 5.0,
    store: str | Path = "out/shovel-table/store",
    pile_cache: str | Path | None = None,
    workers: int | None = 1,
    scheduler: Any = None,
    threads: int | None = None,
    progress: bool = True,
    friction_angle_deg: float | None = None,
    simulator: Any = None,
) -> ClassTable:
    """Run the standard pass of every class in ``classes`` (default all seven) with ``material``
    and tabulate it (module doc). ``measured`` rows are :class:`wheelloader.empirical.Measurement`
    (loader names as the classes); ``scale`` the piles' coarse-graining factor; ``store`` the
    sweep store (rerun: finished classes are reused); ``friction_angle_deg`` [deg] the
    internal friction angle of the analytic model (default: the model's from the material);
    ``simulator`` replaces :func:`~wheelloader.calibration.mechanical.shovel_simulation`.
    """
    from ..calibration.mechanical import ShovelRunner
    from ..calibration.sweeps import ResultStore, run_sweep
    from ..empirical.model import EmpiricalModel, calibrate

    t0 = time.perf_counter()
    names = check_classes(classes or ("3t", "5t", "7t", "9t", "12t", "15t", "35t"))
    check_scale(scale)
    measured = list(measured or [])
    by_loader = {m.loader: m for m in measured}
    unknown = sorted(set(by_loader) - set(names))
    notes: list[str] = []
    if unknown:
        notes.append(
            f"measured rows not in the table's classes: {', '.join(unknown)} (used in the refit only)"
        )
    jobs = table_jobs(material, names, scale=scale)
    st = ResultStore(store)
    report = run_sweep(
        jobs,
        simulator or ShovelRunner(pile_cache, threads),
        st,
        workers=workers,
        scheduler=scheduler,
        progress=progress,
        description="shovel table",
    )
    paper = EmpiricalModel(k=PAPER_K_DEPTH, K=PAPER_K)
    if measured:
        with_depth = any(m.has_insertion_depth for m in measured)
        fit = calibrate(measured, k=None if with_depth else PAPER_K_DEPTH)
        refit, refit_source = fit.model, f"{len(measured)} measured row(s), k {fit.k_source}"
    else:
        refit, refit_source = paper, "no measured rows: the paper's K and k"
    rows = []
    failed: dict[str, str] = {}
    for name, job in zip(names, jobs, strict=True):
        rec = st.get(job.key) or {}
        res = rec.get("results", {}) if rec.get("status") == "ok" else {}
        if not res:
            failed[name] = rec.get("error", "not run")
        measured_force = by_loader[name].shovel_force if name in by_loader else math.nan
        rows.append(_table_row(name, material, rec, res, (paper, refit), measured_force, friction_angle_deg))
    if failed:
        notes.append("failed classes: " + "; ".join(f"{k}: {v}" for k, v in failed.items()))
    return ClassTable(
        material=str(material.name),
        scale=float(scale),
        rows=tuple(rows),
        refit_K=refit.K,
        refit_k=refit.k,
        refit_source=refit_source,
        executed=int(report.executed),
        reused=int(report.skipped),
        failed=failed,
        wall_s=time.perf_counter() - t0,
        notes=tuple(notes),
    )


def table_plots(table: ClassTable, out_dir: str | Path) -> dict[str, str]:
    """Force against class and against B L^1.25 (PNG, kN); returns the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    names = [r.machine for r in table.rows]
    x = np.arange(len(names))
    series = (
        ("DEM", "dem_force_N", "o-", "C0"),
        ("Eq. 1, paper K", "empirical_paper_K_N", "s--", "C1"),
        ("Eq. 1, refitted", "empirical_refit_N", "^:", "C2"),
        ("analytic F1-F5", "analytic_N", "d-.", "C3"),
    )
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for label, key, style, color in series:
        ax.plot(x, [getattr(r, key) / 1e3 for r in table.rows], style, color=color, label=label)
    meas = [r.measured_N / 1e3 for r in table.rows]
    if np.any(np.isfinite(meas)):
        ax.plot(x, meas, "k*", ms=11, label="measured")
    ax.set_xticks(x, names)
    ax.set_xlabel("loader class")
    ax.set_ylabel("peak shovel force [kN]")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title(f"{table.material}: shovel force by class (DEM at s = {table.scale:g})", fontsize=9)
    fig.tight_layout()
    p1 = out / "force_by_class.png"
    fig.savefig(p1, dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.5, 4))
    bl = np.array([r.bucket_width_m * r.insertion_depth_m**1.25 for r in table.rows])
    for label, key, style, color in series:
        ax.plot(bl, [getattr(r, key) / 1e3 for r in table.rows], style, color=color, label=label)
    if np.any(np.isfinite(meas)):
        ax.plot(bl, meas, "k*", ms=11, label="measured")
    for xi, n in zip(bl, names, strict=True):
        ax.annotate(n, (xi, 1.0), xycoords=("data", "axes fraction"), fontsize=7, ha="center", va="top")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("B L^1.25 [m^2.25]")
    ax.set_ylabel("peak shovel force [kN]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    p2 = out / "force_vs_BL125.png"
    fig.savefig(p2, dpi=120)
    plt.close(fig)
    return {"force_by_class": str(p1), "force_vs_BL125": str(p2)}


def write_table(table: ClassTable, out_dir: str | Path) -> dict[str, str]:
    """``table.csv`` (SI), ``table.json`` (every number) and the two plots under ``out_dir``."""
    import json

    from ..results import to_jsonable

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = {"csv": str(out / "table.csv"), "json": str(out / "table.json")}
    table.frame().to_csv(out / "table.csv", index=False)
    (out / "table.json").write_text(json.dumps(to_jsonable(table.to_dict()), indent=2))
    files.update(table_plots(table, out))
    return files
