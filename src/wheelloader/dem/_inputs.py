"""Input checks shared by the DEM modules: 3-vectors and (n, 3) point arrays [m, m/s, ...].

Each check returns a float64 array or raises :class:`~wheelloader.errors.InputError`
naming the field, so a user sees which argument was wrong and why.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["vec3", "points"]


def vec3(name: str, value: Any) -> np.ndarray:
    """``value`` as a finite float64 (3,) vector (in the units of the field ``name``)."""
    try:
        v = np.asarray(value, dtype=np.float64).reshape(3)
    except (TypeError, ValueError):
        raise InputError(field=name, value=value, allowed="must be 3 numbers (x, y, z)") from None
    if not np.all(np.isfinite(v)):
        raise InputError(field=name, value=v.tolist(), allowed="must be finite")
    return v


def points(name: str, value: Any, n: int | None = None) -> np.ndarray:
    """``value`` as a C-contiguous finite float64 (n, 3) array; one point (3,) becomes (1, 3).

    ``n`` fixes the number of rows when given.
    """
    try:
        a = np.array(value, dtype=np.float64, ndmin=2)
    except (TypeError, ValueError):
        raise InputError(field=name, value=value, allowed="must be an (n, 3) array of numbers") from None
    if a.ndim != 2 or a.shape[1] != 3 or (n is not None and a.shape[0] != n):
        raise InputError(
            field=name, value=a.shape, allowed=f"must have shape ({n if n is not None else 'n'}, 3)"
        )
    bad = np.flatnonzero(~np.all(np.isfinite(a), axis=1))
    if bad.size:
        raise InputError(field=f"{name}[{bad[0]}]", value=a[bad[0]].tolist(), allowed="must be finite")
    return np.ascontiguousarray(a)
