"""``wheelloader bucket``: bucket capacities, Z-bar linkage poses, stroke-driven motion, catalog."""

from __future__ import annotations

import math
from pathlib import Path

import typer

from ..constants import STEEL_DENSITY
from ..errors import InputError
from ..outputs import check_output_dir, check_output_file
from ..validation import check_range
from ._common import print_json, print_table

app = typer.Typer(help="Bucket geometry, Z-bar linkage and the loader catalog.", no_args_is_help=True)

CLASS_HELP = "Catalog class: 3t, 5t, 7t, 9t, 12t, 15t or 35t."
CONFIG_HELP = "Machine YAML (schema: wheelloader.bucket.MachineConfig) instead of a catalog class."
_CLASS = typer.Option(None, "--class", help=CLASS_HELP)
_CONFIG = typer.Option(None, "--config", help=CONFIG_HELP)


def _machine(class_name: str | None, config: Path | None):
    from ..bucket import load_class, load_machine

    if class_name is not None and config is not None:
        raise InputError(field="--class/--config", value=(class_name, str(config)), allowed="give only one")
    if config is not None:
        return load_machine(config)
    return load_class("5t" if class_name is None else class_name)


@app.command()
def show(
    config_arg: Path | None = typer.Argument(None, metavar="[LOADER.yaml]", help=CONFIG_HELP),
    class_name: str | None = _CLASS,
    config: Path | None = _CONFIG,
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
    out: Path | None = typer.Option(None, "--out", help="Write profile, linkage, envelope PNG and STL here."),
) -> None:
    """Capacities (ISO 7546), shell mass, breakout forces (SAE J732) and kinematic ratings."""
    if config_arg is not None and config is not None:
        raise InputError(field="LOADER.yaml/--config", value=str(config_arg), allowed="give the file once")
    if out is not None:
        check_output_dir(out, "--out")
    machine = _machine(class_name, config_arg or config)
    s = machine.summary()
    files = {}
    if out is not None:
        from ..bucket.plots import write_machine_figures

        files = write_machine_figures(machine, out)
    if json_out:
        print_json({**s.to_dict(), **({"files": files} if files else {})})
        return
    rows = [
        ("struck capacity", f"{s.struck_capacity_m3:.3f} m3"),
        ("heaped capacity", f"{s.heaped_capacity_m3:.3f} m3 (spec {s.spec_capacity_m3:.2f})"),
        ("inner width B / depth L1", f"{s.inner_width_m:.3f} m / {s.bucket_depth_L1_m:.4f} m"),
        ("shell mass", f"{s.shell_mass_kg:.0f} kg"),
        ("breakout, tilt circuit", f"{s.breakout_force_tilt_N / 1e3:.1f} kN"),
        ("breakout, lift circuit", f"{s.breakout_force_lift_N / 1e3:.1f} kN"),
        ("tipping-limited breakout", f"{s.tipping_limited_breakout_N / 1e3:.1f} kN"),
        ("lift capacity", f"{s.lift_capacity_N / 1e3:.1f} kN"),
        ("hinge-pin height max", f"{s.hinge_pin_height_max_m:.3f} m"),
        ("dump clearance / reach at 45 deg", f"{s.dump_clearance_m:.3f} m / {s.dump_reach_m:.3f} m"),
        ("dump angle max", f"{s.dump_angle_max_deg:.1f} deg"),
        ("tilt-back ground / carry", f"{s.tilt_back_ground_deg:.1f} / {s.tilt_back_carry_deg:.1f} deg"),
        ("level-lift deviation", f"{s.level_lift_deviation_deg:.1f} deg"),
    ]
    rows += list(files.items())
    print_table(f"{machine.name}: bucket and working device", ["quantity", "value"], rows)


@app.command()
def linkage(
    lift_stroke: float | None = typer.Option(None, "--lift-stroke", help="Lift stroke [m] (0 = retracted)."),
    tilt_stroke: float | None = typer.Option(None, "--tilt-stroke", help="Tilt stroke [m] (0 = retracted)."),
    hinge_height: float | None = typer.Option(None, "--hinge-height", help="Inverse: hinge-pin height [m]."),
    bucket_angle: float | None = typer.Option(None, "--bucket-angle",
                                              help="Inverse: floor angle [deg], + = tilted back."),
    class_name: str | None = _CLASS,
    config: Path | None = _CONFIG,
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
    plot: Path | None = typer.Option(None, "--plot", help="Write a PNG of the linkage at this pose."),
) -> None:
    """Bucket pose for a pair of cylinder strokes, or the strokes for a hinge height and bucket
    angle (inverse kinematics). Points are (x, z) in the machine frame."""
    if plot is not None:
        check_output_file(plot, "--plot", ".png")
    machine = _machine(class_name, config)
    forward = lift_stroke is not None and tilt_stroke is not None
    inverse = hinge_height is not None and bucket_angle is not None
    if forward == inverse or (forward and (hinge_height is not None or bucket_angle is not None)):
        raise InputError(field="options", value="--lift-stroke/--tilt-stroke/--hinge-height/--bucket-angle",
                         allowed="give both strokes, or both --hinge-height and --bucket-angle")
    if inverse:
        lift_stroke, tilt_stroke = machine.linkage.inverse(hinge_height, math.radians(bucket_angle))
    pose = machine.linkage.solve(lift_stroke, tilt_stroke)
    tip = pose.bucket_point(machine.bucket.cutting_edge)
    out = {
        "class": machine.name, "lift_stroke_m": lift_stroke, "tilt_stroke_m": tilt_stroke,
        "hinge_xy_m": pose.hinge.tolist(), "bucket_angle_deg": math.degrees(pose.bucket_angle),
        "cutting_edge_xy_m": tip.tolist(), "boom_angle_deg": math.degrees(pose.boom_angle),
        "points_xz_m": {k: v.tolist() for k, v in pose.points.items()},
    }
    if plot is not None:
        from ..bucket.plots import plot_linkage

        out["plot"] = str(plot_linkage(machine, [(lift_stroke, tilt_stroke)], plot))
    if json_out:
        print_json(out)
        return
    print_table(f"{machine.name}: pose", ["quantity", "value"], [
        ("hinge pin (x, z)", f"({pose.hinge[0]:.4f}, {pose.hinge[1]:.4f}) m"),
        ("bucket angle", f"{out['bucket_angle_deg']:.2f} deg"),
        ("cutting edge (x, z)", f"({tip[0]:.4f}, {tip[1]:.4f}) m"),
    ])


@app.command()
def trajectory(
    strokes_csv: Path = typer.Argument(
        ..., help="CSV: time_s, lift_stroke_m, tilt_stroke_m, travel_m or speed_mps."),
    out: Path = typer.Option(..., "--out", help="Motion CSV: time_s, x_m, y_m, z_m, qw, qx, qy, qz."),
    class_name: str | None = _CLASS,
    config: Path | None = _CONFIG,
    start_x: float = typer.Option(0.0, "--start-x", help="World x [m] of the machine origin at travel 0."),
    json_out: bool = typer.Option(False, "--json", help="Print a JSON summary."),
) -> None:
    """Bucket body-frame motion in the world (for the DEM's PrescribedMotion) from strokes."""
    from ..bucket.trajectory import motion_from_csv

    check_output_file(out, "--out")
    summary = motion_from_csv(_machine(class_name, config), strokes_csv, out, start_x=start_x)
    _print_summary(summary, json_out, f"wrote {summary['rows']} poses to {out}")


@app.command()
def forces(
    wrenches_csv: Path = typer.Argument(
        ..., help="CSV: time_s, lift/tilt strokes, fx_N, fz_N, my_Nm (about the hinge pin)."),
    out: Path = typer.Option(..., "--out", help="CSV with cylinder forces [N] and pressures [Pa]."),
    class_name: str | None = _CLASS,
    config: Path | None = _CONFIG,
    json_out: bool = typer.Option(False, "--json", help="Print a JSON summary (peaks)."),
) -> None:
    """Lift and tilt cylinder forces and pressures from a time series of bucket wrenches."""
    from ..bucket.trajectory import forces_from_csv

    check_output_file(out, "--out")
    summary = forces_from_csv(_machine(class_name, config), wrenches_csv, out)
    _print_summary(summary, json_out, f"wrote {summary['rows']} rows to {out}")


def _print_summary(summary: dict, json_out: bool, line: str) -> None:
    if json_out:
        print_json(summary)
    else:
        typer.echo(line)


@app.command()
def capacity(
    stl: Path = typer.Argument(..., help="Bucket mesh (STL, metres, bucket body frame, no teeth)."),
    spacing: float = typer.Option(0.01, "--spacing", help="Ray grid spacing [m]."),
    inner_width: float | None = typer.Option(None, "--inner-width", help="Inner width [m], else detected."),
    density: float = typer.Option(STEEL_DENSITY, "--density", help="Shell density [kg/m^3] for the mass."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
) -> None:
    """ISO 7546 struck and heaped capacity of a CAD bucket mesh (ray casting), and its mass."""
    from ..bucket import load_stl, mesh_capacity, shell_mass

    check_range("--density", density, gt=0, unit="kg/m^3")
    mesh = load_stl(stl)
    out = mesh_capacity(mesh, spacing=spacing, inner_width=inner_width, source=str(stl))
    out["watertight"] = bool(mesh.is_watertight)
    out["shell_mass_kg"] = shell_mass(mesh, density)
    out["stl"] = str(stl)
    if json_out:
        print_json(out)
        return
    mass = f"{out['shell_mass_kg']:.0f} kg" if out["shell_mass_kg"] is not None else "n/a (mesh not closed)"
    print_table(f"{stl.name}: ISO 7546 capacity", ["quantity", "value"], [
        ("struck capacity", f"{out['struck_capacity_m3']:.3f} m3"),
        ("heaped capacity", f"{out['heaped_capacity_m3']:.3f} m3"),
        ("strike length / inner width", f"{out['strike_length_m']:.3f} m / {out['inner_width_m']:.3f} m"),
        ("shell mass", mass),
    ])


@app.command("catalog")
def catalog_cmd(json_out: bool = typer.Option(False, "--json", help="Print a JSON list.")) -> None:
    """Table of the bundled loader classes."""
    from ..bucket import catalog

    rows = catalog()
    if json_out:
        print_json(rows)
        return
    headers = ["class", "rated load t", "weight t", "capacity m3", "B m", "L1 m", "wheelbase m", "tyre"]
    table = [(r["class"], r["rated_load_kg"] / 1e3, r["operating_weight_kg"] / 1e3, r["spec_capacity_m3"],
              r["inner_width_m"], r["bucket_depth_L1_m"], r["wheelbase_m"], r["tyre_size"]) for r in rows]
    print_table("wheelloader bucket catalog", headers, table)
