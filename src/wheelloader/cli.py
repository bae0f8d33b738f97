"""The ``wheelloader`` command line: a thin layer over the sub-package APIs.

Each capability has its command group in ``wheelloader/commands/<name>.py``
exposing a ``typer.Typer`` called ``app``; this module mounts them. User errors
(:class:`~wheelloader.errors.InputError`) become one line on stderr and exit
code 2, never a traceback. Quantities are converted to engineering units (kN,
kW, degrees) here and in the reports only.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click
import typer
from typer.core import TyperGroup

from . import __version__
from .commands import bucket, calibrate, dem, empirical, power, shovel
from .commands import run as run_command
from .errors import InputError, SimulationError

# (command name, command module, one-line help); explicit imports, so a broken module fails loudly
COMMAND_GROUPS: list[tuple[str, object, str]] = [
    ("empirical", empirical, "Empirical shovel-force formula (paper Eq. 1-3)."),
    ("dem", dem, "Discrete-element engine: run and inspect simulations."),
    ("bucket", bucket, "Bucket geometry, Z-bar linkage and the loader catalog."),
    ("calibrate", calibrate, "Calibrate a bulk material from site tests."),
    ("shovel", shovel, "Shoveling simulation: the bucket driven into a pile (DEM)."),
    ("power", power, "Electric drivetrain: traction, slip and power matching."),
]


class _UserErrorGroup(TyperGroup):
    """Root group that reports user errors as one line with exit code 2."""

    def invoke(self, ctx: click.Context):  # type: ignore[override]
        try:
            return super().invoke(ctx)
        except InputError as exc:
            typer.echo(f"error: {exc}", err=True)
            ctx.exit(2)
        except SimulationError as exc:
            typer.echo(f"simulation stopped: {exc}", err=True)
            ctx.exit(3)


app = typer.Typer(
    cls=_UserErrorGroup,
    help="wheelloader: calibrate a bulk material, predict the shovel force, match the electric drivetrain.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"wheelloader {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version_callback, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """wheelloader: calibrate a bulk material, predict the shovel force, match the electric drivetrain."""


@app.command()
def demo(
    out: Path = typer.Option(Path("out"), "--out", help="Directory for the report files."),
    quick: bool = typer.Option(False, "--quick", help="Smallest sizes (for tests)."),
) -> None:
    """Run the main job on built-in defaults and write the report under OUT."""
    from .report.demo import run_demo

    summary = run_demo(out, quick=quick)
    for line in summary.lines():
        typer.echo(line)


# (command name, function, one-line help): single commands beside the groups
COMMANDS: list[tuple[str, object, str]] = [
    ("run", run_command.run, "Run a project file: one command, one report."),
]


def _mount_groups() -> None:
    for name, module, help_text in COMMAND_GROUPS:
        app.add_typer(module.app, name=name, help=help_text)  # type: ignore[attr-defined]
    for name, function, help_text in COMMANDS:
        app.command(name, help=help_text)(function)  # type: ignore[arg-type]


_mount_groups()


def main() -> None:
    """Console-script entry point."""
    sys.exit(app(prog_name="wheelloader"))
