"""One input-validation helper for numbers: finite, inside a range, with the standard message.

Config fields (:func:`wheelloader.config.quantity`), CSV columns
(:class:`wheelloader.tables.Column`) and the arguments of library functions state their range
the same way (``gt``/``ge``/``lt``/``le`` bounds in the SI unit of the value) and fail with the
one-line message of :func:`wheelloader.errors.describe_bad_value`.
"""

from __future__ import annotations

import math
from typing import Any

from .errors import InputError

__all__ = ["in_range", "interval_text", "bounds_text", "check_range", "PLAUSIBLE_MAGNITUDE"]

PLAUSIBLE_MAGNITUDE = 1e13
"""Largest magnitude of any physical number read from a file or the command line (SI units):
above every real modulus (steel 2e11 Pa), force or mass of a loader, so only typing errors
such as 1e300 fail."""


def in_range(
    value: float,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
) -> bool:
    """True if ``value`` is a finite number within every given bound (value and bounds in the
    same SI unit)."""
    try:
        finite = math.isfinite(value)
    except TypeError:
        return False
    return (
        finite
        and (gt is None or value > gt)
        and (ge is None or value >= ge)
        and (lt is None or value < lt)
        and (le is None or value <= le)
    )


def interval_text(
    gt: float | None = None, ge: float | None = None, lt: float | None = None, le: float | None = None
) -> str:
    """The bounds (SI, the unit of the value) as an interval, e.g. ``(0, 1]`` or ``[0, inf)``."""
    lo = f"({gt:g}" if gt is not None else (f"[{ge:g}" if ge is not None else "(-inf")
    hi = f"{lt:g})" if lt is not None else (f"{le:g}]" if le is not None else "inf)")
    return f"{lo}, {hi}"


def bounds_text(
    gt: float | None = None, ge: float | None = None, lt: float | None = None, le: float | None = None
) -> str:
    """The bounds (SI, the unit of the value) as comparisons, e.g. ``> 0 and <= 5``;
    ``any finite number`` without bounds."""
    parts = [f"{op} {bound:g}" for op, bound in ((">", gt), (">=", ge), ("<", lt), ("<=", le))
             if bound is not None]
    return " and ".join(parts) if parts else "any finite number"


def _allowed(unit: str, gt: float | None, ge: float | None, lt: float | None, le: float | None) -> str:
    lower = [b for b in (gt, ge) if b is not None]
    upper = [b for b in (lt, le) if b is not None]
    text = f"in {interval_text(gt, ge, lt, le)}" if lower and upper else bounds_text(gt, ge, lt, le)
    return f"must be {text}" + (f" {unit}" if unit else "")


def check_range(
    field: str,
    value: Any,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    unit: str = "",
    source: str | None = None,
    row: int | None = None,
) -> Any:
    """Return ``value`` if it is a finite number within the bounds, else raise InputError.

    ``unit`` is the SI unit of the value and the bounds (``""`` for a dimensionless one); the
    message reads e.g. ``dt = 2.0 is not allowed; must be in (0, 1] s``.
    """
    if not in_range(value, gt=gt, ge=ge, lt=lt, le=le):
        raise InputError(field=field, value=value, allowed=_allowed(unit, gt, ge, lt, le),
                         source=source, row=row)
    return value
