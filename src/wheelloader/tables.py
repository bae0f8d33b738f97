"""Reading small CSV tables of measurements with row-exact error messages.

A table is described by a list of :class:`Column` specs (name, unit, range,
required or optional, text or number). :func:`read_csv` returns the columns as
numpy arrays (text columns as lists of str) and raises
:class:`~wheelloader.errors.InputError` for an empty file, a missing column, a
non-numeric or non-finite cell, or a value out of range, naming the file, the
row number (1-based data rows, header excluded) and the column.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError
from .validation import bounds_text, in_range

__all__ = ["Column", "read_csv"]


@dataclass(frozen=True)
class Column:
    """One CSV column: ``name``, SI ``unit`` (``""`` for text), range, and whether it is required."""

    name: str
    unit: str = ""
    required: bool = True
    text: bool = False
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None

    def allowed(self) -> str:
        """What the column accepts, e.g. ``expected > 0 [m]`` (its range in its SI unit)."""
        if self.text:
            return "a non-empty text"
        rng = bounds_text(self.gt, self.ge, self.lt, self.le)
        return f"expected {rng}" + (f" [{self.unit}]" if self.unit else "")

    def check(self, value: float) -> bool:
        """True if ``value`` is finite and within the column's range."""
        return in_range(value, gt=self.gt, ge=self.ge, lt=self.lt, le=self.le)


def read_csv(
    path: str | Path,
    columns: Sequence[Column],
    *,
    increasing: str | None = None,
    min_rows: int = 1,
) -> dict[str, np.ndarray | list[str]]:
    """Read ``path`` and validate it against ``columns`` (values in each column's SI unit).

    ``increasing`` names a numeric column that must be strictly increasing (a
    time or distance axis). Lines starting with ``#`` are comments. Optional
    columns that are absent, or empty in a row, come back as NaN.
    Returns a dict column name -> array (float64) or list of str.
    """
    path = Path(path)
    src = str(path)
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            lines = [ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
    except FileNotFoundError:
        raise InputError(f"{src}: file not found") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise InputError(f"{src}: cannot read ({exc.__class__.__name__})") from None
    if not lines:
        raise InputError(f"{src}: file is empty (expected a header row and data rows)")
    reader = csv.reader(lines)
    header = [h.strip() for h in next(reader)]
    for col in columns:
        if col.required and col.name not in header:
            raise InputError(
                f"{src}: missing column '{col.name}' (columns present: {', '.join(header)})"
            )
    index = {name: i for i, name in enumerate(header)}
    out: dict[str, list] = {c.name: [] for c in columns}
    n_rows = 0
    for row_no, row in enumerate(reader, start=1):
        n_rows += 1
        if len(row) != len(header):
            raise InputError(
                f"{src}, row {row_no}: has {len(row)} fields, the header has {len(header)}"
            )
        for col in columns:
            if col.name not in index:
                out[col.name].append("" if col.text else math.nan)
                continue
            cell = row[index[col.name]].strip()
            if col.text:
                if col.required and not cell:
                    raise InputError(field=col.name, value=cell, allowed=col.allowed(), source=src,
                                     row=row_no)
                out[col.name].append(cell)
                continue
            if not cell and not col.required:
                out[col.name].append(math.nan)
                continue
            try:
                value = float(cell)
            except ValueError:
                raise InputError(
                    field=col.name, value=cell, allowed=col.allowed(), source=src, row=row_no
                ) from None
            if not col.check(value):
                raise InputError(
                    field=col.name, value=value, allowed=col.allowed(), source=src, row=row_no
                )
            out[col.name].append(value)
    if n_rows < min_rows:
        raise InputError(f"{src}: has {n_rows} data rows, at least {min_rows} needed")
    result: dict[str, np.ndarray | list[str]] = {}
    for col in columns:
        result[col.name] = out[col.name] if col.text else np.asarray(out[col.name], dtype=float)
    if increasing is not None:
        axis = np.asarray(result[increasing])
        bad = np.nonzero(np.diff(axis) <= 0)[0]
        if bad.size:
            i = int(bad[0]) + 2
            raise InputError(
                field=increasing, value=float(axis[i - 1]), source=src, row=i,
                allowed=f"must be strictly increasing (previous row has {axis[i - 2]:g})",
            )
    return result
