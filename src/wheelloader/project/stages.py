"""The stages of a project, each a thin call of one sub-package's public API.

Stages (in order; each names the upstream stages whose results it reads):

``density_calibration``    particle density from the measured bulk density
                           (:func:`wheelloader.calibration.calibrate_particle_density`; PAPER
                           section 5, step 1); only with a measured bulk density
``static_calibration``     restitution, static and rolling friction from the angle of repose
                           (:func:`wheelloader.calibration.workflow.calibrate_bulk_material`;
                           step 3; its DEM runs in a resumable sweep store)
``paper_screening``       the paper's six-factor screening on DEM repose tests (step 2;
                           :func:`wheelloader.calibration.workflow.screen_material`)
``paper_factorial``        the factors the screening picks (:func:`chosen_factors`), their full
                           factorial and the BP network's inverse (step 3 as the paper did it;
                           :func:`wheelloader.calibration.calibrate`, method ``bp``); with the two
                           above only when ``paper_calibration`` is asked for, beside the
                           Bayesian result (downstream stages take the Bayesian one)
``mechanical_calibration`` the particle-bucket interaction from measured cylinder curves or a
                           measured shovel force (:func:`wheelloader.calibration.calibrate_mechanical`;
                           steps 4-5); only with a ``mechanical`` section
``shovel_table``           the standard pass of each class beside Eq. 1
                           (:func:`wheelloader.shovel.table.class_table`)
``cosimulation``           the coupled pass of one class (:func:`wheelloader.shovel.cosim.run_strategies`)
``power_matching``         the four wheel motors (:func:`wheelloader.drivetrain.match_power`) against
                           the co-simulated pass's force (or the table's DEM peak, or Eq. 1)

A stage gets its :class:`StageContext` (output folders, workers, scheduler, seed) and the
results of the stages before it, and returns a JSON-ready dict (SI units). No physics here:
what a stage computes comes from the API it calls; it only picks inputs and keeps the numbers
the report shows. Every DEM run goes through a store in ``OUT/work`` (sweep stores, the pile
cache, the co-simulation's stored passes), so a stage computed again after an interruption or a
changed input reruns only DEM runs whose own inputs changed.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .schema import LoadedProject

__all__ = ["Stage", "StageContext", "STAGES", "stage_inputs", "chosen_factors"]

#: most points of a curve kept in a stage result (and so in the report's JSON)
MAX_CURVE_POINTS = 600


@dataclass
class StageContext:
    """What a stage may use: ``work`` (its folder under ``OUT/work``), ``pile_cache``,
    ``workers`` (local sweep processes, None = the cores), ``scheduler`` (Dask address or
    None), ``seed``, ``key`` (the stage's key) and ``watch`` (call it with sweep store folders
    and the number of DEM runs expected: the progress display counts their records)."""

    work: Path
    pile_cache: Path
    workers: int | None
    scheduler: str | None
    seed: int
    key: str
    watch: Callable[[list[Path], int | None, str], None] = field(default=lambda dirs, total, unit: None)

    @property
    def out(self) -> Path:
        """The project's output folder (``work`` is ``OUT/work/<stage>``)."""
        return self.work.parent.parent

    def keyed(self) -> Path:
        """A folder for this stage's key (``work/<key>``) whose ``store`` is the stage's shared
        sweep store (``work/store``, linked), so DEM runs are reused across keys."""
        folder = self.work / self.key
        folder.mkdir(parents=True, exist_ok=True)
        shared = self.work / "store"
        shared.mkdir(parents=True, exist_ok=True)
        link = folder / "store"
        if not link.exists():
            try:
                # relative, so the output folder may be moved
                os.symlink(Path("..") / "store", link, target_is_directory=True)
            except OSError:  # no symbolic links here: the store stays per key
                link.mkdir(exist_ok=True)
        return folder


@dataclass(frozen=True)
class Stage:
    """One stage: ``name``, ``title`` (for people), ``depends`` (upstream stage names whose
    results it reads), ``wanted`` (whether the project runs it), ``inputs`` (the JSON-ready
    inputs its key covers) and ``run`` (context, project, upstream results -> result)."""

    name: str
    title: str
    depends: tuple[str, ...]
    wanted: Callable[[LoadedProject], bool]
    inputs: Callable[[LoadedProject], dict[str, Any]]
    run: Callable[[StageContext, LoadedProject, Mapping[str, dict]], dict[str, Any]]


def _material_dump(material: Any) -> dict[str, Any]:
    return material.model_dump(mode="json")


def _material(lp: LoadedProject, up: Mapping[str, dict]) -> Any:
    """The most calibrated material the upstream stages give (else the project's file)."""
    from ..calibration.material import BulkMaterial

    for name in ("mechanical_calibration", "static_calibration", "density_calibration"):
        if name in up and "material" in up[name]:
            return BulkMaterial.model_validate(up[name]["material"])
    return lp.material


def _thin(*arrays: Any, n: int = MAX_CURVE_POINTS) -> list[list[float]]:
    """The arrays sampled at most ``n`` points (every k-th), as lists."""
    arrs = [np.asarray(a, dtype=float) for a in arrays]
    step = max(1, int(math.ceil(len(arrs[0]) / n)))
    return [a[::step].tolist() for a in arrs]


# ----------------------------------------------------------------------------- density
def _density_inputs(lp: LoadedProject) -> dict[str, Any]:
    return {
        "material": _material_dump(lp.material),
        "bulk_density_kg_m3": lp.project.material.bulk_density_kg_m3,
        "seed": lp.project.run.seed,
    }


def _density_run(ctx: StageContext, lp: LoadedProject, up: Mapping[str, dict]) -> dict[str, Any]:
    from ..calibration.bulk_density import calibrate_particle_density

    target = float(lp.project.material.bulk_density_kg_m3)
    ctx.watch([], None, "bulk-density tests")
    cfg, history = calibrate_particle_density(lp.material, target, seed=ctx.seed, progress=False)
    return {
        "material": _material_dump(cfg),
        "target_bulk_density_kg_m3": target,
        "particle_density_kg_m3": cfg.material.density_kg_m3,
        "bulk_density_kg_m3": history[-1].bulk_density_kg_m3,
        "dem_runs": len(history),
        "iterations": [
            {
                "particle_density_kg_m3": h.particle_density_kg_m3,
                "bulk_density_kg_m3": h.bulk_density_kg_m3,
                "solid_fraction": h.solid_fraction,
            }
            for h in history
        ],
    }


# ----------------------------------------------------------------------------- static calibration
def _static_budget(lp: LoadedProject) -> int:
    sc = lp.project.static_calibration
    if sc.method == "bayes":
        return sc.budget or 16
    levels = max(2, int(math.floor((sc.budget or 64) ** (1 / 3) + 1e-9)))
    return levels**3 + (1 if sc.method == "bp" else 0)


def _static_inputs(lp: LoadedProject) -> dict[str, Any]:
    p = lp.project
    return {
        "material": _material_dump(lp.material),
        "section": p.static_calibration.model_dump(mode="json"),
        "repose_angle_deg": p.material.repose_angle_deg,
        "pedestal_angle_deg": p.material.pedestal_angle_deg,
        "seed": p.run.seed,
    }


def _static_run(ctx: StageContext, lp: LoadedProject, up: Mapping[str, dict]) -> dict[str, Any]:
    from ..calibration.material import load_bulk_material
    from ..calibration.workflow import calibrate_bulk_material

    p = lp.project
    sc = p.static_calibration
    cfg = _material(lp, up)
    folder = ctx.keyed()
    ctx.watch([folder / "store"], _static_budget(lp), "repose tests")
    summary = calibrate_bulk_material(
        cfg,
        p.material.repose_angle_deg,
        pedestal_angle=p.material.pedestal_angle_deg,
        method=sc.method,
        budget=sc.budget,
        tolerance=sc.tolerance_deg,
        out_dir=folder,
        seed=ctx.seed,
        count=sc.count,
        workers=ctx.workers,
        scheduler=ctx.scheduler,
        progress=False,
        source=str(lp.path),
    )
    calibrated = load_bulk_material(summary["files"]["material"])
    runs = calibrated.calibrated.runs if calibrated.calibrated is not None else []
    return {
        "summary": summary,
        "material": _material_dump(calibrated),
        "runs": runs,
        "bounds": {k: list(v) for k, v in cfg.calibration.bounds.items()},
        "seed_scatter_deg": cfg.calibration.seed_scatter_deg,
    }


# ----------------------------------------------------------------------------- the paper's sequence
def _paper_count(lp: LoadedProject) -> int | None:
    return lp.project.paper_calibration.count or lp.project.static_calibration.count


def _screening_inputs(lp: LoadedProject) -> dict[str, Any]:
    sec = lp.project.paper_calibration
    return {
        "material": _material_dump(lp.material),
        "center_points": sec.center_points,
        "count": _paper_count(lp),
        "seed": lp.project.run.seed,
    }


def _density_only(lp: LoadedProject, up: Mapping[str, dict]) -> Any:
    """The material the paper's sequence starts from: after the density calibration only."""
    return _material(lp, {k: v for k, v in up.items() if k == "density_calibration"})


def _screening_run(ctx: StageContext, lp: LoadedProject, up: Mapping[str, dict]) -> dict[str, Any]:
    from ..calibration.workflow import screen_material

    sec = lp.project.paper_calibration
    folder = ctx.keyed()
    ctx.watch([folder / "store"], 32 + sec.center_points, "screening repose tests")
    summary = screen_material(
        _density_only(lp, up),
        out_dir=folder,
        kind="fractional",
        center_points=sec.center_points,
        seed=ctx.seed,
        count=_paper_count(lp),
        workers=ctx.workers,
        scheduler=ctx.scheduler,
        progress=False,
    )
    return {"summary": summary}


def chosen_factors(screening: Mapping[str, Any], n: int = 3) -> list[str]:
    """The calibration factors the screening picks: the ``n`` largest main effects on the repose
    angle (its ranking), leaving out the particle density, which the density calibration sets
    (PAPER section 5: the paper's screening found static and rolling friction dominant and took
    restitution third)."""
    return [f for f in screening["ranking"] if f != "particle_density"][:n]


def _factorial_inputs(lp: LoadedProject) -> dict[str, Any]:
    p = lp.project
    return {
        "levels": p.paper_calibration.levels,
        "count": _paper_count(lp),
        "repose_angle_deg": p.material.repose_angle_deg,
        "tolerance_deg": p.static_calibration.tolerance_deg,
        "seed": p.run.seed,
    }


def _factorial_run(ctx: StageContext, lp: LoadedProject, up: Mapping[str, dict]) -> dict[str, Any]:
    from ..calibration.calibrate import calibrate
    from ..calibration.designs import SCREENING_FACTORS
    from ..calibration.repose import repose_simulation

    p = lp.project
    cfg = _density_only(lp, up)
    factors = chosen_factors(up["paper_screening"]["summary"])
    base = cfg.factor_values()
    box = {}
    for f in factors:  # the file's search box where it has one, else the screening's levels
        if f in cfg.calibration.bounds:
            box[f] = tuple(float(v) for v in cfg.calibration.bounds[f])
        else:
            spec = SCREENING_FACTORS[f]
            box[f] = (spec.clip(0.5 * base[f]), spec.clip(1.5 * base[f]))
    fixed: dict[str, Any] = {"material": cfg.model_dump(mode="json", exclude={"calibrated"})}
    if _paper_count(lp) is not None:
        fixed["count"] = int(_paper_count(lp))
    folder = ctx.keyed()
    levels = p.paper_calibration.levels
    ctx.watch([folder / "store"], levels ** len(factors) + 1, "factorial repose tests")
    result = calibrate(
        repose_simulation,
        {"repose_angle_deg": p.material.repose_angle_deg},
        method="bp",
        levels=levels,
        bounds=box,
        tolerances={"repose_angle_deg": p.static_calibration.tolerance_deg},
        fixed_params=fixed,
        seed=ctx.seed,
        store=folder / "store",
        workers=ctx.workers,
        scheduler=ctx.scheduler,
        progress=False,
    )
    runs = result.runs
    cols = [c for c in (*factors, "repose_angle_deg", "phase") if c in runs]
    return {
        "factors": factors,
        "bounds": {k: list(v) for k, v in box.items()},
        "levels": levels,
        "result": result.to_dict(),
        "runs": runs[cols].to_dict(orient="records"),
    }


# ----------------------------------------------------------------------------- mechanical
def _mechanical_inputs(lp: LoadedProject) -> dict[str, Any]:
    mech = lp.project.mechanical
    return {
        "section": mech.model_dump(mode="json") if mech else None,
        "curves": lp.file_digests.get("mechanical.curves"),
        "seed": lp.project.run.seed,
    }


def _mechanical_run(ctx: StageContext, lp: LoadedProject, up: Mapping[str, dict]) -> dict[str, Any]:
    from ..calibration.material import load_bulk_material
    from ..calibration.mechanical import calibrate_mechanical

    mech = lp.project.mechanical
    assert mech is not None
    folder = ctx.keyed()
    total = (mech.budget or 12) if mech.method == "bayes" else 27 + (1 if mech.method == "bp" else 0)
    ctx.watch([folder / "store"], total, "shovel passes")
    summary = calibrate_mechanical(
        _material(lp, up),
        mech.machine_class,
        curves=lp.curves,
        shovel_force=mech.shovel_force_N,
        method=mech.method,
        budget=mech.budget,
        scale=mech.scale,
        out_dir=folder,
        pile_cache=ctx.pile_cache,
        seed=ctx.seed,
        workers=ctx.workers,
        scheduler=ctx.scheduler,
        progress=False,
    )
    calibrated = load_bulk_material(summary["files"]["material"])
    return {"summary": summary, "material": _material_dump(calibrated)}


# ----------------------------------------------------------------------------- table
def _table_inputs(lp: LoadedProject) -> dict[str, Any]:
    return {
        "section": lp.project.table.model_dump(mode="json"),
        "measured": lp.file_digests["table.measured"],
    }


def _table_run(ctx: StageContext, lp: LoadedProject, up: Mapping[str, dict]) -> dict[str, Any]:
    from ..calibration.sweeps import ResultStore
    from ..shovel.table import class_table, table_jobs

    sec = lp.project.table
    material = _material(lp, up)
    store = ctx.work / "store"
    ctx.watch([store], len(sec.classes), "class passes")
    table = class_table(
        material,
        sec.classes,
        measured=lp.measured,
        scale=sec.scale,
        store=store,
        pile_cache=ctx.pile_cache,
        workers=ctx.workers,
        scheduler=ctx.scheduler,
        progress=False,
    )
    st = ResultStore(store)
    curves: dict[str, dict[str, list[float]]] = {}
    for name, job in zip(sec.classes, table_jobs(material, sec.classes, scale=sec.scale), strict=True):
        arr = st.load_arrays(job.key)
        if "curve_time_s" in arr:
            t, f, lift, tilt = _thin(
                arr["curve_time_s"],
                arr["curve_shovel_force_N"],
                arr["curve_lift_force_N"],
                arr["curve_tilt_force_N"],
            )
            curves[name] = {"time_s": t, "shovel_force_N": f, "lift_force_N": lift, "tilt_force_N": tilt}
    return {
        "table": table.to_dict(),
        "columns": list(table.frame().columns),
        "frame": table.frame().to_dict(orient="records"),
        "curves": curves,
        "measured": [{"loader": m.loader, "shovel_force_N": m.shovel_force} for m in lp.measured],
    }


# ----------------------------------------------------------------------------- co-simulation
def _cosim_inputs(lp: LoadedProject) -> dict[str, Any]:
    co = lp.project.cosimulation
    return {"section": co.model_dump(mode="json"), "scale": co.scale or lp.project.table.scale}


def _cosim_run(ctx: StageContext, lp: LoadedProject, up: Mapping[str, dict]) -> dict[str, Any]:
    import pandas as pd

    from ..bucket import load_class
    from ..shovel.cosim import run_strategies

    co = lp.project.cosimulation
    folder = ctx.keyed()
    ctx.watch([], len(co.strategies), "coupled passes")
    summary = run_strategies(
        load_class(co.machine_class),
        _material(lp, up),
        list(co.strategies),
        folder,
        scale=co.scale or lp.project.table.scale,
        pile_cache=ctx.pile_cache,
        interval=co.interval_s,
        approach_speed=co.approach_speed_m_s,
        progress=False,
    )
    series: dict[str, Any] = {}
    for name in co.strategies:
        veh = pd.read_csv(folder / name / "vehicle.csv")
        t, v, sf, sr = _thin(
            veh["time_s"],
            veh["speed_m_s"],
            veh[["slip_fl", "slip_fr"]].max(axis=1),
            veh[["slip_rl", "slip_rr"]].max(axis=1),
        )
        pf, pr = _thin(
            veh["motor_mech_power_fl_W"] + veh["motor_mech_power_fr_W"],
            veh["motor_mech_power_rl_W"] + veh["motor_mech_power_rr_W"],
        )
        entry: dict[str, Any] = {
            "time_s": t,
            "speed_m_s": v,
            "slip_front": sf,
            "slip_rear": sr,
            "front_motor_power_W": pf,
            "rear_motor_power_W": pr,
        }
        ts = folder / name / "shovel" / "timeseries.csv"
        if ts.exists():
            sh = pd.read_csv(ts)
            cols = (
                "time_s",
                "insertion_depth_m",
                "shovel_force_N",
                "lift_force_N",
                "tilt_force_N",
                "lift_pressure_Pa",
                "tilt_pressure_Pa",
            )
            entry["pass"] = dict(zip(cols, _thin(*(sh[c] for c in cols)), strict=True))
        pump = folder / name / "pump.csv"
        if pump.exists():
            pu = pd.read_csv(pump)
            entry["pump_time_s"], entry["pump_power_W"] = _thin(pu["time_s"], pu["electrical_W"])
        series[name] = entry
    first = co.strategies[0]
    snap = folder / first / "shovel" / "snapshot.png"
    return {
        "summary": summary,
        "series": series,
        "class": co.machine_class,
        # relative to the output folder, which may be moved
        "shovel_folder": str((folder / first / "shovel").relative_to(ctx.out)),
        "snapshot_png": str(snap.relative_to(ctx.out)) if snap.exists() else None,
    }


# ----------------------------------------------------------------------------- power matching
def _power_inputs(lp: LoadedProject) -> dict[str, Any]:
    return {
        "vehicle": lp.vehicle.model_dump(mode="json"),
        "section": lp.project.drivetrain.model_dump(mode="json"),
    }


def _power_run(ctx: StageContext, lp: LoadedProject, up: Mapping[str, dict]) -> dict[str, Any]:
    from ..drivetrain import ShovelForce, match_power
    from ..drivetrain.matching import MatchRequirements

    dt = lp.project.drivetrain
    req = MatchRequirements(allowed_slip=dt.allowed_slip, insertion_speed=dt.insertion_speed_m_s)
    force = None
    source = "empirical Eq. 1 for the vehicle's bucket (no DEM pass of its class in this project)"
    co = up.get("cosimulation")
    table = up.get("shovel_table")
    if co and (ctx.out / co["shovel_folder"] / "timeseries.csv").exists():
        force = ShovelForce.from_shovel_result(ctx.out / co["shovel_folder"])
        source = f"the co-simulated DEM pass of the {co['class']} ({lp.project.cosimulation.strategies[0]})"
    elif table:
        row = next((r for r in table["frame"] if r["class"] == lp.project.cosimulation.machine_class), None)
        if row is not None and isinstance(row["dem_force_N"], float) and math.isfinite(row["dem_force_N"]):
            from dataclasses import replace

            req = replace(req, shovel_force=float(row["dem_force_N"]))
            source = f"the DEM peak of the {row['class']} in the shovel-force table"
    ctx.watch([], None, "")
    result = match_power(lp.vehicle, req, shovel_force=force)
    return {"match": result.to_dict(), "force_source": source}


def _has_bulk_density(lp: LoadedProject) -> bool:
    return (
        lp.wants("static_calibration") or lp.wants("paper_calibration")
    ) and lp.project.material.bulk_density_kg_m3 is not None


STAGES: tuple[Stage, ...] = (
    Stage("density_calibration", "density calibration", (), _has_bulk_density, _density_inputs, _density_run),
    Stage(
        "static_calibration",
        "static calibration",
        ("density_calibration",),
        lambda lp: lp.wants("static_calibration"),
        _static_inputs,
        _static_run,
    ),
    Stage(
        "paper_screening",
        "screening (paper)",
        ("density_calibration",),
        lambda lp: lp.wants("paper_calibration"),
        _screening_inputs,
        _screening_run,
    ),
    Stage(
        "paper_factorial",
        "factorial + BP (paper)",
        ("density_calibration", "paper_screening"),
        lambda lp: lp.wants("paper_calibration"),
        _factorial_inputs,
        _factorial_run,
    ),
    Stage(
        "mechanical_calibration",
        "mechanical calibration",
        ("density_calibration", "static_calibration"),
        lambda lp: lp.wants("mechanical_calibration"),
        _mechanical_inputs,
        _mechanical_run,
    ),
    Stage(
        "shovel_table",
        "shovel-force table",
        ("density_calibration", "static_calibration", "mechanical_calibration"),
        lambda lp: lp.wants("shovel_table"),
        _table_inputs,
        _table_run,
    ),
    Stage(
        "cosimulation",
        "co-simulation",
        ("density_calibration", "static_calibration", "mechanical_calibration"),
        lambda lp: lp.wants("cosimulation"),
        _cosim_inputs,
        _cosim_run,
    ),
    Stage(
        "power_matching",
        "power matching",
        ("cosimulation", "shovel_table"),
        lambda lp: lp.wants("power_matching"),
        _power_inputs,
        _power_run,
    ),
)
"""The stages in the order they run."""


def stage_inputs(lp: LoadedProject) -> dict[str, dict[str, Any]]:
    """The inputs of every wanted stage (what their keys cover besides the upstream results)."""
    return {s.name: s.inputs(lp) for s in STAGES if s.wanted(lp)}
