"""Triangle meshes of simple shapes for mesh walls: a closed box and a flat grid (SI units, m).

Vertices are ``(n, 3)`` float64, faces ``(m, 3)`` int64 indices, the face normal by the
right-hand rule (a, b, c). Both are importable from :mod:`wheelloader.dem.mesh` as well.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from wheelloader.errors import InputError

__all__ = ["box_mesh", "flat_grid_mesh"]


def box_mesh(lo: Any, hi: Any, inward: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Closed axis-aligned box ``[lo, hi]`` [m] as 8 vertices and 12 triangles (two per side).

    With ``inward=True`` every face normal (right-hand rule) points into the box, as for the
    walls of a container; ``inward=False`` gives outward normals. Returns
    ``(vertices (8, 3) float64, faces (12, 3) int64)``.
    """
    lo_a = np.asarray(lo, dtype=np.float64)
    hi_a = np.asarray(hi, dtype=np.float64)
    if lo_a.shape != (3,) or hi_a.shape != (3,) or not np.all(np.isfinite(lo_a) & np.isfinite(hi_a)):
        raise InputError(field="lo/hi", value=(lo, hi), allowed="must be two finite 3-vectors [m]")
    if np.any(hi_a <= lo_a):
        raise InputError(field="hi", value=tuple(hi_a), allowed=f"must be > lo = {tuple(lo_a)} on every axis")
    # vertex i has bits (x, y, z) = (i & 1, i >> 1 & 1, i >> 2 & 1)
    bits = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=np.float64)
    vertices = lo_a + bits * (hi_a - lo_a)
    # outward-facing quads (counter-clockwise seen from outside)
    quads = [
        (0, 2, 3, 1),  # z = lo
        (4, 5, 7, 6),  # z = hi
        (0, 1, 5, 4),  # y = lo
        (2, 6, 7, 3),  # y = hi
        (0, 4, 6, 2),  # x = lo
        (1, 3, 7, 5),  # x = hi
    ]
    faces = []
    for a, b, c, d in quads:
        faces.append((a, b, c))
        faces.append((a, c, d))
    f = np.array(faces, dtype=np.int64)
    if inward:
        f = f[:, ::-1].copy()
    return vertices, np.ascontiguousarray(f)


def flat_grid_mesh(lo_xy: Any, hi_xy: Any, z: float, nx: int, ny: int) -> tuple[np.ndarray, np.ndarray]:
    """Flat rectangle ``[lo_xy, hi_xy]`` at height ``z`` [m], split into ``nx * ny`` squares
    of two triangles each (2 nx ny triangles, normals +z). Returns ``(vertices ((nx+1)(ny+1), 3),
    faces (2 nx ny, 3) int64)``; vertex ``(i, j)`` (i along x) has index ``j * (nx + 1) + i``."""
    lo = np.asarray(lo_xy, dtype=np.float64)
    hi = np.asarray(hi_xy, dtype=np.float64)
    if lo.shape != (2,) or hi.shape != (2,) or not np.all(np.isfinite(lo) & np.isfinite(hi)):
        raise InputError(
            field="lo_xy/hi_xy", value=(lo_xy, hi_xy), allowed="must be two finite 2-vectors [m]"
        )
    if np.any(hi <= lo):
        raise InputError(field="hi_xy", value=tuple(hi), allowed=f"must be > lo_xy = {tuple(lo)}")
    for field, val in (("nx", nx), ("ny", ny)):
        if isinstance(val, bool) or not isinstance(val, (int, np.integer)) or val < 1:
            raise InputError(field=field, value=val, allowed="must be an integer >= 1")
    if not np.isfinite(float(z)):
        raise InputError(field="z", value=z, allowed="must be finite [m]")
    xs = np.linspace(lo[0], hi[0], nx + 1)
    ys = np.linspace(lo[1], hi[1], ny + 1)
    gx, gy = np.meshgrid(xs, ys)  # (ny+1, nx+1)
    vertices = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, float(z))])
    j, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    v00 = (j * (nx + 1) + i).ravel()
    v10 = v00 + 1
    v01 = v00 + nx + 1
    v11 = v01 + 1
    faces = np.empty((2 * nx * ny, 3), dtype=np.int64)
    faces[0::2] = np.column_stack([v00, v10, v11])
    faces[1::2] = np.column_stack([v00, v11, v01])
    return vertices, faces
