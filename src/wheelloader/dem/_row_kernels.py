"""Row helpers of the compiled kernels (numba): write or add a 3-vector to row ``i`` of an
(n, 3) array.

They are inlined into the calling kernel (``inline="always"``), so they compile to the same
three element operations, in the same order, as written out by hand; they take the
caller's fastmath flags. Units are the caller's (forces [N], torques [N m], lengths [m]).
"""

from __future__ import annotations

from numba import njit


@njit(inline="always", cache=True)
def set_row3(a, i, x, y, z):
    """``a[i, 0], a[i, 1], a[i, 2] = x, y, z``."""
    a[i, 0] = x
    a[i, 1] = y
    a[i, 2] = z


@njit(inline="always", cache=True)
def add_row3(a, i, x, y, z):
    """``a[i, 0] += x``, ``a[i, 1] += y``, ``a[i, 2] += z``."""
    a[i, 0] += x
    a[i, 1] += y
    a[i, 2] += z
