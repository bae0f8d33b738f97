"""Small helpers shared by the command groups: JSON output and rich tables."""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from typing import Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..results import to_jsonable

__all__ = ["print_json", "print_table", "to_jsonable", "console", "check_threads", "check_scheduler"]

console = Console()


def print_json(data: Any) -> None:
    """Print ``data`` as indented JSON on stdout (machine-readable output of ``--json``)."""
    typer.echo(json.dumps(to_jsonable(data), indent=2))


def print_table(title: str, headers: Sequence[str], rows: Iterable[Sequence[Any]]) -> None:
    """Print a human-readable rich table."""
    table = Table(title=escape(title))
    for h in headers:
        table.add_column(escape(h))
    for row in rows:  # escaped: units in square brackets ([kN], [m]) are not rich markup
        table.add_row(*[escape(f"{v:.4g}" if isinstance(v, float) else str(v)) for v in row])
    console.print(table)


def check_threads(threads: int | None, option: str = "--threads") -> int | None:
    """``threads`` if None or 1 to ``os.cpu_count()``; more threads than cores is refused (it
    would only slow the run down), as is fewer than one."""
    import os

    from ..errors import InputError

    if threads is None:
        return None
    cores = os.cpu_count() or 1
    if not 1 <= threads <= cores:
        raise InputError(field=option, value=threads, allowed=f"1 to {cores} (this machine's cores)")
    return threads


def check_scheduler(address: str | None) -> None:
    """Refuse a ``--scheduler`` that is not a Dask address; for a remote one, one warning line on
    stderr: a Dask scheduler runs the code it is sent."""
    from ..errors import InputError

    if address is not None and address != "local" and not address.startswith(
            ("tcp://", "tls://", "inproc://")):
        raise InputError(field="--scheduler", value=address,
                         allowed="a Dask scheduler address: tcp://host:port, tls://host:port or inproc://")
    if address and address != "local":
        typer.echo(f"warning: --scheduler {address}: a Dask scheduler runs the code it is sent "
                   "(pickled tasks) and sends code back; connect only to a scheduler you control",
                   err=True)
