"""``wheelloader run PROJECT.yaml --out DIR``: a whole design job from one project file.

Checks the project file and every file it names before any DEM run (bad input: one line naming
the file and field, exit 2), runs the stages (each reused when stored under the same key),
writes ``DIR/report.html`` (self-contained), ``report.json``, ``figures/``, ``tables/`` and
``run.log``, and prints where the report is. ``--scheduler tcp://host:8786`` runs the sweeps on
a Dask cluster; ``--quiet`` prints nothing but errors; ``--json`` prints one JSON object.
"""

from __future__ import annotations

from pathlib import Path

import typer

from ._common import print_json


def run(
    project: Path = typer.Argument(
        ..., help="Project YAML (see examples/projects/demo.yaml, docs/project.md)."
    ),
    out: Path = typer.Option(
        Path("out/project"), "--out", help="Output folder of the report and the stores."
    ),
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Dask scheduler address, e.g. tcp://host:8786 (default: local processes)."
    ),
    quiet: bool = typer.Option(False, "--quiet", help="Print nothing but errors."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object (stages, files; SI)."),
) -> None:
    """Run a project file: calibration -> shovel forces -> co-simulation -> power matching -> report."""
    from ..project import load_project, run_project
    from ..project.runner import check_out_dir

    loaded = load_project(project)
    check_out_dir(out)
    if quiet or json_out:
        result = run_project(loaded, out, scheduler=scheduler)
    else:
        from ..project.progress import LiveDisplay

        with LiveDisplay() as display:
            result = run_project(loaded, out, scheduler=scheduler, observer=display)
    if json_out:
        print_json(result.to_dict())
    elif not quiet:
        typer.echo("")
        typer.echo(f"report: {result.files.get('html')}  ({result.wall_s:.0f} s; log {out / 'run.log'})")
