"""ISO 7546 capacity of a bucket given as a triangle mesh (a user's CAD bucket, STL).

The mesh must be in the bucket body frame (x along the floor towards the cutting edge,
z up, y across the width, metres) and carry no teeth (ISO 7546 clause 3.1 ignores them).
Method: the cutting edge is the foremost vertex; the top of the back is the vertex seen
highest from it (the strike line is the upper tangent from the tip); the mesh is
rotated so the strike line is horizontal and vertical rays are cast downward from the
strike plane on a grid of ``spacing``; the struck volume is the sum of the ray depths to
the first surface below the plane times the cell area (midpoint rule). The inner width
is the width of the ray band that reaches the floor at mid-opening. Heaped volume adds
the 2:1 top volume. Accuracy: the error is of order (perimeter of the opening) x
(spacing) x (mean depth) plus the plate thickness at the top edge; on the parametric
catalog buckets, spacing 0.01 m gives the struck volume within 1 % (tests/bucket).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..constants import STEEL_DENSITY
from ..errors import InputError
from ..validation import check_range
from .geometry import heap_volume

__all__ = ["mesh_capacity", "load_stl", "MAX_RAYS", "shell_mass"]

MAX_EXTENT = 20.0
"""Largest bucket mesh [m] across (the 35 t class is 4.1 m wide); larger is a unit mistake."""
MIN_RAYS_ACROSS = 20
"""Fewest rays along the strike line and across the width (coarser misses the curved back)."""
MAX_RAYS = 20_000_000
"""Largest ray grid mesh_capacity casts (memory ~ 8 bytes per ray, plus per-triangle blocks)."""


def load_stl(path: str | Path):
    """Read an STL file (metres, body frame) as a trimesh.Trimesh; InputError if unusable
    (:func:`wheelloader.dem.stl.load_trimesh`) or larger than a bucket (:data:`MAX_EXTENT`)."""
    from ..dem.stl import load_trimesh

    mesh = load_trimesh(path)
    _check_extent(np.asarray(mesh.vertices, dtype=float), str(path))
    return mesh


def _check_extent(v: np.ndarray, source: str | None) -> float:
    extent = float(np.max(v.max(axis=0) - v.min(axis=0)))
    if extent > MAX_EXTENT:
        hint = " (an STL in millimetres? scale it by 0.001)" if extent > 1000 * 0.05 else ""
        raise InputError(field="mesh size", value=f"{extent:.4g} m", source=source,
                         allowed=f"a bucket at most {MAX_EXTENT:g} m across, coordinates in metres{hint}")
    return extent


def mesh_capacity(mesh, *, spacing: float = 0.01, inner_width: float | None = None,
                  source: str | None = None) -> dict[str, float]:
    """Struck and heaped capacity [m^3] of a bucket mesh by ray casting (see module doc).

    Returns ``struck_capacity_m3``, ``heaped_capacity_m3``, ``strike_length_m``,
    ``inner_width_m`` (given or detected) and ``spacing_m``. ``source`` (the file) is named in
    errors: a mesh larger than :data:`MAX_EXTENT`, a ``spacing`` coarser than
    :data:`MIN_RAYS_ACROSS` rays, a hole below the opening.
    """
    check_range("spacing", spacing, gt=0, unit="m")
    v = np.asarray(mesh.vertices, dtype=float)
    f = np.asarray(mesh.faces, dtype=np.int64)
    if len(f) == 0:
        raise InputError(field="mesh", value=0, allowed="a mesh with triangles")
    _check_extent(v, source)
    x, z = v[:, 0], v[:, 2]
    x_tip = x.max()
    on_tip = x >= x_tip - 1e-9
    tip = np.array([x_tip, z[on_tip].max()])
    behind = x < x_tip - 1e-6
    if not behind.any():
        raise InputError(field="mesh", value="flat", allowed="a bucket extending behind its cutting edge")
    elev = np.arctan2(z[behind] - tip[1], x_tip - x[behind])
    k = np.nonzero(behind)[0][int(np.argmax(elev))]
    top = np.array([x[k], z[k]])
    b = float(np.linalg.norm(top - tip))
    # rotate about the tip so that tip -> top points along -x (strike line horizontal)
    ang = math.atan2(top[1] - tip[1], tip[0] - top[0])
    c, s = math.cos(ang), math.sin(ang)
    dx, dz = x - tip[0], z - tip[1]
    xr = c * dx - s * dz
    zr = s * dx + c * dz
    y = v[:, 1]
    y0, y1 = y.min(), y.max()
    coarsest = min(b, y1 - y0) / MIN_RAYS_ACROSS
    if spacing > coarsest:
        raise InputError(field="spacing", value=spacing, source=source, allowed=(
            f"at most {coarsest:.3g} m for this mesh ({MIN_RAYS_ACROSS} rays along the "
            f"{b:.3g} m strike line and across the {y1 - y0:.3g} m width)"))
    nx = max(1, int(math.ceil(b / spacing)))
    ny = max(1, int(math.ceil((y1 - y0) / spacing)))
    if nx * ny > MAX_RAYS:
        finest = math.sqrt(b * (y1 - y0) / MAX_RAYS)
        raise InputError(field="spacing", value=spacing,
                         allowed=f"must be >= {finest:.3g} m for this mesh (at most {MAX_RAYS:.0e} rays)")
    hx, hy = b / nx, (y1 - y0) / ny
    gx = -b + (np.arange(nx) + 0.5) * hx
    gy = y0 + (np.arange(ny) + 0.5) * hy
    best = np.full((nx, ny), -np.inf)
    tol = 1e-9
    for tri in f:
        px, py, pz = xr[tri], y[tri], zr[tri]
        i0, i1 = int(np.searchsorted(gx, px.min())), int(np.searchsorted(gx, px.max(), side="right"))
        j0, j1 = int(np.searchsorted(gy, py.min())), int(np.searchsorted(gy, py.max(), side="right"))
        if i0 >= i1 or j0 >= j1 or pz.min() > tol:
            continue
        det = (py[1] - py[2]) * (px[0] - px[2]) + (px[2] - px[1]) * (py[0] - py[2])
        if abs(det) < 1e-15:
            continue  # vertical triangle: a ray grazes it, the neighbours decide
        X, Y = np.meshgrid(gx[i0:i1], gy[j0:j1], indexing="ij")
        l0 = ((py[1] - py[2]) * (X - px[2]) + (px[2] - px[1]) * (Y - py[2])) / det
        l1 = ((py[2] - py[0]) * (X - px[2]) + (px[0] - px[2]) * (Y - py[2])) / det
        l2 = 1.0 - l0 - l1
        inside = (l0 >= -1e-12) & (l1 >= -1e-12) & (l2 >= -1e-12)
        zz = l0 * pz[0] + l1 * pz[1] + l2 * pz[2]
        ok = inside & (zz <= tol)
        sub = best[i0:i1, j0:j1]
        sub[ok] = np.maximum(sub[ok], zz[ok])
    # rays in the middle of the opening that hit nothing: the mesh has a hole (open floor)
    core = ~np.isfinite(best[nx // 4: nx - nx // 4, ny // 4: ny - ny // 4])
    if core.size and core.mean() > 0.01:
        raise InputError(field="mesh", source=source,
                         value=f"{core.mean():.0%} of the rays in the middle of the opening hit no surface",
                         allowed="a bucket mesh closed below its opening (no holes in "
                         "the floor or back)")
    depth = np.where(np.isfinite(best), -best, 0.0)
    depth = np.clip(depth, 0.0, None)
    struck = float(depth.sum() * hx * hy)
    if inner_width is None:
        mid = depth[nx // 2]
        inner_width = float(np.count_nonzero(mid > 0.5 * mid.max()) * hy) if mid.max() > 0 else 0.0
    return {"struck_capacity_m3": struck, "heaped_capacity_m3": struck + heap_volume(b, inner_width),
            "strike_length_m": b, "inner_width_m": inner_width, "spacing_m": spacing}


def shell_mass(mesh, density: float = STEEL_DENSITY) -> float | None:
    """Mass [kg] of a closed bucket mesh of solid plate: enclosed volume [m^3] times ``density``
    [kg/m^3]; None if the mesh is not watertight (its volume is then undefined)."""
    check_range("density", density, gt=0, unit="kg/m^3")
    return float(abs(mesh.volume) * density) if mesh.is_watertight else None
