"""Triangle-mesh walls: geometry kernels and pose helpers (the mesh builders :func:`box_mesh`
and :func:`flat_grid_mesh` live in :mod:`wheelloader.dem.mesh_builders`, importable from here).

Frames and units: lengths in metres. A mesh's vertices are given in its own body frame; a
:class:`~wheelloader.dem.motion.PrescribedMotion` places the body frame in the world
(``world = position + R(quaternion) @ body``, quaternions w-x-y-z). Without a motion the
body frame is the world frame.

Compiled kernels (numba, ``cache=True``), called by the time step for every sphere near a
mesh. Triangles are passed as one ``(m, 3, 3)`` float64 array ``tris[k, corner, xyz]`` in
world coordinates (all meshes concatenated; ``tri_mesh[k]`` says which mesh owns triangle
``k``):

* :func:`closest_point_on_triangle` - closest point and which feature (face, edge, vertex).
* :func:`mesh_candidates` - CSR lists of the triangles within ``radius + margin`` of each
  sphere (uniform grid over the triangles' bounding boxes, parallel over spheres).
* :func:`sphere_mesh_contacts` - the contacts of one sphere with its candidate triangles,
  de-duplicated across shared edges and vertices (one contact on a flat or convex surface
  however it is triangulated, one per face in a concave corner).
* :func:`match_history_slots` - which stored contact (tangential history) each new contact
  inherits, so history survives a sphere sliding from one triangle to the next.

De-duplication rule (geometric, works on any triangle soup, no connectivity needed): every
triangle whose closest point ``q_k`` is at distance ``d_k < radius`` from the centre is a raw
contact. Raw contacts are ordered by ``(d_k, feature rank, triangle index)`` with rank 0 for
a face interior, 1 for an edge and 2 for a vertex. A raw contact ``c`` is dropped if its
point ``q_c`` lies on (within ``1e-6 radius`` of) the triangle of a raw contact that comes
before it: then ``q_c`` is not a local closest point of the surface but a point of a surface
that is closer - the neighbour's edge seen from a face contact, or the same edge/vertex
point found again from an adjacent triangle. In a concave corner each face's closest point
lies on that face only, so every face keeps its contact.

How a time step uses these (compiled code, no allocation per step):

1. Concatenate the triangles of all meshes into ``tris (m, 3, 3)`` with ``tri_mesh (m,)``.
   For a moving mesh with a tabulated motion, evaluate its pose and velocity with
   :func:`wheelloader.dem.motion.evaluate_motion` (fields of ``motion.tables``) and update
   its rows with :func:`transform_triangles`.
2. Rebuild the candidate lists with :func:`mesh_candidates` (margin = skin) when the largest
   sphere displacement plus :func:`max_vertex_displacement` since the last build exceeds it.
3. Per sphere: :func:`sphere_mesh_contacts` on its candidate row, then
   :func:`match_history_slots` against its K stored slots (mesh index, normal, tangential
   displacement) to carry the history over. The wall's velocity at the contact point ``q``
   is ``v + omega x (q - x)`` (``x`` the body origin, :meth:`MeshWall.velocity`).
4. Sensor: the force on the wall is minus the contact force on the sphere; its torque is
   ``(q - reference_point_world) x F_wall``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from wheelloader.dem._row_kernels import set_row3
from wheelloader.dem.mesh_builders import box_mesh, flat_grid_mesh
from wheelloader.dem.motion import quaternion_to_matrix

__all__ = [
    "MAX_MESH_CONTACTS",
    "FEATURE_FACE",
    "FEATURE_EDGE_AB",
    "FEATURE_EDGE_BC",
    "FEATURE_EDGE_CA",
    "FEATURE_VERTEX_A",
    "FEATURE_VERTEX_B",
    "FEATURE_VERTEX_C",
    "closest_point_on_triangle",
    "mesh_candidates",
    "sphere_mesh_contacts",
    "match_history_slots",
    "all_sphere_mesh_contacts",
    "max_vertex_displacement",
    "transform_points",
    "transform_triangles",
    "triangle_normals",
    "box_mesh",
    "flat_grid_mesh",
]

#: Contacts one sphere may have with all meshes together (size K of the per-sphere slots).
MAX_MESH_CONTACTS = 6

FEATURE_FACE = 0
FEATURE_EDGE_AB = 1
FEATURE_EDGE_BC = 2
FEATURE_EDGE_CA = 3
FEATURE_VERTEX_A = 4
FEATURE_VERTEX_B = 5
FEATURE_VERTEX_C = 6

#: Two contacts are the same contact (history inherited) if their normals differ by < 30 deg.
HISTORY_MATCH_COS = math.cos(math.radians(30.0))

# The uniform grid of mesh_candidates has at most this many cells (8 MiB of int64 offsets).
_MAX_GRID_CELLS = 1 << 20


# ============================================================================ kernels
@njit(inline="always", cache=True)
def _edge_dots(wx, wy, wz, abx, aby, abz, acx, acy, acz):
    """(ab . w, ac . w) of the offset w = p - v [m] of p from a triangle vertex v, with the
    edges ab and ac: Ericson's d1, d2 (v = a), d3, d4 (v = b) and d5, d6 (v = c) [m^2]."""
    return abx * wx + aby * wy + abz * wz, acx * wx + acy * wy + acz * wz


@njit(cache=True)
def _closest_point(px, py, pz, ax, ay, az, bx, by, bz, cx, cy, cz):
    """Closest point of triangle abc to p and its feature, scalars only (no allocation).

    Voronoi-region walk of Ericson, Real-Time Collision Detection (2005), section 5.1.5.
    Returns (qx, qy, qz, feature) with feature codes as closest_point_on_triangle.
    """
    abx = bx - ax
    aby = by - ay
    abz = bz - az
    acx = cx - ax
    acy = cy - ay
    acz = cz - az
    d1, d2 = _edge_dots(px - ax, py - ay, pz - az, abx, aby, abz, acx, acy, acz)
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az, 4
    d3, d4 = _edge_dots(px - bx, py - by, pz - bz, abx, aby, abz, acx, acy, acz)
    if d3 >= 0.0 and d4 <= d3:
        return bx, by, bz, 5
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return ax + v * abx, ay + v * aby, az + v * abz, 1
    d5, d6 = _edge_dots(px - cx, py - cy, pz - cz, abx, aby, abz, acx, acy, acz)
    if d6 >= 0.0 and d5 <= d6:
        return cx, cy, cz, 6
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return ax + w * acx, ay + w * acy, az + w * acz, 3
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz), 2
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    return (
        ax + abx * v + acx * w,
        ay + aby * v + acy * w,
        az + abz * v + acz * w,
        0,
    )


@njit(cache=True)
def _closest_point_tri(px, py, pz, tris, k):
    return _closest_point(
        px,
        py,
        pz,
        tris[k, 0, 0],
        tris[k, 0, 1],
        tris[k, 0, 2],
        tris[k, 1, 0],
        tris[k, 1, 1],
        tris[k, 1, 2],
        tris[k, 2, 0],
        tris[k, 2, 1],
        tris[k, 2, 2],
    )


@njit(cache=True)
def closest_point_on_triangle(p, a, b, c):
    """Closest point ``q (3,)`` [m] of triangle ``abc`` to point ``p`` and its feature code.

    ``p, a, b, c``: ``(3,)`` float64 arrays. Feature: 0 = face interior, 1/2/3 = edge
    ab/bc/ca, 4/5/6 = vertex a/b/c. Points exactly on a region border get the lower-
    dimensional feature (edge before face, vertex before edge). ``abc`` must not be degenerate.
    """
    qx, qy, qz, f = _closest_point(p[0], p[1], p[2], a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2])
    q = np.empty(3)
    q[0] = qx
    q[1] = qy
    q[2] = qz
    return q, f


@njit(cache=True)
def _grid_setup(tris, h0):
    m = tris.shape[0]
    lo = np.empty(3)
    hi = np.empty(3)
    for d in range(3):
        lo[d] = np.inf
        hi[d] = -np.inf
    for k in range(m):
        for j in range(3):
            for d in range(3):
                x = tris[k, j, d]
                if x < lo[d]:
                    lo[d] = x
                if x > hi[d]:
                    hi[d] = x
    ext = 0.0
    for d in range(3):
        ext = max(ext, hi[d] - lo[d])
    h = max(h0, 1e-9 * max(ext, 1e-300))
    nc = np.empty(3, np.int64)
    while True:
        total = 1
        for d in range(3):
            nc[d] = max(1, int(math.ceil((hi[d] - lo[d]) / h)))
            total *= nc[d]
        if total <= _MAX_GRID_CELLS:
            break
        h *= 1.25
    return lo, nc, h


@njit(cache=True)
def _cell_of(x, lo, h, n):
    """Cell of coordinate ``x`` [m] on an axis of ``n`` cells of size ``h`` [m] from ``lo`` [m],
    clamped to 0 .. n - 1 (the mesh grid; insertion's grid too)."""
    c = int(math.floor((x - lo) / h))
    if c < 0:
        return 0
    if c >= n:
        return n - 1
    return c


@njit(cache=True)
def _touched_cells(tris, k, box, lo, h, half_diag, nc, out, first):
    """How many cells of the cell range ``box`` (lowest x, y, z cell, highest x, y, z cell)
    triangle k touches: its closest point to the cell centre lies within ``half_diag`` [m].
    Unless ``out`` is empty the cell ids go to ``out[first:]``, in x, y, z loop order."""
    c = first
    for ix in range(box[0], box[3] + 1):
        x = lo[0] + (ix + 0.5) * h
        for iy in range(box[1], box[4] + 1):
            y = lo[1] + (iy + 0.5) * h
            for iz in range(box[2], box[5] + 1):
                z = lo[2] + (iz + 0.5) * h
                qx, qy, qz, _f = _closest_point_tri(x, y, z, tris, k)
                dd = (qx - x) ** 2 + (qy - y) ** 2 + (qz - z) ** 2
                if dd <= half_diag * half_diag:
                    if out.shape[0] > 0:
                        out[c] = (ix * nc[1] + iy) * nc[2] + iz
                    c += 1
    return c - first


@njit(cache=True, parallel=True)
def _bin_triangles(tris, lo, nc, h):
    """CSR cell -> triangle lists. A triangle goes into every cell it touches (conservative
    test: distance from the cell centre to the triangle <= half the cell diagonal)."""
    m = tris.shape[0]
    nx, ny, nz = nc[0], nc[1], nc[2]
    half_diag = 0.5 * math.sqrt(3.0) * h * (1.0 + 1e-9) + 1e-300
    rng = np.empty((m, 6), np.int64)
    count = np.zeros(m, np.int64)
    none = np.empty(0, np.int64)
    for k in prange(m):
        for d in range(3):
            mn = min(tris[k, 0, d], tris[k, 1, d], tris[k, 2, d])
            mx = max(tris[k, 0, d], tris[k, 1, d], tris[k, 2, d])
            n = nc[d]
            rng[k, d] = _cell_of(mn, lo[d], h, n)
            rng[k, 3 + d] = _cell_of(mx, lo[d], h, n)
        count[k] = _touched_cells(tris, k, rng[k], lo, h, half_diag, nc, none, 0)
    start = np.zeros(m + 1, np.int64)
    for k in range(m):
        start[k + 1] = start[k] + count[k]
    pair_cell = np.empty(start[m], np.int64)
    for k in prange(m):
        _touched_cells(tris, k, rng[k], lo, h, half_diag, nc, pair_cell, start[k])
    # counting sort by cell; triangles stay in ascending order inside a cell
    ncell = nx * ny * nz
    cell_start = np.zeros(ncell + 1, np.int64)
    for e in range(pair_cell.size):
        cell_start[pair_cell[e] + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    cell_tris = np.empty(pair_cell.size, np.int64)
    for k in range(m):
        for e in range(start[k], start[k + 1]):
            c = pair_cell[e]
            cell_tris[fill[c]] = k
            fill[c] += 1
    return cell_start, cell_tris


@njit(cache=True)
def _query_sphere(
    i, sphere_pos, sphere_radius, tris, margin, lo, nc, h, cell_start, cell_tris, stamp, out, base
):
    """Candidates of sphere i; writes them at out[base:] if out.size > 0; returns the count."""
    px = sphere_pos[i, 0]
    py = sphere_pos[i, 1]
    pz = sphere_pos[i, 2]
    rq = sphere_radius[i] + margin
    rq2 = rq * rq
    nx, ny, nz = nc[0], nc[1], nc[2]
    # clamp the query box to the grid; a sphere entirely outside cannot touch any triangle
    gx = lo[0] + nx * h
    gy = lo[1] + ny * h
    gz = lo[2] + nz * h
    if px + rq < lo[0] or py + rq < lo[1] or pz + rq < lo[2]:
        return 0
    if px - rq > gx or py - rq > gy or pz - rq > gz:
        return 0
    x0 = _cell_of(px - rq, lo[0], h, nx)
    x1 = _cell_of(px + rq, lo[0], h, nx)
    y0 = _cell_of(py - rq, lo[1], h, ny)
    y1 = _cell_of(py + rq, lo[1], h, ny)
    z0 = _cell_of(pz - rq, lo[2], h, nz)
    z1 = _cell_of(pz + rq, lo[2], h, nz)
    cnt = 0
    for ix in range(x0, x1 + 1):
        for iy in range(y0, y1 + 1):
            for iz in range(z0, z1 + 1):
                c = (ix * ny + iy) * nz + iz
                for e in range(cell_start[c], cell_start[c + 1]):
                    k = cell_tris[e]
                    if stamp[k] == i:
                        continue
                    stamp[k] = i
                    qx, qy, qz, _f = _closest_point_tri(px, py, pz, tris, k)
                    dd = (qx - px) ** 2 + (qy - py) ** 2 + (qz - pz) ** 2
                    if dd < rq2:
                        if out.size > 0:
                            out[base + cnt] = k
                        cnt += 1
    return cnt


@njit(cache=True, parallel=True)
def mesh_candidates(sphere_pos, sphere_radius, tris, margin):
    """Triangles near each sphere, as CSR lists.

    Parameters
    ----------
    sphere_pos : (n, 3) float64
        Sphere centres [m], world frame.
    sphere_radius : (n,) float64
        Sphere radii [m].
    tris : (m, 3, 3) float64
        Triangles in world coordinates, ``tris[k, corner, xyz]`` [m].
    margin : float
        Extra search distance [m] (the Verlet skin), >= 0.

    Returns
    -------
    offsets : (n + 1,) int64
        Triangles of sphere ``i`` are ``tri_ids[offsets[i]:offsets[i + 1]]``.
    tri_ids : (k,) int64
        Indices into ``tris``, ascending within each sphere's list: exactly the triangles
        whose distance to the centre of sphere ``i`` is ``< sphere_radius[i] + margin``.

    The triangles are binned into a uniform grid (cell size ~ the largest search diameter,
    at most 2^20 cells) over their bounding box; each sphere tests only the triangles in the
    cells its search box overlaps, so the cost is ~O(n + m), not O(n m). Parallel over
    spheres; the result does not depend on the thread count. Built with ``margin`` = the
    skin, the lists stay complete while sphere displacement + triangle displacement
    (:func:`max_vertex_displacement`) stays below ``margin``.
    """
    n = sphere_pos.shape[0]
    m = tris.shape[0]
    offsets = np.zeros(n + 1, np.int64)
    if n == 0 or m == 0:
        return offsets, np.empty(0, np.int64)
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, sphere_radius[i])
    lo, nc, h = _grid_setup(tris, 2.0 * (rmax + margin))
    cell_start, cell_tris = _bin_triangles(tris, lo, nc, h)
    # fixed chunk count (not the thread count) keeps the function cacheable; ample for balance
    nchunk = min(n, 256)
    counts = np.zeros(n, np.int64)
    dummy = np.empty(0, np.int64)
    for ch in prange(nchunk):
        i0 = ch * n // nchunk
        i1 = (ch + 1) * n // nchunk
        stamp = np.full(m, -1, np.int64)
        for i in range(i0, i1):
            counts[i] = _query_sphere(
                i, sphere_pos, sphere_radius, tris, margin, lo, nc, h, cell_start, cell_tris, stamp, dummy, 0
            )
    for i in range(n):
        offsets[i + 1] = offsets[i] + counts[i]
    tri_ids = np.empty(offsets[n], np.int64)
    for ch in prange(nchunk):
        i0 = ch * n // nchunk
        i1 = (ch + 1) * n // nchunk
        stamp = np.full(m, -1, np.int64)
        for i in range(i0, i1):
            s = offsets[i]
            _query_sphere(
                i,
                sphere_pos,
                sphere_radius,
                tris,
                margin,
                lo,
                nc,
                h,
                cell_start,
                cell_tris,
                stamp,
                tri_ids,
                s,
            )
            # insertion sort of the (short) row: deterministic, ascending order
            for a in range(s + 1, offsets[i + 1]):
                key = tri_ids[a]
                b = a - 1
                while b >= s and tri_ids[b] > key:
                    tri_ids[b + 1] = tri_ids[b]
                    b -= 1
                tri_ids[b + 1] = key
    return offsets, tri_ids


@njit(cache=True)
def _feature_rank(f):
    if f == 0:
        return 0
    if f <= 3:
        return 1
    return 2


@njit(cache=True)
def sphere_mesh_contacts(
    p, radius, tri_ids, tris, tri_mesh, out_point, out_normal, out_overlap, out_mesh, out_tri
):
    """Contacts of one sphere with its candidate triangles, duplicates across edges removed.

    Parameters
    ----------
    p : (3,) float64
        Sphere centre [m], world frame.
    radius : float
        Sphere radius [m].
    tri_ids : (c,) int64
        Candidate triangle indices into ``tris`` (e.g. a row of :func:`mesh_candidates`).
    tris : (m, 3, 3) float64
        All mesh triangles, world frame [m].
    tri_mesh : (m,) int64
        Index of the mesh owning each triangle.
    out_point, out_normal, out_overlap, out_mesh, out_tri : (K, 3), (K, 3), (K,), (K,), (K,)
        Filled in ``[0:count]``: contact point on the triangle [m], unit normal pointing from
        the contact point to the sphere centre, overlap ``radius - distance`` > 0 [m], mesh
        index, triangle index.

    Returns
    -------
    count : int
        Number of contacts (<= K = ``out_overlap.size``; if more survive, the K deepest are
        kept). Rule: see the module docstring. A sphere on a flat surface made of many
        triangles gets exactly one contact (also over a shared edge or vertex), on a convex
        edge one edge contact, in a concave corner one contact per face. If the centre lies
        on the triangle (distance < 1e-12 radius) the face normal is used.

    Allocation-free; cost O(raw contacts x candidates) closest-point evaluations.
    """
    K = out_overlap.size
    px = p[0]
    py = p[1]
    pz = p[2]
    r2 = radius * radius
    tol = 1e-6 * radius
    tol2 = tol * tol
    nc = tri_ids.size
    # first pass: how many triangles overlap at all; with one there is nothing to de-duplicate
    n_raw = 0
    for ic in range(nc):
        qx, qy, qz, fc = _closest_point_tri(px, py, pz, tris, tri_ids[ic])
        if (qx - px) ** 2 + (qy - py) ** 2 + (qz - pz) ** 2 < r2:
            n_raw += 1
    if n_raw == 0:
        return 0
    count = 0
    for ic in range(nc):
        c = tri_ids[ic]
        qx, qy, qz, fc = _closest_point_tri(px, py, pz, tris, c)
        dd_c = (qx - px) ** 2 + (qy - py) ** 2 + (qz - pz) ** 2
        if dd_c >= r2:
            continue
        rank_c = _feature_rank(fc)
        dominated = False
        for ik in range(nc if n_raw > 1 else 0):
            if ik == ic:
                continue
            k = tri_ids[ik]
            sx, sy, sz, fk = _closest_point_tri(px, py, pz, tris, k)
            dd_k = (sx - px) ** 2 + (sy - py) ** 2 + (sz - pz) ** 2
            if dd_k >= r2:
                continue
            # does k come before c in the order (distance, feature rank, triangle index)?
            if dd_k > dd_c:
                continue
            if dd_k == dd_c:
                rank_k = _feature_rank(fk)
                if rank_k > rank_c or (rank_k == rank_c and k > c):
                    continue
            # is c's contact point a point of triangle k?
            ux, uy, uz, _fu = _closest_point_tri(qx, qy, qz, tris, k)
            if (ux - qx) ** 2 + (uy - qy) ** 2 + (uz - qz) ** 2 <= tol2:
                dominated = True
                break
        if dominated:
            continue
        d = math.sqrt(dd_c)
        overlap = radius - d
        slot = count
        if count >= K:
            # keep the K deepest: replace the shallowest stored contact if this one is deeper
            slot = 0
            for s in range(1, K):
                if out_overlap[s] < out_overlap[slot]:
                    slot = s
            if out_overlap[slot] >= overlap:
                continue
        if d > 1e-12 * radius:
            nx = (px - qx) / d
            ny = (py - qy) / d
            nz = (pz - qz) / d
        else:
            e1x = tris[c, 1, 0] - tris[c, 0, 0]
            e1y = tris[c, 1, 1] - tris[c, 0, 1]
            e1z = tris[c, 1, 2] - tris[c, 0, 2]
            e2x = tris[c, 2, 0] - tris[c, 0, 0]
            e2y = tris[c, 2, 1] - tris[c, 0, 1]
            e2z = tris[c, 2, 2] - tris[c, 0, 2]
            nx = e1y * e2z - e1z * e2y
            ny = e1z * e2x - e1x * e2z
            nz = e1x * e2y - e1y * e2x
            nn = math.sqrt(nx * nx + ny * ny + nz * nz)
            nx /= nn
            ny /= nn
            nz /= nn
        set_row3(out_point, slot, qx, qy, qz)
        set_row3(out_normal, slot, nx, ny, nz)
        out_overlap[slot] = overlap
        out_mesh[slot] = tri_mesh[c]
        out_tri[slot] = c
        if count < K:
            count += 1
    return count


@njit(cache=True, parallel=True)
def all_sphere_mesh_contacts(
    sphere_pos,
    sphere_radius,
    offsets,
    tri_ids,
    tris,
    tri_mesh,
    out_point,
    out_normal,
    out_overlap,
    out_mesh,
    out_tri,
    out_count,
):
    """:func:`sphere_mesh_contacts` for every sphere at once, parallel over spheres.

    ``offsets, tri_ids`` are the CSR lists of :func:`mesh_candidates`; outputs are per sphere
    ``out_point (n, K, 3)``, ``out_normal (n, K, 3)``, ``out_overlap (n, K)``, ``out_mesh (n, K)``,
    ``out_tri (n, K)`` (filled in ``[:out_count[i]]``) and ``out_count (n,)``. Returns the total
    number of contacts. Allocation-free.
    """
    n = sphere_pos.shape[0]
    for i in prange(n):
        if offsets[i + 1] == offsets[i]:
            out_count[i] = 0
            continue
        out_count[i] = sphere_mesh_contacts(
            sphere_pos[i],
            sphere_radius[i],
            tri_ids[offsets[i] : offsets[i + 1]],
            tris,
            tri_mesh,
            out_point[i],
            out_normal[i],
            out_overlap[i],
            out_mesh[i],
            out_tri[i],
        )
    total = 0
    for i in range(n):
        total += out_count[i]
    return total


@njit(cache=True)
def max_vertex_displacement(tris_a, tris_b):
    """Largest distance [m] a triangle corner moved between two ``(m, 3, 3)`` snapshots.

    A candidate list built with margin ``s`` stays valid while (largest sphere displacement)
    + (this triangle displacement) < ``s``: rebuild when a moving mesh has used up its share.
    """
    best = 0.0
    for k in range(tris_a.shape[0]):
        for j in range(3):
            d2 = 0.0
            for d in range(3):
                x = tris_a[k, j, d] - tris_b[k, j, d]
                d2 += x * x
            if d2 > best:
                best = d2
    return math.sqrt(best)


@njit(cache=True)
def match_history_slots(old_mesh, old_normal, old_valid, new_mesh, new_normal, n_new, out_map):
    """For each new contact, the old contact slot whose tangential history it inherits.

    Parameters
    ----------
    old_mesh : (K,) int64
        Mesh index of each stored contact slot of one sphere.
    old_normal : (K, 3) float64
        Unit contact normal of each stored slot (world frame).
    old_valid : (K,) bool
        Which stored slots hold a contact.
    new_mesh : (K,) int64, new_normal : (K, 3) float64
        The contacts found this step (first ``n_new`` entries), as from
        :func:`sphere_mesh_contacts`.
    n_new : int
        Number of new contacts.
    out_map : (K,) int64
        Output: ``out_map[j]`` = old slot inherited by new contact ``j``, or -1 (a new
        contact, zero history); entries ``j >= n_new`` are set to -1.

    A new and an old contact match if they belong to the same mesh and their normals are
    within 30 degrees; each old slot is inherited at most once, best-aligned pairs first. The
    match does not use the triangle index, so history carries over when a sphere slides
    from one triangle to the next. Returns the number of matched contacts. Allocation-free.
    """
    K = out_map.size
    for j in range(K):
        out_map[j] = -1
    matched = 0
    while True:
        best = HISTORY_MATCH_COS
        bi = -1
        bj = -1
        for j in range(n_new):
            if out_map[j] >= 0:
                continue
            for i in range(old_valid.size):
                if not old_valid[i] or old_mesh[i] != new_mesh[j]:
                    continue
                taken = False
                for jj in range(n_new):
                    if out_map[jj] == i:
                        taken = True
                        break
                if taken:
                    continue
                dot = (
                    old_normal[i, 0] * new_normal[j, 0]
                    + old_normal[i, 1] * new_normal[j, 1]
                    + old_normal[i, 2] * new_normal[j, 2]
                )
                if dot > best:
                    best = dot
                    bi = i
                    bj = j
        if bi < 0:
            break
        out_map[bj] = bi
        matched += 1
    return matched


@njit(cache=True)
def transform_triangles(vertices, faces, position, quaternion, out):
    """World triangles of a posed mesh, allocation-free: ``out[k, j] = x + R(q) vertices[faces[k, j]]``.

    ``vertices (n, 3)`` body frame [m], ``faces (m, 3)`` int64, ``position (3,)`` [m],
    ``quaternion (4,)`` unit w-x-y-z, ``out (m, 3, 3)`` float64 (written) [m].
    """
    qw = quaternion[0]
    qx = quaternion[1]
    qy = quaternion[2]
    qz = quaternion[3]
    r00 = 1.0 - 2.0 * (qy * qy + qz * qz)
    r01 = 2.0 * (qx * qy - qw * qz)
    r02 = 2.0 * (qx * qz + qw * qy)
    r10 = 2.0 * (qx * qy + qw * qz)
    r11 = 1.0 - 2.0 * (qx * qx + qz * qz)
    r12 = 2.0 * (qy * qz - qw * qx)
    r20 = 2.0 * (qx * qz - qw * qy)
    r21 = 2.0 * (qy * qz + qw * qx)
    r22 = 1.0 - 2.0 * (qx * qx + qy * qy)
    for k in range(faces.shape[0]):
        for j in range(3):
            v = faces[k, j]
            bx = vertices[v, 0]
            by = vertices[v, 1]
            bz = vertices[v, 2]
            out[k, j, 0] = position[0] + r00 * bx + r01 * by + r02 * bz
            out[k, j, 1] = position[1] + r10 * bx + r11 * by + r12 * bz
            out[k, j, 2] = position[2] + r20 * bx + r21 * by + r22 * bz


# ============================================================================ helpers
def transform_points(points: Any, position: Any, quaternion: Any) -> np.ndarray:
    """World coordinates ``position + R(quaternion) @ point`` of body-frame ``points (n, 3)`` [m].

    ``position (3,)`` [m], ``quaternion (4,)`` w-x-y-z (normalised here). Returns ``(n, 3)``.
    """
    pts = np.asarray(points, dtype=np.float64)
    rot = quaternion_to_matrix(quaternion)
    return np.ascontiguousarray(pts @ rot.T + np.asarray(position, dtype=np.float64))


def triangle_normals(tris: Any) -> np.ndarray:
    """Unit normals ``(m, 3)`` of triangles ``(m, 3, 3)`` by the right-hand rule (a, b, c)."""
    t = np.asarray(tris, dtype=np.float64)
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


# ============================================================================ moved names
# MeshWall, its history and its array checks live in wheelloader.dem.walls beside Plane, the
# mesh demo in wheelloader.dem.demo; imported lazily because both import the kernels above.
_MOVED = {
    "MeshWall": ("walls", "MeshWall"),
    "MeshHistory": ("walls", "MeshHistory"),
    "_check_mesh_arrays": ("walls", "_check_mesh_arrays"),
    "demo_stage": ("demo", "mesh_demo_stage"),
}


def __getattr__(name: str) -> Any:
    if name in _MOVED:
        import importlib

        module, attr = _MOVED[name]
        return getattr(importlib.import_module(f"wheelloader.dem.{module}"), attr)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
