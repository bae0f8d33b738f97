"""``wheelloader shovel``: build a pile of calibrated material, drive a loader's bucket into it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from ..errors import InputError
from ..outputs import check_output_dir, make_output_dir
from ._common import check_scheduler, check_threads, console, print_json, print_table

app = typer.Typer(help="Shoveling simulation: the bucket driven into a pile (DEM).", no_args_is_help=True)

_MATERIAL = typer.Option(..., "--material", help="Bulk-material YAML (calibrated or not).")
_PILE = typer.Option(
    None, "--pile", help="Pile YAML (schema: wheelloader.shovel.PileSpec); options below override its fields."
)
_CLASS = typer.Option("5t", "--class", help="Catalog class: 3t, 5t, 7t, 9t, 12t, 15t or 35t.")
_SCALE = typer.Option(
    None, "--scale", help="Coarse-graining factor s of the particle size (1 = as in the file)."
)
_SLICE = typer.Option(None, "--slice-width", help="Periodic slice width (m).")
_FULL = typer.Option(False, "--full-width", help="Whole bucket between side walls instead of a slice.")
_CACHE = typer.Option(Path(".wheelloader-cache/piles"), "--cache", help="Directory of cached piles.")
_THREADS = typer.Option(None, "--threads", help="Numba threads (default: all cores).")
_JSON = typer.Option(False, "--json", help="Print one JSON object (SI units).")


def _out_dir(path: Path) -> Path:
    """Create the output directory, refusing a file, or a place that cannot be written."""
    return make_output_dir(path, "--out")


def _threads(threads: int | None) -> int | None:
    return check_threads(threads)


def _inputs(class_name: str, material_file: Path, *pile_options: Any) -> tuple[Any, Any, Any]:
    """The catalog machine, the bulk material and the pile spec of a command (``pile_options``:
    the arguments of :func:`_pile_spec` after the machine and the material)."""
    from ..bucket import load_class
    from ..calibration.material import load_bulk_material

    machine = load_class(class_name)
    material = load_bulk_material(material_file)
    return machine, material, _pile_spec(machine, material, *pile_options)


def _build_pile(spec: Any, material: Any, cache: Path, threads: int | None, json_out: bool) -> Any:
    """The pile of ``spec``, from the cache or built (progress shown unless JSON is printed)."""
    from ..shovel import build_pile

    return build_pile(spec, material, cache_dir=cache, threads=threads, progress=not json_out)


def _pile_spec(
    machine,
    material,
    pile_file,
    scale,
    slice_width,
    full_width,
    height=None,
    shape=None,
    face_angle=None,
    seed=None,
):
    """The pile file's spec (or the class's default pile) with the command line's overrides."""
    from ..shovel import default_pile_spec, load_pile_spec

    spec = load_pile_spec(pile_file) if pile_file is not None else default_pile_spec(machine, material)
    updates: dict[str, object] = {}
    if scale is not None:
        updates["scale"] = scale
    if height is not None:
        updates["height"] = height
    if shape is not None:
        updates["shape"] = shape
    if face_angle is not None:
        updates["face_angle_deg"] = face_angle
    if seed is not None:
        updates["seed"] = seed
    if full_width and slice_width is not None:
        raise InputError(
            field="--slice-width/--full-width", value=(slice_width, True), allowed="give only one"
        )
    if full_width:
        updates["slice_width"] = None
        updates["full_width"] = default_pile_spec(machine, material, full=True).full_width
    elif slice_width is not None:
        updates["slice_width"] = slice_width
        updates["full_width"] = None
    from ..config import validate_mapping
    from ..shovel import PileSpec

    return validate_mapping(PileSpec, {**spec.model_dump(), **updates}, source="command line")


@app.command()
def pile(
    material: Path = _MATERIAL,
    pile_file: Path | None = _PILE,
    class_name: str = _CLASS,
    scale: float | None = _SCALE,
    slice_width: float | None = _SLICE,
    full_width: bool = _FULL,
    height: float | None = typer.Option(None, "--height", help="Pile height (m)."),
    shape: str | None = typer.Option(None, "--shape", help="heap (face at the repose angle) or bank."),
    face_angle: float | None = typer.Option(None, "--face-angle", help="Face angle (deg) of a bank."),
    seed: int | None = typer.Option(None, "--seed", help="Seed of the random packing."),
    cache: Path = _CACHE,
    threads: int | None = _THREADS,
    json_out: bool = _JSON,
) -> None:
    """Build (or read from the cache) the pile a class's shovel pass runs in."""
    check_output_dir(cache, "--cache")
    machine, mat, spec = _inputs(
        class_name, material, pile_file, scale, slice_width, full_width, height, shape, face_angle, seed
    )
    result = _build_pile(spec, mat, cache, _threads(threads), json_out)
    if json_out:
        print_json(result.to_dict())
        return
    print_table(
        f"pile for {machine.name} ({'cached' if result.from_cache else 'built'}, key {result.key})",
        ["quantity", "value"],
        [
            ["particles / spheres", f"{result.particle_count} / {result.sphere_count}"],
            ["height [m]", result.height],
            ["face angle [deg]", result.face_angle_deg],
            ["target face angle [deg]", result.target_face_angle_deg],
            ["bulk density [kg/m^3]", result.bulk_density],
            ["width [m]", result.width],
            ["wall time [s]", result.wall_time],
        ],
    )
    for note in result.notes:
        console.print(f"note: {note}")


@app.command()
def simulate(
    material: Path = _MATERIAL,
    class_name: str = _CLASS,
    out: Path = typer.Option(..., "--out", help="Output directory."),
    pile_file: Path | None = _PILE,
    trajectory: Path | None = typer.Option(
        None,
        "--trajectory",
        help="Measured strokes CSV: time_s, lift_stroke_m, tilt_stroke_m, travel_m or speed_mps.",
    ),
    slice_width: float | None = _SLICE,
    full_width: bool = _FULL,
    scale: float | None = _SCALE,
    speed: float | None = typer.Option(None, "--speed", help="Standard pass: drive-in speed (m/s)."),
    insertion_depth: float | None = typer.Option(
        None, "--insertion-depth", help="Standard pass: insertion depth (m); default k L1."
    ),
    bucket_stl: Path | None = typer.Option(
        None,
        "--bucket-stl",
        help="A user's bucket STL (m, body frame: "
        "origin at the hinge pin, x to the cutting edge); full width only.",
    ),
    vtk: bool = typer.Option(True, "--vtk/--no-vtk", help="Write ParaView frames under OUT/vtk."),
    engine: str = typer.Option("wheelloader", "--engine", help="wheelloader or liggghts."),
    ranks: int = typer.Option(2, "--ranks", help="MPI ranks for --engine liggghts."),
    cache: Path = _CACHE,
    threads: int | None = _THREADS,
    json_out: bool = _JSON,
) -> None:
    """Drive the class's bucket into the pile: shovel force, payload, cylinder pressures."""
    from ..shovel import PassSpec, read_trajectory
    from ..shovel import simulate as run_pass
    from ..shovel.output import summary_rows, write_outputs

    check_output_dir(out, "--out")
    check_output_dir(cache, "--cache")
    machine, mat, spec = _inputs(class_name, material, pile_file, scale, slice_width, full_width)
    pass_kw = {}
    if speed is not None:
        pass_kw["speed"] = speed
    if insertion_depth is not None:
        pass_kw["insertion_depth"] = insertion_depth
    pass_spec = PassSpec(**pass_kw)
    traj = read_trajectory(trajectory, machine) if trajectory is not None else None
    if engine not in ("wheelloader", "liggghts"):
        raise InputError(field="--engine", value=engine, allowed="wheelloader or liggghts")
    if ranks < 1:
        raise InputError(field="--ranks", value=ranks, allowed="at least 1")
    mesh = None
    if bucket_stl is not None:
        from ..dem.stl import read_stl

        mesh = read_stl(bucket_stl)
    out = _out_dir(out)
    n_threads = _threads(threads)
    pile_result = _build_pile(spec, mat, cache, n_threads, json_out)
    if engine == "liggghts":
        from ..shovel.reference import simulate_liggghts

        result = simulate_liggghts(
            machine, pile_result, traj, pass_spec=pass_spec, work_dir=out / "liggghts", ranks=ranks
        )
    else:
        result = run_pass(
            machine,
            pile_result,
            traj,
            pass_spec=pass_spec,
            vtk_dir=out / "vtk" if vtk else None,
            threads=n_threads,
            progress=not json_out,
            bucket_mesh=mesh,
        )
    paths = write_outputs(result, out)
    if json_out:
        print_json({**result.summary.to_dict(), "files": paths})
        return
    print_table(
        f"shovel pass: {machine.name}, {result.summary.mode} mode, scale {result.summary.scale:g}",
        ["quantity", "value"],
        summary_rows(result),
    )
    for note in result.summary.notes:
        console.print(f"note: {note}")
    console.print(f"files in {out}")


@app.command()
def table(
    material: Path = _MATERIAL,
    classes: str = typer.Option(
        "3t,5t,7t,9t,12t,15t,35t", "--classes", help="Comma-separated catalog classes."
    ),
    measured: Path | None = typer.Option(
        None,
        "--measured",
        help="Measured forces CSV (loader, shovel_force_kN, bucket_width_m, bucket_depth_m,"
        " optional insertion_depth_m);"
        " default: the paper's 5 t row.",
    ),
    scale: float = typer.Option(5.0, "--scale", help="Coarse-graining factor s of the particle size."),
    out: Path = typer.Option(Path("out/shovel-table"), "--out", help="Output directory."),
    cache: Path = _CACHE,
    workers: int = typer.Option(1, "--workers", help="Local worker processes (one class each)."),
    scheduler: str | None = typer.Option(None, "--scheduler", help="Dask scheduler address tcp://host:port."),
    threads: int | None = _THREADS,
    json_out: bool = _JSON,
) -> None:
    """The standard pass of every class with one material: DEM, Eq. 1 (paper K, refitted), analytic model."""
    from ..calibration.material import load_bulk_material
    from ..empirical.io import bundled_measurements_path, read_measurements
    from ..shovel.table import check_classes, check_scale, class_table, write_table

    names = check_classes([c for c in classes.split(",") if c.strip()])
    check_scale(scale)
    check_output_dir(out, "--out")
    check_output_dir(cache, "--cache")
    if workers < 1:
        raise InputError(field="--workers", value=workers, allowed="at least 1")
    check_scheduler(scheduler)
    n_threads = _threads(threads)
    mat = load_bulk_material(material)
    rows = read_measurements(measured if measured is not None else bundled_measurements_path())
    out = _out_dir(out)
    result = class_table(
        mat,
        names,
        measured=rows,
        scale=scale,
        store=out / "store",
        pile_cache=cache,
        workers=workers,
        scheduler=scheduler,
        threads=n_threads,
        progress=not json_out,
    )
    files = write_table(result, out)
    if json_out:
        print_json({**result.to_dict(), "files": files})
        return

    def kn(v: float) -> str:
        return f"{v / 1e3:.1f}" if v == v else "-"

    def pct(v: float) -> str:
        return f"{v:+.1%}" if v == v else "-"

    print_table(
        f"shovel force by class: {result.material}, s = {result.scale:g} (kN)",
        ["class", "L [m]", "DEM", "Eq.1 paper K", "Eq.1 refit", "analytic", "measured", "DEM err",
         "Eq.1 err", "analytic/DEM"],
        [
            (r.machine, f"{r.insertion_depth_m:.3f}", kn(r.dem_force_N), kn(r.empirical_paper_K_N),
             kn(r.empirical_refit_N), kn(r.analytic_N), kn(r.measured_N), pct(r.dem_error),
             pct(r.empirical_paper_K_error), pct(r.analytic_vs_dem))
            for r in result.rows
        ],
    )
    console.print(
        f"refit: K = {result.refit_K:.4g}, k = {result.refit_k:.4g} ({result.refit_source}); "
        f"{result.executed} class(es) run, {result.reused} reused, {result.wall_s:.0f} s"
    )
    for note in result.notes:
        console.print(f"note: {note}")
    console.print(f"files in {out}")


@app.command()
def cosim(
    material: Path = _MATERIAL,
    class_name: str = typer.Option("35t", "--class", help="Catalog class with a drivetrain (35t)."),
    strategy: str = typer.Option(
        "slip-control", "--strategy", help="Torque split: equal, fixed, load or slip-control."
    ),
    all_strategies: bool = typer.Option(
        False, "--all-strategies", help="Run every torque strategy on the same pile and compare them."
    ),
    out: Path = typer.Option(Path("out/cosim"), "--out", help="Output directory."),
    interval: float = typer.Option(
        0.01, "--interval", help="Coupling interval (s), from the DEM step to 0.05 s."
    ),
    approach_speed: float = typer.Option(1.0, "--approach-speed", help="Speed at the pile face (m/s)."),
    front_share: float = typer.Option(
        0.75, "--front-share", help="Front torque share of the fixed split (default: the paper's 213/284)."
    ),
    scale: float = typer.Option(5.0, "--scale", help="Coarse-graining factor s of the particle size."),
    cache: Path = _CACHE,
    threads: int | None = _THREADS,
    json_out: bool = _JSON,
) -> None:
    """Two-way co-simulation: traction drives the bucket into the pile, the pile pushes back."""
    from ..bucket import load_class
    from ..calibration.material import load_bulk_material
    from ..drivetrain.strategies import STRATEGY_NAMES
    from ..shovel.cosim import check_interval, run_strategies, vehicle_for
    from ..shovel.table import check_scale

    check_output_dir(out, "--out")
    check_output_dir(cache, "--cache")
    machine = load_class(class_name)
    vehicle_for(machine)
    if not all_strategies and strategy not in STRATEGY_NAMES:
        raise InputError(field="--strategy", value=strategy, allowed=f"one of {', '.join(STRATEGY_NAMES)}")
    check_interval(interval)
    check_scale(scale)
    n_threads = _threads(threads)
    mat = load_bulk_material(material)
    out = _out_dir(out)
    names = list(STRATEGY_NAMES) if all_strategies else [strategy]
    summary = run_strategies(
        machine, mat, names, out, scale=scale, pile_cache=cache, interval=interval,
        approach_speed=approach_speed, threads=n_threads, progress=not json_out, front_share=front_share,
    )
    if json_out:
        print_json(summary)
        return
    rows = []
    for name, s in summary["strategies"].items():
        rows.append((
            name, f"{s['peak_shovel_force_N'] / 1e3:.0f}", f"{s['min_insertion_speed_m_s']:.2f}",
            f"{s['insertion_slip_energy_J'] / 1e3:.1f}",
            f"{s['max_slip_front']:.3f}", f"{s['max_slip_rear']:.3f}",
            f"{s['peak_front_motor_power_W'] / 1e3:.0f}", f"{s['peak_rear_motor_power_W'] / 1e3:.0f}",
            f"{s.get('payload_kg', float('nan')) / 1e3:.2f}", f"{s.get('fill_factor', float('nan')):.2f}",
        ))
    print_table(
        f"co-simulation: {machine.name}, {mat.name}, interval {summary['interval_s'] * 1e3:.1f} ms",
        ["strategy", "peak force [kN]", "min speed [m/s]", "slip energy [kJ]", "slip front", "slip rear",
         "front motors [kW]", "rear motors [kW]", "payload [t]", "fill"],
        rows,
    )
    ref = summary["reference_strategy"]
    for name, d in summary["against_reference"].items():
        if name != ref:
            saved = d["slip_energy_saved_J"] / 1e3
            console.print(f"{name} against {ref}: slip energy saved {saved:+.1f} kJ, "
                          f"fill factor {d['fill_change']:+.3f}")
    console.print(f"files in {out}")
