"""The one check of an output path, made by every command before any work starts.

A command that writes a folder (``--out``, ``--vtk``, ``--cache``) calls
:func:`check_output_dir`; one that writes a single file (``--plot x.png``, a motion
CSV) calls :func:`check_output_file`. Both refuse, with one
:class:`~wheelloader.errors.InputError` naming the option and the path:

* a folder path that is an existing file, or a file path that is an existing folder;
* a path below an existing file (its parent cannot be a folder), a broken or looping
  symbolic link;
* a place that cannot be written (the nearest existing folder is not writable).

Missing parent folders are allowed: the writers create them (``mkdir -p``). Nothing is
created here, so a command refused later leaves no empty folder behind.

:func:`failure_checkpoints_in` names the folder where a DEM run that stops on an error
saves its checkpoint (the CLI uses the command's output folder), so it lands beside
the run's other outputs and never in the current directory.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
from collections.abc import Iterator
from pathlib import Path

from .errors import InputError

__all__ = ["check_output_dir", "make_output_dir", "check_output_file", "failure_checkpoints_in",
           "failure_folder"]


def _nearest_existing(path: Path, option: str, given: Path) -> Path:
    current = path
    while not current.exists() and current != current.parent:
        _check_link(current, option, given)  # a broken link on the way cannot become a folder
        current = current.parent
    return current


def _check_link(path: Path, option: str, given: Path | None = None) -> None:
    """A symbolic link whose target is missing or loops cannot be written through."""
    if os.path.lexists(path) and not path.exists():
        where = "" if given is None else f" ({path} is one)"
        raise InputError(field=option, value=str(given or path),
                         allowed=f"a path not through a broken or looping symbolic link{where}")


def _check_creatable(path: Path, option: str, what: str) -> None:
    """``path`` does not exist: its nearest existing ancestor must be a writable folder."""
    base = _nearest_existing(path.absolute().parent, option, path)
    if not base.is_dir():
        raise InputError(field=option, value=str(path),
                         allowed=f"{what} whose parent is a folder ({base} is a file)")
    if not os.access(base, os.W_OK | os.X_OK):
        raise InputError(field=option, value=str(path),
                         allowed=f"{what} in a writable place ({base} cannot be written)")


def check_output_dir(path: str | Path, option: str) -> Path:
    """Check that ``path`` can be the output folder of ``option`` (see the module doc).

    Returns ``path`` as a :class:`~pathlib.Path`; raises InputError otherwise.
    """
    path = Path(path)
    if str(path).strip() == "":
        raise InputError(field=option, value=str(path), allowed="a folder path (not empty)")
    _check_link(path, option)
    if path.exists():
        if not path.is_dir():
            raise InputError(field=option, value=str(path), allowed="a folder (this is a file)")
        if not os.access(path, os.W_OK | os.X_OK):
            raise InputError(field=option, value=str(path), allowed="a writable folder")
        return path
    _check_creatable(path, option, "a folder")
    return path


def make_output_dir(path: str | Path, option: str) -> Path:
    """:func:`check_output_dir`, then create the folder and write a probe file in it (the
    permission bits do not tell for root or on a read-only mount); InputError naming ``option``
    if it cannot be created or written. Returns the folder."""
    path = check_output_dir(path, option)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(field=option, value=str(path),
                         allowed=f"a folder that can be created ({exc.strerror})") from None
    probe = path / ".write-probe"
    try:
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise InputError(field=option, value=str(path),
                         allowed=f"a writable folder ({exc.strerror})") from None
    return path


def check_output_file(path: str | Path, option: str, suffix: str | None = None) -> Path:
    """Check that ``path`` can be the output file of ``option`` (see the module doc).

    ``suffix`` (e.g. ``".png"``), when given, is the file type the option writes; another
    suffix is refused, so no ``NAME.png`` is written beside the path that was asked for.
    Returns ``path``; raises InputError otherwise.
    """
    path = Path(path)
    if str(path).strip() == "" or path.name in ("", ".", ".."):
        raise InputError(field=option, value=str(path), allowed="a file path")
    _check_link(path, option)
    if path.is_dir():
        raise InputError(field=option, value=str(path),
                         allowed=f"a file path{f' ending in {suffix}' if suffix else ''} (this is a folder)")
    if suffix is not None and path.suffix.lower() != suffix:
        raise InputError(field=option, value=str(path), allowed=f"a file path ending in {suffix}")
    if path.exists():
        if not os.access(path, os.W_OK):
            raise InputError(field=option, value=str(path), allowed="a writable file")
        return path
    _check_creatable(path, option, "a file")
    return path


_FAILURE_DIR: contextvars.ContextVar[Path | None] = contextvars.ContextVar("failure_dir", default=None)


def failure_folder() -> Path | None:
    """The folder set by the innermost :func:`failure_checkpoints_in`, or None."""
    return _FAILURE_DIR.get()


@contextlib.contextmanager
def failure_checkpoints_in(folder: str | Path | None) -> Iterator[None]:
    """Within the block, a simulation with ``failure_dir="auto"`` that stops on an error saves
    its checkpoint in ``folder`` (a run's output folder) instead of the temp dir."""
    token = _FAILURE_DIR.set(None if folder is None else Path(folder))
    try:
        yield
    finally:
        _FAILURE_DIR.reset(token)
