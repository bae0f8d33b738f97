"""Insertion regions and random loose packing of spheres (or clump bounding spheres).

Regions (all lengths in m, volumes in m^3):

- :class:`BoxRegion` -- an axis-aligned box ``[lo, hi]``;
- :class:`CylinderRegion` -- a cylinder with axis +z, from ``base_center`` up ``height``;
- :class:`MeshRegion` -- the inside of a closed (watertight) triangle mesh.

Each offers ``contains(points)``, ``inset_contains(points, margin)`` (inside with at least
``margin`` clearance from the boundary), ``bounds`` and ``volume``.

:func:`random_loose_packing` places spheres by *random sequential addition* (RSA): each
sphere gets up to ``max_attempts_per_particle`` uniformly random trial centres inside the
region shrunk by its radius, and keeps the first that overlaps no sphere placed before (nor
any existing sphere). Overlap tests use a uniform cell grid (cell >= the largest diameter),
so a trial costs O(1); the loop is compiled with numba. RSA of equal spheres saturates at a
solid fraction of 0.3828 in 3-D (Torquato, Uche & Stillinger, Phys. Rev. E 74 (2006) 061308);
with a finite number of attempts a fill reaches somewhat less (0.3-0.37), a loose packing
that a pour then compacts.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any

import numpy as np
from numba import njit, prange

from wheelloader.dem.distributions import SizeDistribution, as_rng
from wheelloader.errors import InputError

from ._inputs import points as _points
from ._inputs import vec3 as _vec3
from .mesh import _cell_of

__all__ = [
    "Region",
    "BoxRegion",
    "CylinderRegion",
    "MeshRegion",
    "random_quaternions",
    "random_loose_packing",
    "count_for_volume",
]

_KIND_BOX, _KIND_CYLINDER, _KIND_MESH = 0, 1, 2


def _margins(margin: Any, n: int) -> np.ndarray:
    m = np.asarray(margin, dtype=np.float64)
    if m.ndim == 0:
        m = np.full(n, float(m))
    if m.shape != (n,):
        raise InputError(field="margin", value=m.shape, allowed=f"must be a number or shape ({n},) [m]")
    if not np.all(np.isfinite(m)):
        raise InputError(field="margin", value="non-finite", allowed="must be finite [m]")
    return np.ascontiguousarray(m)


class Region(ABC):
    """A closed region of space for inserting particles (lengths in m)."""

    _kind: int

    @property
    @abstractmethod
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounding box ``(lo (3,), hi (3,))`` [m]."""

    @property
    @abstractmethod
    def volume(self) -> float:
        """Volume of the region [m^3]."""

    @abstractmethod
    def inset_contains(self, points: Any, margin: Any) -> np.ndarray:
        """True where a point lies inside with at least ``margin`` [m] clearance to the boundary.

        ``margin`` is one number or one per point (shape (n,)); a sphere of radius r centred
        at p lies fully inside iff ``inset_contains(p, r)``.
        """

    def contains(self, points: Any) -> np.ndarray:
        """True where a point (row of ``points`` (n, 3) [m]) lies inside the region."""
        p = _points("points", points)
        return self.inset_contains(p, 0.0)

    def _packing_params(self) -> tuple[np.ndarray, np.ndarray]:
        """(float parameters, triangles (m,3,3)) describing the region to the numba kernel."""
        raise NotImplementedError


class BoxRegion(Region):
    """Axis-aligned box with corners ``lo`` and ``hi`` [m] (lo < hi on every axis)."""

    _kind = _KIND_BOX

    def __init__(self, lo: Any, hi: Any) -> None:
        self.lo = _vec3("BoxRegion.lo", lo)
        self.hi = _vec3("BoxRegion.hi", hi)
        if np.any(self.hi <= self.lo):
            raise InputError(field="BoxRegion.hi", value=self.hi.tolist(),
                             allowed=f"must exceed lo = {self.lo.tolist()} on every axis")

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.lo.copy(), self.hi.copy()

    @property
    def volume(self) -> float:
        return float(np.prod(self.hi - self.lo))

    def inset_contains(self, points: Any, margin: Any) -> np.ndarray:
        p = _points("points", points)
        m = _margins(margin, p.shape[0])[:, None]
        return np.all((p - self.lo >= m) & (self.hi - p >= m), axis=1)

    def _packing_params(self) -> tuple[np.ndarray, np.ndarray]:
        return np.concatenate((self.lo, self.hi)), np.zeros((0, 3, 3))

    def __repr__(self) -> str:
        return f"BoxRegion(lo={self.lo.tolist()}, hi={self.hi.tolist()})"


class CylinderRegion(Region):
    """Upright cylinder (axis +z): base disc centred at ``base_center`` [m], ``radius`` and
    ``height`` [m] (both > 0)."""

    _kind = _KIND_CYLINDER

    def __init__(self, base_center: Any, radius: float, height: float) -> None:
        self.base_center = _vec3("CylinderRegion.base_center", base_center)
        for name, v in (("radius", radius), ("height", height)):
            if not (isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(v) and v > 0):
                raise InputError(field=f"CylinderRegion.{name}", value=v, allowed="must be finite and > 0 m")
        self.radius = float(radius)
        self.height = float(height)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        c, r = self.base_center, self.radius
        return np.array([c[0] - r, c[1] - r, c[2]]), np.array([c[0] + r, c[1] + r, c[2] + self.height])

    @property
    def volume(self) -> float:
        return math.pi * self.radius**2 * self.height

    def inset_contains(self, points: Any, margin: Any) -> np.ndarray:
        p = _points("points", points)
        m = _margins(margin, p.shape[0])
        d = p - self.base_center
        rho = np.hypot(d[:, 0], d[:, 1])
        return (rho <= self.radius - m) & (d[:, 2] >= m) & (d[:, 2] <= self.height - m)

    def _packing_params(self) -> tuple[np.ndarray, np.ndarray]:
        c = self.base_center
        return np.array([c[0], c[1], c[2], self.radius, self.height]), np.zeros((0, 3, 3))

    def __repr__(self) -> str:
        return (f"CylinderRegion(base_center={self.base_center.tolist()}, radius={self.radius}, "
                f"height={self.height})")


class MeshRegion(Region):
    """The inside of a closed triangle mesh: ``vertices`` (n, 3) [m], ``faces`` (m, 3) indices.

    The mesh must be watertight with consistent winding (checked with trimesh; an inward
    orientation is flipped). Containment uses the generalised winding number (sum of the
    triangles' solid angles / 4 pi), clearance the exact point-triangle distance; both are
    compiled loops over all triangles, so keep insertion meshes to a few thousand triangles.
    """

    _kind = _KIND_MESH

    def __init__(self, vertices: Any, faces: Any) -> None:
        import trimesh

        v = np.asarray(vertices, dtype=np.float64)
        f = np.asarray(faces)
        if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] < 4 or not np.all(np.isfinite(v)):
            raise InputError(field="MeshRegion.vertices", value=v.shape,
                             allowed="must be finite, shape (n >= 4, 3) [m]")
        if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] < 4 or not np.issubdtype(f.dtype, np.integer):
            raise InputError(field="MeshRegion.faces", value=f.shape,
                             allowed="must be integer vertex indices, shape (m >= 4, 3)")
        if f.min() < 0 or f.max() >= v.shape[0]:
            raise InputError(field="MeshRegion.faces", value=(int(f.min()), int(f.max())),
                             allowed=f"indices must lie in [0, {v.shape[0] - 1}]")
        mesh = trimesh.Trimesh(vertices=v, faces=f.astype(np.int64), process=True)
        if not mesh.is_watertight or not mesh.is_winding_consistent:
            raise InputError(field="MeshRegion.faces", value=f"{len(mesh.faces)} faces",
                             allowed="must form a closed (watertight), consistently wound surface")
        if mesh.volume < 0:
            mesh.invert()  # outward normals, so the winding number is +1 inside
        self.vertices = np.asarray(mesh.vertices, dtype=np.float64)
        self.faces = np.asarray(mesh.faces, dtype=np.int64)
        self._volume = float(mesh.volume)
        self._tris = np.ascontiguousarray(self.vertices[self.faces])

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.vertices.min(axis=0), self.vertices.max(axis=0)

    @property
    def volume(self) -> float:
        return self._volume

    def inset_contains(self, points: Any, margin: Any) -> np.ndarray:
        p = _points("points", points)
        m = _margins(margin, p.shape[0])
        out = np.zeros(p.shape[0], dtype=np.bool_)
        lo, hi = self.bounds
        box = np.all((p - lo >= m[:, None]) & (hi - p >= m[:, None]), axis=1)
        idx = np.flatnonzero(box)  # outside the bounding box: certainly outside the mesh
        if idx.size:
            out[idx] = _mesh_inset_many(p[idx], m[idx], self._tris)
        return out

    def _packing_params(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.bounds
        return np.concatenate((lo, hi)), self._tris

    def __repr__(self) -> str:
        return f"MeshRegion({self.vertices.shape[0]} vertices, {self.faces.shape[0]} faces)"


# --------------------------------------------------------------------------- compiled kernels


@njit(cache=True, inline="always")
def _sqdist_point_triangle(px, py, pz, tris, t):
    """Squared distance from point p to triangle t (Ericson, Real-Time Collision Detection 5.1.5)."""
    ax, ay, az = tris[t, 0, 0], tris[t, 0, 1], tris[t, 0, 2]
    bx, by, bz = tris[t, 1, 0], tris[t, 1, 1], tris[t, 1, 2]
    cx, cy, cz = tris[t, 2, 0], tris[t, 2, 1], tris[t, 2, 2]
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx - ax, cy - ay, cz - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        qx, qy, qz = ax, ay, az
    else:
        bpx, bpy, bpz = px - bx, py - by, pz - bz
        d3 = abx * bpx + aby * bpy + abz * bpz
        d4 = acx * bpx + acy * bpy + acz * bpz
        cpx, cpy, cpz = px - cx, py - cy, pz - cz
        d5 = abx * cpx + aby * cpy + abz * cpz
        d6 = acx * cpx + acy * cpy + acz * cpz
        vc = d1 * d4 - d3 * d2
        vb = d5 * d2 - d1 * d6
        va = d3 * d6 - d5 * d4
        if d3 >= 0.0 and d4 <= d3:
            qx, qy, qz = bx, by, bz
        elif vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
            v = d1 / (d1 - d3)
            qx, qy, qz = ax + v * abx, ay + v * aby, az + v * abz
        elif d6 >= 0.0 and d5 <= d6:
            qx, qy, qz = cx, cy, cz
        elif vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
            w = d2 / (d2 - d6)
            qx, qy, qz = ax + w * acx, ay + w * acy, az + w * acz
        elif va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
            w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
            qx, qy, qz = bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz)
        else:
            denom = 1.0 / (va + vb + vc)
            v = vb * denom
            w = vc * denom
            qx = ax + abx * v + acx * w
            qy = ay + aby * v + acy * w
            qz = az + abz * v + acz * w
    dx, dy, dz = px - qx, py - qy, pz - qz
    return dx * dx + dy * dy + dz * dz


@njit(cache=True, inline="always")
def _solid_angle(px, py, pz, tris, t):
    """Signed solid angle of triangle t seen from p (Van Oosterom & Strackee 1983) [sr]."""
    ax, ay, az = tris[t, 0, 0] - px, tris[t, 0, 1] - py, tris[t, 0, 2] - pz
    bx, by, bz = tris[t, 1, 0] - px, tris[t, 1, 1] - py, tris[t, 1, 2] - pz
    cx, cy, cz = tris[t, 2, 0] - px, tris[t, 2, 1] - py, tris[t, 2, 2] - pz
    la = math.sqrt(ax * ax + ay * ay + az * az)
    lb = math.sqrt(bx * bx + by * by + bz * bz)
    lc = math.sqrt(cx * cx + cy * cy + cz * cz)
    num = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)
    den = (la * lb * lc + (ax * bx + ay * by + az * bz) * lc + (ax * cx + ay * cy + az * cz) * lb
           + (bx * cx + by * cy + bz * cz) * la)
    return 2.0 * math.atan2(num, den)


@njit(cache=True)
def _mesh_inset_one(px, py, pz, margin, tris):
    """Inside the (outward-wound, closed) mesh with clearance >= margin [m]."""
    m2 = margin * margin
    omega = 0.0
    for t in range(tris.shape[0]):
        if margin > 0.0 and _sqdist_point_triangle(px, py, pz, tris, t) < m2:
            return False
        omega += _solid_angle(px, py, pz, tris, t)
    return omega > 2.0 * math.pi  # winding number > 1/2


@njit(cache=True, parallel=True)
def _mesh_inset_many(points, margins, tris):
    n = points.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    for i in prange(n):
        out[i] = _mesh_inset_one(points[i, 0], points[i, 1], points[i, 2], margins[i], tris)
    return out


@njit(cache=True)
def _trial_point(kind, params, r):
    """Uniform random point of the region's simple envelope shrunk by r; (ok, x, y, z)."""
    if kind == 1:  # cylinder: exact inset region
        rr = params[3] - r
        hh = params[4] - 2.0 * r
        if rr < 0.0 or hh < 0.0:
            return False, 0.0, 0.0, 0.0
        rho = rr * math.sqrt(np.random.random())  # noqa: NPY002 (numba's generator, seeded below)
        phi = 2.0 * math.pi * np.random.random()  # noqa: NPY002
        return (True, params[0] + rho * math.cos(phi), params[1] + rho * math.sin(phi),
                params[2] + r + hh * np.random.random())  # noqa: NPY002
    # box (exact) or the bounding box of a mesh (the mesh test follows)
    wx = params[3] - params[0] - 2.0 * r
    wy = params[4] - params[1] - 2.0 * r
    wz = params[5] - params[2] - 2.0 * r
    if wx < 0.0 or wy < 0.0 or wz < 0.0:
        return False, 0.0, 0.0, 0.0
    ux, uy, uz = np.random.random(), np.random.random(), np.random.random()  # noqa: NPY002
    return True, params[0] + r + wx * ux, params[1] + r + wy * uy, params[2] + r + wz * uz


@njit(cache=True)
def _cell_index(x, y, z, grid_lo, cell, nx, ny, nz):
    """Flat index of the cell holding (x, y, z); points outside go to the border cells."""
    return ((_cell_of(z, grid_lo[2], cell, nz) * ny + _cell_of(y, grid_lo[1], cell, ny)) * nx
            + _cell_of(x, grid_lo[0], cell, nx))


@njit(cache=True)
def _rsa_kernel(radii, order, kind, params, tris, ex_pos, ex_rad, max_attempts, seed, clearance,
                grid_lo, cell, dims, failures_to_give_up, out_pos, placed):
    # numba keeps its own generator state; seeding it from the caller's Generator makes the
    # packing reproducible by seed (this kernel runs on one thread)
    np.random.seed(seed)  # noqa: NPY002
    n_ex = ex_pos.shape[0]
    n = radii.shape[0]
    nx, ny, nz = dims[0], dims[1], dims[2]
    head = np.full(nx * ny * nz, -1, dtype=np.int64)
    nxt = np.empty(n_ex + n, dtype=np.int64)
    allpos = np.empty((n_ex + n, 3))
    allrad = np.empty(n_ex + n)
    for j in range(n_ex):
        allpos[j, 0], allpos[j, 1], allpos[j, 2] = ex_pos[j, 0], ex_pos[j, 1], ex_pos[j, 2]
        allrad[j] = ex_rad[j]
        c = _cell_index(ex_pos[j, 0], ex_pos[j, 1], ex_pos[j, 2], grid_lo, cell, nx, ny, nz)
        nxt[j] = head[c]
        head[c] = j
    count = n_ex
    n_placed = 0
    fail_r = np.inf  # smallest radius that failed since the last success at that size or larger
    n_fail = 0
    for oi in range(n):
        i = order[oi]
        r = radii[i]
        if failures_to_give_up > 0 and n_fail >= failures_to_give_up and r >= fail_r:
            continue  # spheres this large failed repeatedly: the region is full for them
        reach = r + clearance
        found = False
        x = y = z = 0.0
        for _ in range(max_attempts):
            ok, x, y, z = _trial_point(kind, params, reach)
            if not ok:
                break
            ix = _cell_of(x, grid_lo[0], cell, nx)
            iy = _cell_of(y, grid_lo[1], cell, ny)
            iz = _cell_of(z, grid_lo[2], cell, nz)
            hit = False
            for cz in range(max(iz - 1, 0), min(iz + 2, nz)):
                for cy in range(max(iy - 1, 0), min(iy + 2, ny)):
                    for cx in range(max(ix - 1, 0), min(ix + 2, nx)):
                        j = head[(cz * ny + cy) * nx + cx]
                        while j >= 0:
                            dx = x - allpos[j, 0]
                            dy = y - allpos[j, 1]
                            dz = z - allpos[j, 2]
                            s = reach + allrad[j]
                            if dx * dx + dy * dy + dz * dz < s * s:
                                hit = True
                                break
                            j = nxt[j]
                        if hit:
                            break
                    if hit:
                        break
                if hit:
                    break
            if hit:
                continue
            if kind == 2 and not _mesh_inset_one(x, y, z, reach, tris):
                continue
            found = True
            break
        if not found:
            if r < fail_r:
                fail_r = r
                n_fail = 1
            else:
                n_fail += 1
            continue
        if r >= fail_r:
            n_fail = 0
        allpos[count, 0], allpos[count, 1], allpos[count, 2] = x, y, z
        allrad[count] = r
        c = _cell_index(x, y, z, grid_lo, cell, nx, ny, nz)
        nxt[count] = head[c]
        head[c] = count
        count += 1
        out_pos[i, 0], out_pos[i, 1], out_pos[i, 2] = x, y, z
        placed[i] = True
        n_placed += 1
    return n_placed


# --------------------------------------------------------------------------- public functions


def random_quaternions(n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
    """``n`` unit quaternions (w, x, y, z), uniformly distributed on SO(3) (Haar measure).

    Shoemake's subgroup algorithm (Graphics Gems III, 1992): three uniform numbers give a
    uniformly random point on the unit 3-sphere. Returns shape (n, 4), float64.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise InputError(field="n", value=n, allowed="must be an integer >= 0")
    u = as_rng(rng).random((int(n), 3))
    a = np.sqrt(1.0 - u[:, 0])
    b = np.sqrt(u[:, 0])
    t1 = 2.0 * np.pi * u[:, 1]
    t2 = 2.0 * np.pi * u[:, 2]
    q = np.column_stack((b * np.cos(t2), a * np.sin(t1), a * np.cos(t1), b * np.sin(t2)))
    q[q[:, 0] < 0] *= -1.0  # same rotation; a non-negative scalar part is the usual convention
    return q


def random_loose_packing(
    region: Region,
    bounding_radii: Any,
    rng: np.random.Generator | int | None = None,
    max_attempts_per_particle: int = 1000,
    existing_positions: Any = None,
    existing_radii: Any = None,
    *,
    clearance: float = 0.0,
    largest_first: bool = True,
    failures_to_give_up: int = 50,
) -> tuple[np.ndarray, np.ndarray]:
    """Place non-overlapping spheres at random inside ``region`` (random sequential addition).

    Parameters
    ----------
    region : the region to fill; every sphere ends fully inside it.
    bounding_radii : (n,) radii [m] of the spheres to place (for clumps: the bounding-sphere
        radius of each scaled clump).
    rng : numpy Generator or int seed; the same seed gives the same packing.
    max_attempts_per_particle : random trial centres per sphere before it is given up.
    existing_positions, existing_radii : (p, 3) [m] and (p,) [m] spheres already present
        (e.g. particles in the simulation); new spheres do not overlap them.
    clearance : extra gap [m] kept between spheres and from the region boundary.
    largest_first : place the spheres in order of decreasing radius (packs polydisperse sets
        far better); otherwise in the given order.
    failures_to_give_up : after this many spheres in a row (of the smallest failed size or
        larger) found no room, spheres at least that large are not tried any more: the region
        is full for them. Saves time when far more spheres are requested than fit; 0 = try all.

    Returns
    -------
    positions : (k, 3) float64 centres [m] of the placed spheres, k <= n.
    placed_index : (k,) int64, increasing; ``positions[j]`` belongs to sphere
        ``placed_index[j]`` of the input. k < n means the region is full: report it.
    """
    if not isinstance(region, Region):
        raise InputError(field="region", value=type(region).__name__,
                         allowed="must be a BoxRegion, CylinderRegion or MeshRegion")
    r = np.ascontiguousarray(np.asarray(bounding_radii, dtype=np.float64).ravel())
    if r.size and (not np.all(np.isfinite(r)) or r.min() <= 0.0):
        bad = r[~(np.isfinite(r) & (r > 0))][0]
        raise InputError(field="bounding_radii", value=float(bad), allowed="must be finite and > 0 m")
    if isinstance(max_attempts_per_particle, bool) or not isinstance(max_attempts_per_particle,
                                                                   (int, np.integer)) \
            or max_attempts_per_particle < 1:
        raise InputError(field="max_attempts_per_particle", value=max_attempts_per_particle,
                         allowed="must be an integer >= 1")
    if isinstance(failures_to_give_up, bool) or not isinstance(failures_to_give_up, (int, np.integer)) \
            or failures_to_give_up < 0:
        raise InputError(field="failures_to_give_up", value=failures_to_give_up,
                         allowed="must be an integer >= 0")
    if not (math.isfinite(clearance) and clearance >= 0.0):
        raise InputError(field="clearance", value=clearance, allowed="must be finite and >= 0 m")
    if existing_positions is None:
        ex_pos = np.zeros((0, 3))
        ex_rad = np.zeros(0)
    else:
        ex_pos = _points("existing_positions", existing_positions)  # finite, (n, 3)
        if existing_radii is None:
            raise InputError(field="existing_radii", value=None,
                             allowed="must be given with existing_positions")
        ex_rad = np.ascontiguousarray(np.asarray(existing_radii, dtype=np.float64).ravel())
        if ex_rad.shape != (ex_pos.shape[0],) or not np.all(np.isfinite(ex_rad)) or np.any(ex_rad < 0):
            raise InputError(field="existing_radii", value=ex_rad.shape,
                             allowed=f"must be {ex_pos.shape[0]} finite radii >= 0 m")
    gen = as_rng(rng)
    seed = int(gen.integers(0, 2**31 - 1))
    n = r.size
    if n == 0:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)

    lo, hi = region.bounds
    rmax = max(float(r.max()), float(ex_rad.max()) if ex_rad.size else 0.0) + clearance
    cell = 2.0 * rmax  # any overlap partner lies in the 27 neighbouring cells
    extent = hi - lo
    max_cells = max(8 * (n + ex_pos.shape[0]), 1 << 16)
    if np.prod(np.maximum(np.ceil(extent / cell), 1.0)) > max_cells:
        cell = max(cell, float((np.prod(extent) / max_cells) ** (1.0 / 3.0)) * 1.01)
    dims = np.maximum(np.ceil(extent / cell).astype(np.int64), 1)
    while np.prod(dims) > max_cells:  # flat regions: the cube-root estimate can undershoot
        cell *= 1.25
        dims = np.maximum(np.ceil(extent / cell).astype(np.int64), 1)

    order = np.argsort(-r, kind="stable") if largest_first else np.arange(n)
    params, tris = region._packing_params()
    out_pos = np.zeros((n, 3))
    placed = np.zeros(n, dtype=np.bool_)
    _rsa_kernel(r, order.astype(np.int64), region._kind, params, np.ascontiguousarray(tris), ex_pos,
                ex_rad, int(max_attempts_per_particle), seed, float(clearance), lo.astype(np.float64),
                float(cell), dims, int(failures_to_give_up), out_pos, placed)
    idx = np.flatnonzero(placed).astype(np.int64)
    return out_pos[idx], idx


def count_for_volume(
    distribution: SizeDistribution,
    template_volume: float,
    target_solid_volume: float,
    rng: np.random.Generator | int | None = None,
    *,
    return_sizes: bool = False,
) -> int | tuple[int, np.ndarray]:
    """Number of particles whose summed solid volume best matches ``target_solid_volume``.

    Sizes are drawn from ``distribution`` in sequence; particle k has volume
    ``template_volume * size_k**3`` (``template_volume`` [m^3] is the volume at size 1: for
    plain spheres, whose size is the radius in m, pass 4/3 pi; for a clump template, its
    union volume at scale 1). The count is the one whose cumulative volume is closest to the
    target [m^3]. With ``return_sizes=True`` also returns the drawn sizes (count,) so the
    caller can insert exactly those particles.
    """
    if not isinstance(distribution, SizeDistribution):
        raise InputError(field="distribution", value=type(distribution).__name__,
                         allowed="must be a wheelloader.dem size distribution")
    for name, v in (("template_volume", template_volume), ("target_solid_volume", target_solid_volume)):
        if not (isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(v) and v > 0):
            raise InputError(field=name, value=v, allowed="must be finite and > 0 m^3")
    gen = as_rng(rng)
    expected = target_solid_volume / (template_volume * distribution.moment(3))
    if expected > 5e7:
        raise InputError(field="target_solid_volume", value=target_solid_volume,
                         allowed=f"would need about {expected:.3g} particles (limit 5e7)")
    sizes = np.empty(0)
    total = 0.0
    cum = np.empty(0)
    while total < target_solid_volume:
        chunk = distribution.sample(int(expected * (1.05 if sizes.size == 0 else 0.1)) + 16, gen)
        sizes = np.concatenate((sizes, chunk))
        cum = np.cumsum(template_volume * sizes**3)
        total = float(cum[-1])
    k = int(np.searchsorted(cum, target_solid_volume))  # first count reaching the target
    if k > 0 and target_solid_volume - cum[k - 1] < cum[k] - target_solid_volume:
        k -= 1  # one fewer particle is closer to the target
    count = k + 1
    if return_sizes:
        return count, sizes[:count].copy()
    return count


def __getattr__(name: str) -> Any:
    # the insertion demo moved to wheelloader.dem.demo (demos out of engine modules)
    if name == "demo_stage":
        from .demo import insertion_demo_stage

        return insertion_demo_stage
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
