"""``wheelloader dem``: time-step report for a material and a small settle run."""

from __future__ import annotations

from pathlib import Path

import typer

from ._common import check_threads, print_json, print_table

app = typer.Typer(help="Discrete-element engine: run and inspect simulations.", no_args_is_help=True)


def _material(density: float, poisson: float, shear_modulus: float | None, youngs_modulus: float | None):
    from ..dem import Material

    return Material(
        "particle",
        density=density,
        poisson_ratio=poisson,
        shear_modulus=shear_modulus,
        youngs_modulus=youngs_modulus,
    )


@app.command()
def info(
    radius: float = typer.Option(0.005, help="Smallest particle radius [m]."),
    density: float = typer.Option(2700.0, help="Particle density [kg/m^3]."),
    poisson: float = typer.Option(0.25, help="Poisson's ratio [1]."),
    shear_modulus: float = typer.Option(None, help="Shear modulus [Pa] (or give --youngs-modulus)."),
    youngs_modulus: float = typer.Option(None, help="Young's modulus [Pa]."),
    impact_speed: float = typer.Option(2.0, help="Largest expected impact speed [m/s]."),
    fraction: float = typer.Option(0.2, help="Fraction of the Rayleigh time used as the step."),
    json_out: bool = typer.Option(False, "--json", help="Machine-readable output."),
) -> None:
    """Time-step report: Rayleigh time, recommended step, Hertz contact time at the impact speed."""
    from ..dem.diagnostics import material_time_step

    if shear_modulus is None and youngs_modulus is None:
        shear_modulus = 1e7
    mat = _material(density, poisson, shear_modulus, youngs_modulus)
    report = material_time_step(mat, radius, impact_speed, fraction)
    if json_out:
        print_json(report.to_dict())
        return
    print_table(
        "DEM time step",
        ["quantity", "value"],
        [
            ["Rayleigh time [s]", report.rayleigh_time_s],
            [f"recommended step ({fraction:.0%} T_R) [s]", report.recommended_dt_s],
            [f"Hertz contact time at {impact_speed:g} m/s [s]", report.hertz_time_s],
            ["steps per contact", report.steps_per_hertz_time],
        ],
    )


@app.command()
def settle(
    count: int = typer.Option(500, help="Number of spheres."),
    radius: float = typer.Option(0.005, help="Sphere radius [m]."),
    width: float = typer.Option(0.1, help="Box width and depth [m]."),
    height: float = typer.Option(0.3, help="Height of the fill region [m]."),
    density: float = typer.Option(2500.0, help="Density [kg/m^3]."),
    youngs_modulus: float = typer.Option(5e6, help="Young's modulus [Pa]."),
    poisson: float = typer.Option(0.3, help="Poisson's ratio [1]."),
    restitution: float = typer.Option(0.5, help="Coefficient of restitution [1]."),
    friction: float = typer.Option(0.5, help="Static friction coefficient [1]."),
    rolling_friction: float = typer.Option(0.1, help="Rolling friction coefficient [1]."),
    rolling_model: str = typer.Option("cdt", help="edem_standard, cdt or epsd."),
    time: float = typer.Option(0.5, "--time", help="Largest simulated time [s]."),
    dt: float = typer.Option(None, help="Time step [s] (default 0.2 x Rayleigh time)."),
    seed: int = typer.Option(0, help="Random seed of the fill."),
    threads: int = typer.Option(None, help="Numba threads."),
    vtk: Path = typer.Option(None, help="Write VTK frames of the final state into this directory."),
    json_out: bool = typer.Option(False, "--json", help="Machine-readable output."),
) -> None:
    """Pour spheres into a box (floor and four side planes) and let them settle."""
    from ..dem import Interaction
    from ..dem.demo import settle_spheres
    from ..errors import InputError
    from ..outputs import check_output_dir
    from ..resources import check_particle_memory

    if vtk is not None:
        check_output_dir(vtk, "--vtk")
    if count < 1:
        raise InputError(field="--count", value=count, allowed="at least 1 sphere")
    check_particle_memory(count, field="--count")
    check_threads(threads)
    result = settle_spheres(
        _material(density, poisson, None, youngs_modulus),
        Interaction(restitution, friction, rolling_friction=rolling_friction, rolling_model=rolling_model),
        count=count,
        radius=radius,
        width=width,
        height=height,
        max_time=time,
        dt=dt,
        seed=seed,
        threads=threads,
        progress=not json_out,
    )
    if vtk is not None:
        result.simulation.write_vtk(vtk)
    data = result.to_dict()
    if json_out:
        print_json(data)
        return
    print_table("DEM settle", ["quantity", "value"], [[k, v] for k, v in data.items()])
