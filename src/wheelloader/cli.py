"""The ``wheelloader`` command line: a thin layer over the sub-package APIs.

Each capability has its command group in ``wheelloader/commands/<name>.py``
exposing a ``typer.Typer`` called ``app``; this module mounts them. User errors
(:class:`~wheelloader.errors.InputError`) become one line on stderr and exit
code 2, never a traceback; so do click's own refusals (an unknown option, a bad
integer) and running out of memory. Every command is wrapped once: a non-finite or
implausibly large float option, a negative seed or fewer than one worker is refused
before it runs, and a DEM failure checkpoint goes to its output folder. An
interrupt (Ctrl-C, SIGTERM in a sweep) exits with 128 + the signal number.
Quantities are converted to engineering units (kN, kW, degrees) here and in the
reports only.
"""

from __future__ import annotations

import functools
import inspect
import math
import sys
from pathlib import Path
from typing import Any

import click
import typer
from typer._click import exceptions as _click_errors  # typer's own copy of click
from typer.core import TyperGroup

from . import __version__
from .commands import bucket, calibrate, dem, empirical, power, shovel
from .commands import run as run_command
from .errors import InputError, SimulationError, short_repr
from .outputs import failure_checkpoints_in
from .validation import PLAUSIBLE_MAGNITUDE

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
        except _click_errors.NoArgsIsHelpError:
            raise
        except _click_errors.UsageError as exc:
            # click's own refusals (an unknown option, a bad integer) in the same single line
            where = exc.ctx.command_path if exc.ctx is not None else ctx.command_path
            message = " ".join(exc.format_message().split())
            cause = exc.__cause__ or exc.__context__
            errors = getattr(cause, "errors", None)
            if callable(errors):  # a conversion error: name the value that was given
                try:
                    message += f" (got {short_repr(errors()[0]['input'])})"
                except (LookupError, TypeError):
                    pass
            typer.echo(f"error: {where}: {message} (see {where} --help)", err=True)
            ctx.exit(2)
        except InputError as exc:
            typer.echo(f"error: {exc}", err=True)
            ctx.exit(2)
        except SimulationError as exc:
            typer.echo(f"simulation stopped: {exc}", err=True)
            ctx.exit(3)
        except MemoryError:
            typer.echo("error: out of memory: the run needs more memory than this machine has; "
                       "give fewer particles (--count) or a coarser --scale", err=True)
            ctx.exit(2)
        except KeyboardInterrupt as exc:
            import signal

            signum = getattr(exc, "signum", signal.SIGINT)
            sweep = hasattr(exc, "signum")  # a sweep's SweepInterrupted: its store is consistent
            typer.echo(f"interrupted ({signal.Signals(signum).name})" + (
                ": finished runs are saved; run the same command again to resume" if sweep else ""),
                err=True)
            ctx.exit(128 + int(signum))


app = typer.Typer(
    cls=_UserErrorGroup,
    rich_markup_mode=None,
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
    from .outputs import check_output_dir
    from .report.demo import run_demo

    summary = run_demo(check_output_dir(out, "--out"), quick=quick)
    for line in summary.lines():
        typer.echo(line)


def _option_names(callback: Any) -> dict[str, str]:
    """Parameter name -> the option as typed (``--start-x``), from typer's declarations."""
    names: dict[str, str] = {}
    for name, param in inspect.signature(callback).parameters.items():
        infos = [param.default] + list(getattr(param.annotation, "__metadata__", ()))
        for info in infos:
            decls = [d for d in getattr(info, "param_decls", None) or () if d.startswith("--")]
            if decls:
                names[name] = decls[0].split("/")[0]
                break
        else:
            is_argument = any(isinstance(i, typer.models.ArgumentInfo) for i in infos)
            names[name] = name.upper() if is_argument else "--" + name.replace("_", "-")
    return names


def _check_numbers(kwargs: dict[str, Any], names: dict[str, str]) -> None:
    """Refuse a non-finite or absurdly large number in any option or argument of the command
    being run (click parses ``nan`` and ``inf`` as floats), and a negative ``--seed`` or a
    ``--workers`` below 1, naming the option as typed."""
    for key, value in kwargs.items():
        # a negative seed or worker count is never meant (numpy refuses such a seed deep inside)
        if key in ("seed", "workers") and isinstance(value, int) and value < (0 if key == "seed" else 1):
            raise InputError(field=names.get(key, key), value=value,
                             allowed="an integer >= 0" if key == "seed" else "at least 1 worker")
        values = value if isinstance(value, (list, tuple)) else [value]
        for v in values:
            if isinstance(v, float) and not (math.isfinite(v) and abs(v) <= PLAUSIBLE_MAGNITUDE):
                raise InputError(field=names.get(key, key), value=v, allowed=(
                    "a finite number" if not math.isfinite(v)
                    else f"a magnitude of at most {PLAUSIBLE_MAGNITUDE:g}"))


def _output_folder(kwargs: dict[str, Any]) -> Path | None:
    """The folder a command writes into (``--out``, else ``--vtk``): a failed DEM run saves its
    checkpoint there, beside the run's other outputs (a file's folder for a file ``--out``)."""
    for name in ("out", "vtk"):
        value = kwargs.get(name)
        if isinstance(value, Path):
            return value.parent if value.suffix else value
    return None


def _guard_numbers(group: typer.Typer) -> None:
    """Wrap every command callback of ``group`` with :func:`_check_numbers` (one check for all
    numeric options, made before the command does any work)."""
    for info in group.registered_commands:
        callback = info.callback
        if callback is None or getattr(callback, "_numbers_guarded", False):
            continue
        names = _option_names(callback)

        def guarded(*args: Any, __callback: Any = callback, __names: Any = names, **kwargs: Any) -> Any:
            _check_numbers(kwargs, __names)
            with failure_checkpoints_in(_output_folder(kwargs)):
                return __callback(*args, **kwargs)

        functools.update_wrapper(guarded, callback)
        guarded._numbers_guarded = True  # type: ignore[attr-defined]
        info.callback = guarded


# (command name, function, one-line help): single commands beside the groups
COMMANDS: list[tuple[str, object, str]] = [
    ("run", run_command.run, "Run a project file: one command, one report."),
]


def _mount_groups() -> None:
    for name, module, help_text in COMMAND_GROUPS:
        group = module.app  # type: ignore[attr-defined]
        group.rich_markup_mode = None  # help text is plain: units such as [m] are not rich markup
        _guard_numbers(group)
        app.add_typer(group, name=name, help=help_text)
    for name, function, help_text in COMMANDS:
        app.command(name, help=help_text)(function)  # type: ignore[arg-type]
    _guard_numbers(app)


_mount_groups()


def main() -> None:
    """Console-script entry point."""
    sys.exit(app(prog_name="wheelloader"))
