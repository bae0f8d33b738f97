"""Reading small CSV tables of measurements with row-exact error messages.

A table is described by a list of :class:`Column` specs (name, unit, range,
required or optional, text or number). :func:`read_csv` returns the columns as
numpy arrays (text columns as lists of str) and raises
:class:`~wheelloader.errors.InputError` for an empty file, a missing column, a
non-numeric or non-finite cell, or a value out of range, naming the file, the
row number (1-based data rows, header excluded) and the column. It is the one CSV
reader of the package: a UTF-8 byte-order mark (as Excel writes it) is stripped,
a header naming a column twice is refused, rows keyed by ``key`` columns may not
repeat (a duplicate or a conflicting row is refused, naming both rows), and columns
that exclude each other (``exclusive``) may not both be present.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError, short_repr
from .validation import PLAUSIBLE_MAGNITUDE, bounds_text, in_range

__all__ = ["Column", "read_csv", "csv_header", "MAX_CSV_BYTES"]

MAX_CSV_BYTES = 256 * 1024 * 1024
"""Largest CSV file read [bytes] (measurement tables are kilobytes; a time series megabytes)."""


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
        text = f"expected {rng}" + (f" [{self.unit}]" if self.unit else "")
        if self.lt is None and self.le is None:
            text += f", at most {PLAUSIBLE_MAGNITUDE:g} in magnitude"
        return text

    def check(self, value: float) -> bool:
        """True if ``value`` is finite, within the column's range and at most
        :data:`~wheelloader.validation.PLAUSIBLE_MAGNITUDE` in magnitude."""
        return in_range(value, gt=self.gt, ge=self.ge, lt=self.lt, le=self.le) and (
            abs(value) <= PLAUSIBLE_MAGNITUDE)


def _lines(path: Path) -> list[str]:
    """The data lines of ``path`` (BOM stripped; blank and ``#`` comment lines dropped)."""
    src = str(path)
    try:
        if path.exists() and not path.is_file() and not path.is_dir():
            # a pipe or a device (/dev/zero) would block or never end
            raise InputError(f"{src}: not a regular file (a pipe or a device); give a CSV file")
        size = path.stat().st_size
        if size > MAX_CSV_BYTES:
            raise InputError(f"{src}: file is {size} bytes, at most {MAX_CSV_BYTES} are read")
        with path.open(newline="", encoding="utf-8-sig") as fh:
            return [ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
    except FileNotFoundError:
        raise InputError(f"{src}: file not found") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{src}: not UTF-8 text (byte {exc.start} is "
                         f"{exc.object[exc.start:exc.start + 1]!r}); "
                         "save the table as UTF-8 CSV") from None
    except (IsADirectoryError, PermissionError) as exc:
        raise InputError(f"{src}: cannot read ({exc.__class__.__name__})") from None
    except csv.Error as exc:
        raise InputError(f"{src}: not a CSV file ({exc})") from None
    except OSError as exc:
        raise InputError(f"{src}: cannot read ({exc.strerror or exc.__class__.__name__})") from None


def csv_header(path: str | Path) -> list[str]:
    """The column names of a CSV file as :func:`read_csv` reads them (stripped, BOM removed)."""
    lines = _lines(Path(path))
    return [h.strip() for h in next(csv.reader(lines[:1]))] if lines else []


def read_csv(
    path: str | Path,
    columns: Sequence[Column],
    *,
    increasing: str | None = None,
    min_rows: int = 1,
    key: Sequence[str] = (),
    exclusive: Sequence[tuple[str, str]] = (),
) -> dict[str, np.ndarray | list[str]]:
    """Read ``path`` and validate it against ``columns`` (values in each column's SI unit).

    ``increasing`` names a numeric column that must be strictly increasing (a
    time or distance axis). Lines starting with ``#`` are comments. Optional
    columns that are absent, or empty in a row, come back as NaN. ``key`` names
    the columns that identify a row (a loader's name): two rows with the same key
    are refused, whether they repeat or contradict each other. Each pair in
    ``exclusive`` names two columns of which at most one may be given.
    Returns a dict column name -> array (float64) or list of str.
    """
    path = Path(path)
    src = str(path)
    lines = _lines(path)
    if not lines:
        raise InputError(f"{src}: file is empty (expected a header row and data rows)")
    reader = csv.reader(lines)
    try:
        header = [h.strip() for h in next(reader)]
    except csv.Error as exc:
        raise InputError(f"{src}: not a CSV file ({exc})") from None
    repeated = sorted({h for h in header if header.count(h) > 1})
    if repeated:
        raise InputError(field="header", value=", ".join(repeated), source=src,
                         allowed="each column named once (this name is repeated)")
    for a, b in exclusive:
        if a in header and b in header:
            raise InputError(field=f"{a}/{b}", value="both columns", source=src,
                             allowed=f"give {a} or {b}, not both")
    for col in columns:
        if col.required and col.name not in header:
            hint = next((f"; the header is separated by '{sep}', use commas" for sep in ";\t|"
                         if len(header) == 1 and sep in header[0]), "")
            raise InputError(
                f"{src}: missing column '{col.name}' (columns present: "
                f"{short_repr(', '.join(header), 200)}{hint})"
            )
    index = {name: i for i, name in enumerate(header)}
    out: dict[str, list] = {c.name: [] for c in columns}
    n_rows = 0
    keys: dict[tuple[str, ...], tuple[int, list[str]]] = {}
    rows = enumerate(reader, start=1)
    while True:
        try:
            row_no, row = next(rows)
        except StopIteration:
            break
        except csv.Error as exc:
            raise InputError(f"{src}, row {n_rows + 1}: not valid CSV ({exc})") from None
        n_rows += 1
        if key and len(row) == len(header):
            ident = tuple(row[index[k]].strip() for k in key if k in index)
            if ident in keys:
                first, other = keys[ident]
                same = [c.strip() for c in other] == [c.strip() for c in row]
                raise InputError(
                    field="/".join(key), value=ident[0] if len(ident) == 1 else ident, source=src,
                    row=row_no, allowed=f"one row per {'/'.join(key)} (row {first} has the same "
                    + ("values: a duplicate)" if same else "key with different values: a conflict)"))
            keys[ident] = (row_no, row)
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
