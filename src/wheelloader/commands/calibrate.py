"""``wheelloader calibrate``: virtual laboratory tests, screening and calibration of a bulk material.

Commands (all take ``--json``; quantities in the output are SI except angles in degrees):

* ``bulk MATERIAL.yaml --repose-angle DEG [--bulk-density KG_M3] [--method grid|bp|bayes]
  [--budget N] [--out DIR]`` - calibrate restitution, static and rolling friction (and the
  particle density when a bulk density is given), write the calibrated YAML, the run table
  and the plots under ``--out``.
* ``repose MATERIAL.yaml`` - one angle-of-repose test with the file's values.
* ``density MATERIAL.yaml`` - one bulk-density test.
* ``screen MATERIAL.yaml`` - six-factor screening (2^(6-1) + centre points), effects, plots.
* ``mechanical MATERIAL.yaml --class 5t (--measured CURVES.csv ... | --shovel-force-kn KN)
  [--method factorial|bp|bayes] [--budget N] [--out DIR]`` - fit the particle-bucket
  interaction (restitution, static and rolling friction against the bucket's steel) to a
  machine's measured cylinder-force curves (repeats averaged) or to its peak shovel force.

Sweeps run in local processes by default (``--workers``), or on Dask with
``--scheduler tcp://host:8786`` or ``--dask-cluster local``; finished runs are kept in
``DIR/store`` and reused when the command is repeated.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from ..outputs import check_output_dir
from ._common import check_scheduler, check_threads, print_json, print_table

app = typer.Typer(no_args_is_help=True, help="Calibrate a bulk material from site tests.")

_SCHED_HELP = "Dask scheduler address, e.g. tcp://host:8786 (default: local processes)."
# the sweep and output options the bulk and mechanical calibrations share
Scheduler = Annotated[str | None, typer.Option("--scheduler", help=_SCHED_HELP)]
DaskCluster = Annotated[str | None, typer.Option("--dask-cluster", help="'local': a Dask LocalCluster.")]
Progress = Annotated[bool, typer.Option("--progress/--no-progress", help="Progress bars.")]
JsonOut = Annotated[bool, typer.Option("--json", help="Print JSON.")]


def _scheduler(scheduler: str | None, dask_cluster: str | None):
    from ..errors import InputError

    if scheduler and dask_cluster:
        raise InputError(
            field="--scheduler/--dask-cluster", value=(scheduler, dask_cluster), allowed="give one"
        )
    if dask_cluster is not None:
        if dask_cluster != "local":
            raise InputError(field="--dask-cluster", value=dask_cluster, allowed="'local'")
        return "local"
    check_scheduler(scheduler)
    return scheduler


@app.command("bulk")
def bulk(
    material: Path = typer.Argument(..., help="Bulk-material YAML (see examples/materials/ore.yaml)."),
    repose_angle: float = typer.Option(
        ..., "--repose-angle", help="Measured angle of repose [deg], 0 < a < 90."
    ),
    bulk_density: float | None = typer.Option(None, "--bulk-density", help="Measured bulk density [kg/m^3]."),
    pedestal_angle: float | None = typer.Option(
        None, "--pedestal-angle", help="Second test: measured pedestal-pour angle [deg]; narrows the result."
    ),
    method: str = typer.Option("bayes", "--method", help="grid | bp | bayes."),
    budget: int | None = typer.Option(
        None, "--budget", help="Most repose-angle DEM runs (bayes default 16)."
    ),
    tolerance: float = typer.Option(0.5, "--tolerance", help="Accepted angle error [deg]."),
    out: Path = typer.Option(Path("out/calibration"), "--out", help="Output directory."),
    seed: int = typer.Option(0, "--seed", help="Seed of every DEM run and design."),
    count: int | None = typer.Option(
        None, "--count", help="Particles per repose test (default: the file's)."
    ),
    workers: int | None = typer.Option(None, "--workers", help="Local worker processes (default: cores)."),
    scheduler: Scheduler = None,
    dask_cluster: DaskCluster = None,
    progress: Progress = True,
    json_out: JsonOut = False,
) -> None:
    """Calibrate restitution, static and rolling friction (and particle density) to measured values."""
    from ..calibration.material import load_bulk_material
    from ..calibration.workflow import calibrate_bulk_material, check_calibration_request

    # every argument is checked before the material file is read and any DEM run starts
    check_calibration_request(method, repose_angle, tolerance, bulk_density, pedestal_angle, count)
    check_output_dir(out, "--out")
    cfg = load_bulk_material(material)
    options = {
        "bulk_density": bulk_density,
        "pedestal_angle": pedestal_angle,
        "method": method,
        "budget": budget,
        "tolerance": tolerance,
        "out_dir": out,
        "seed": seed,
        "count": count,
        "workers": workers,
        "scheduler": _scheduler(scheduler, dask_cluster),
        "progress": progress and not json_out,
        "source": str(material),
    }
    summary = calibrate_bulk_material(cfg, repose_angle, **options)
    _show(summary, json_out, f"calibrated {cfg.name} ({method})", [(k, summary[k]) for k in _BULK_ROWS])
    if not json_out:
        typer.echo(summary["note"])
        typer.echo(f"calibrated material: {summary['files']['material']}")


@app.command("mechanical")
def mechanical(
    material: Path = typer.Argument(..., help="Statically calibrated bulk-material YAML."),
    machine_class: str = typer.Option(..., "--class", help="Loader class of the measurement, e.g. 5t."),
    measured: list[Path] = typer.Option(
        None, "--measured", help="Measured shoveling curves CSV (repeat the option for repeats: averaged)."
    ),
    shovel_force_kn: float | None = typer.Option(
        None, "--shovel-force-kn", help="Measured peak shovel force (kN) when no curves are given."
    ),
    method: str = typer.Option("bayes", "--method", help="factorial | bp | bayes."),
    budget: int | None = typer.Option(None, "--budget", help="Most DEM runs (bayes only, default 12)."),
    particle_factor: list[str] = typer.Option(
        None, "--particle-factor", help="Also fit this particle-particle factor (repose-consistent range)."
    ),
    scale: float = typer.Option(
        5.0, "--scale", help="Coarse-graining factor s of the particle size (1 = as in the file)."
    ),
    out: Path = typer.Option(Path("out/mechanical"), "--out", help="Output directory."),
    pile_cache: Path | None = typer.Option(
        None, "--pile-cache", help="Pile cache folder (default OUT/pile-cache)."
    ),
    seed: int = typer.Option(0, "--seed", help="Seed of the design."),
    workers: int | None = typer.Option(1, "--workers", help="Local worker processes."),
    threads: int | None = typer.Option(None, "--threads", help="DEM threads per run."),
    scheduler: Scheduler = None,
    dask_cluster: DaskCluster = None,
    progress: Progress = True,
    json_out: JsonOut = False,
) -> None:
    """Fit the particle-bucket interaction to measured cylinder curves or a measured shovel force."""
    from ..bucket import load_class
    from ..calibration.curves import read_curves
    from ..calibration.material import load_bulk_material
    from ..calibration.mechanical import METHODS, calibrate_mechanical
    from ..errors import InputError
    from ..shovel.table import check_scale

    if method not in METHODS:
        raise InputError(field="--method", value=method, allowed=f"one of {', '.join(METHODS)}")
    check_scale(scale)
    check_threads(threads)
    if shovel_force_kn is not None and not 0 < shovel_force_kn < 1e5:
        raise InputError(field="--shovel-force-kn", value=shovel_force_kn,
                         allowed="a force in (0, 100000) kN")
    check_output_dir(out, "--out")
    if pile_cache is not None:
        check_output_dir(pile_cache, "--pile-cache")
    machine = load_class(machine_class)
    curves = read_curves(measured, machine) if measured else None
    force = None if shovel_force_kn is None else shovel_force_kn * 1e3
    cfg = load_bulk_material(material)
    summary = calibrate_mechanical(
        cfg,
        machine.name,
        curves=curves,
        shovel_force=force,
        method=method,
        budget=budget,
        particle_factors=tuple(particle_factor or ()),
        scale=scale,
        out_dir=out,
        pile_cache=pile_cache,
        seed=seed,
        workers=workers,
        threads=threads,
        scheduler=_scheduler(scheduler, dask_cluster),
        progress=progress and not json_out,
    )
    rows = [(f, summary["params"][f]) for f in summary["factors"]]
    rows += [
        (f"{k} (target {_shown(k, summary['targets'][k])})", _shown(k, v))
        for k, v in summary["simulated"].items()
        if k in summary["targets"]
    ]
    rows += [
        (k, f"{v:+.1%}" if k.endswith("_error") else f"{v / 1e3:.1f} kN") for k, v in summary["match"].items()
    ]
    rows += [("DEM runs", summary["dem_runs"]), ("converged", summary["converged"])]
    _show(summary, json_out, f"{cfg.name} on the {machine.name} bucket ({method})", rows)
    if not json_out:
        typer.echo(summary["note"])
        typer.echo(f"calibrated material: {summary['files']['material']}")


#: the quantities of ``calibrate bulk``'s table
_BULK_ROWS = (
    "restitution",
    "static_friction",
    "rolling_friction",
    "particle_density_kg_m3",
    "repose_angle_deg",
    "target_repose_angle_deg",
    "dem_runs",
    "converged",
)


#: table label -> result field of ``calibrate repose`` and ``calibrate density``
_REPOSE_ROWS = {
    "angle [deg]": "angle_deg",
    "spread over sectors [deg]": "angle_spread_deg",
    "particles": "particles",
    "removed": "removed",
    "wall time [s]": "runtime_s",
}
_DENSITY_ROWS = {
    "bulk density [kg/m^3]": "bulk_density_kg_m3",
    "solid fraction": "solid_fraction",
    "particles": "particles",
    "wall time [s]": "runtime_s",
}


def _fields(result: Any, rows: dict[str, str]) -> list[tuple[str, Any]]:
    return [(label, getattr(result, name)) for label, name in rows.items()]


def _show(result: Any, json_out: bool, title: str, rows: list[tuple[str, Any]]) -> None:
    """``--json``: the whole result; otherwise a two-column table of ``rows``."""
    if json_out:
        print_json(result)
    else:
        print_table(title, ["quantity", "value"], rows)


@app.command("repose")
def repose(
    material: Path = typer.Argument(..., help="Bulk-material YAML."),
    seed: int = typer.Option(0, "--seed"),
    count: int | None = typer.Option(None, "--count", help="Particles (default: the file's)."),
    method: str | None = typer.Option(
        None,
        "--method",
        help="lifted_cylinder|pedestal_pour|funnel_pour|slice_pedestal_drain|slice_pedestal_pour.",
    ),
    vtk: Path | None = typer.Option(None, "--vtk", help="Write VTK frames to this directory."),
    progress: bool = typer.Option(True, "--progress/--no-progress"),
    json_out: bool = typer.Option(False, "--json", help="Print JSON."),
) -> None:
    """Run one angle-of-repose test with the material file's parameters."""
    from ..calibration.material import load_bulk_material
    from ..calibration.repose import check_repose_method, run_repose_from_config

    check_repose_method(method)
    if vtk is not None:
        check_output_dir(vtk, "--vtk")
    cfg = load_bulk_material(material)
    res = run_repose_from_config(
        cfg, seed=seed, count=count, method=method, vtk_dir=vtk, progress=progress and not json_out
    )
    _show(res, json_out, f"repose test: {cfg.name}", _fields(res, _REPOSE_ROWS))


@app.command("density")
def density(
    material: Path = typer.Argument(..., help="Bulk-material YAML."),
    seed: int = typer.Option(0, "--seed"),
    progress: bool = typer.Option(True, "--progress/--no-progress"),
    json_out: bool = typer.Option(False, "--json", help="Print JSON."),
) -> None:
    """Run one poured bulk-density test with the material file's parameters."""
    from ..calibration.bulk_density import run_bulk_density_from_config
    from ..calibration.material import load_bulk_material

    cfg = load_bulk_material(material)
    res = run_bulk_density_from_config(cfg, seed=seed, progress=progress and not json_out)
    _show(res, json_out, f"bulk density: {cfg.name}", _fields(res, _DENSITY_ROWS))


@app.command("screen")
def screen(
    material: Path = typer.Argument(..., help="Bulk-material YAML (its values are the baseline)."),
    out: Path = typer.Option(Path("out/screening"), "--out", help="Output directory."),
    kind: str = typer.Option("fractional", "--design", help="fractional | plackett_burman."),
    center_points: int = typer.Option(3, "--center-points"),
    seed: int = typer.Option(0, "--seed"),
    count: int | None = typer.Option(None, "--count", help="Particles per repose test."),
    workers: int | None = typer.Option(None, "--workers"),
    scheduler: str | None = typer.Option(None, "--scheduler", help=_SCHED_HELP),
    dask_cluster: str | None = typer.Option(
        None, "--dask-cluster", help="'local': start a Dask LocalCluster."
    ),
    progress: bool = typer.Option(True, "--progress/--no-progress"),
    json_out: bool = typer.Option(False, "--json", help="Print JSON."),
) -> None:
    """Screen the six material factors (0.5x / 1.5x the file's values) on the repose angle."""
    from ..calibration.material import load_bulk_material
    from ..calibration.workflow import screen_material

    check_output_dir(out, "--out")
    cfg = load_bulk_material(material)
    options = {
        "out_dir": out,
        "kind": kind,
        "center_points": center_points,
        "seed": seed,
        "count": count,
        "workers": workers,
        "scheduler": _scheduler(scheduler, dask_cluster),
        "progress": progress and not json_out,
    }
    summary = screen_material(cfg, **options)
    if json_out:
        print_json(summary)
        return
    print_table(
        "main effects on the repose angle [deg]",
        ["factor", "effect"],
        [(f, summary["main_effects"][f]) for f in summary["ranking"]],
    )
    typer.echo(summary["conclusion"])


def _shown(name: str, value: float) -> str:
    """A target or output for the console: forces [N] in kN, angles as they are [deg]."""
    return f"{value:.2f} deg" if name.endswith("_deg") else f"{value / 1e3:.1f} kN"
