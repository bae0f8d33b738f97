"""Compiled Verlet neighbour list of the DEM time loop (numba).

A half list in CSR form over spheres: row i lists partner spheres j with ``uid[j] > uid[i]``
within ``r_i + r_j + skin`` (Verlet, Phys. Rev. 159, 98, 1967, with the skin of Allen and
Tildesley, "Computer Simulation of Liquids", 2nd ed., section 5.3). Spheres are binned into
cells of at least the cut-off; each row is sorted by partner uid, so a rebuild merges the
old and new rows and carries the contact history over, independent of the internal order.
Rows are split between threads with balanced pair counts (:data:`CONTACT_COST`).

Units: SI (m).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ._row_kernels import set_row3
from .state import Domain, NeighbourList

# extra weight of a pair in contact over a listed pair out of contact when the pair loop's
# rows are split between threads. Timed alone a contact costs ~7x a listed pair, but on the
# settle case (2 threads) weight 2 ran best: fall +12-19 %, settled bed -3 % (weight 6: fall
# +10 %, bed -8 %), as the rest of a step is split by sphere count
CONTACT_COST = 2


# ----------------------------------------------------------------------------- small helpers
@njit(inline="always", cache=True)
def _min_image(d, per, length, inv_length):
    if per:
        d -= length * math.floor(d * inv_length + 0.5)
    return d


@njit(cache=True)
def _axes(dom):
    """(periodic, length [m], 1/length [1/m]) of each axis of the Domain ``dom`` as scalars,
    taken once before a pair loop. Not inlined, and called inside a ``prange`` body, not
    before it: numba's parallel pass takes a tuple of scalars for an array shape."""
    per, length, inv = dom.periodic, dom.length, dom.inv_length
    return (per[0], length[0], inv[0]), (per[1], length[1], inv[1]), (per[2], length[2], inv[2])


@njit(inline="always", cache=True)
def _separation(xi, yi, zi, pos, j, axes):
    """(x_i - x_j, y_i - y_j, z_i - z_j) [m] to sphere ``j`` of ``pos``, each component the
    minimum image along a periodic axis (``axes`` from :func:`_axes`)."""
    ax, ay, az = axes
    return (
        _min_image(xi - pos[j, 0], ax[0], ax[1], ax[2]),
        _min_image(yi - pos[j, 1], ay[0], ay[1], ay[2]),
        _min_image(zi - pos[j, 2], az[0], az[1], az[2]),
    )


@njit(inline="always", cache=True)
def _cell_coord(x, lo, inv_cs, nc, per, length):
    u = x - lo
    if per:
        u -= length * math.floor(u / length)
    c = int(math.floor(u * inv_cs))
    if c < 0:
        c = 0
    if c >= nc:
        c = nc - 1
    return c


@njit(cache=True)
def chunk_bounds(n, T, out):
    """Split range(n) into T contiguous chunks: out (T+1,)."""
    for t in range(T + 1):
        out[t] = (n * t) // T


# ----------------------------------------------------------------------------- neighbour list
@njit(cache=True)
def _grid(lo, hi, cs_min, n):
    nc = np.empty(3, dtype=np.int64)
    cs = cs_min
    while True:
        total = 1
        for a in range(3):
            k = int(math.floor((hi[a] - lo[a]) / cs))
            if k < 1:
                k = 1
            nc[a] = k
            total *= k
        if total <= 8 * n + 4096:
            break
        cs *= 1.26
    inv = np.empty(3)
    for a in range(3):
        inv[a] = nc[a] / (hi[a] - lo[a])
    return nc, inv


@njit(parallel=True, cache=True)
def _bin_spheres(pos, lo, inv_cs, nc, periodic, length, cell_of, T):
    n = pos.shape[0]
    for t in prange(T):
        for i in range((n * t) // T, (n * (t + 1)) // T):
            cx = _cell_coord(pos[i, 0], lo[0], inv_cs[0], nc[0], periodic[0], length[0])
            cy = _cell_coord(pos[i, 1], lo[1], inv_cs[1], nc[1], periodic[1], length[1])
            cz = _cell_coord(pos[i, 2], lo[2], inv_cs[2], nc[2], periodic[2], length[2])
            cell_of[i] = (cz * nc[1] + cy) * nc[0] + cx


@njit(cache=True)
def _neighbour_range(c, nc, per):
    """First, count of neighbour cell coordinates along one axis (wrapped if periodic)."""
    if per:
        return c - 1, 3
    a = c - 1 if c > 0 else 0
    b = c + 1 if c + 1 < nc else nc - 1
    return a, b - a + 1


@njit(inline="always", cache=True)
def _wrap_cell(c, nc):
    """Cell coordinate c in -1 .. nc wrapped into 0 .. nc-1 (periodic axes)."""
    if c < 0:
        return c + nc
    if c >= nc:
        return c - nc
    return c


@njit(parallel=True, cache=True)
def _scan_pairs(once, sph, cells, dom, skin, counts, touch, off, out_j, used, T):
    """Find the half-list partners of every sphere: row i gets ``counts[i]`` of them, sorted by uid.

    ``once``: a single pass; thread t writes its rows one after another into ``out_j[t]``
    (T, cap) and the entries used into ``used[t]`` (more than cap: it overflowed, and the
    caller runs the other mode). Otherwise ``out_j`` (1, total) is the final list, row i at
    ``off[i]`` (``counts`` from a pass ``once``). ``touch[i]``: how many of row i's partners
    overlap sphere i now (contacts cost the pair loop several times a listed pair).

    ``sph``: the :class:`~wheelloader.dem.state.Spheres`; ``cells``: (cell of each sphere,
    first item of each cell, the spheres by cell, cells per axis) of the binning; ``dom``: the
    :class:`~wheelloader.dem.state.Domain`; ``skin`` [m].
    """
    pos, rad, uid, body = sph.pos, sph.rad, sph.uid, sph.body
    cell_of, cell_start, cell_items, nc = cells
    periodic = dom.periodic
    n = pos.shape[0]
    cap = out_j.shape[1]
    for t in prange(T):
        axes = _axes(dom)
        w = 0
        for i in range((n * t) // T, (n * (t + 1)) // T):
            ci = cell_of[i]
            cx = ci % nc[0]
            cy = (ci // nc[0]) % nc[1]
            cz = ci // (nc[0] * nc[1])
            xi = pos[i, 0]
            yi = pos[i, 1]
            zi = pos[i, 2]
            ri = rad[i] + skin
            ui = uid[i]
            bi = body[i]
            r_touch = rad[i]
            cnt = 0
            ntouch = 0
            if once:
                orow = np.int64(t)
                k0 = w
                k_end = cap
            else:
                orow = 0
                k0 = off[i]
                k_end = off[i + 1]
            az, nz_ = _neighbour_range(cz, nc[2], periodic[2])
            ay, ny_ = _neighbour_range(cy, nc[1], periodic[1])
            ax, nx_ = _neighbour_range(cx, nc[0], periodic[0])
            # neighbour cells wrapped by compare-and-add (an integer modulo per cell was most
            # of the scan's time); the x-neighbours of a row of cells are consecutive cells, so
            # their items form one range (two where a periodic x axis wraps)
            x_lo = ax
            x_hi = ax + nx_ - 1
            split = x_lo < 0 or x_hi >= nc[0]
            for dz in range(nz_):
                z = _wrap_cell(az + dz, nc[2])
                for dy in range(ny_):
                    y = _wrap_cell(ay + dy, nc[1])
                    row = (z * nc[1] + y) * nc[0]
                    for part in range(2 if split else 1):
                        if not split:
                            k_a = cell_start[row + x_lo]
                            k_b = cell_start[row + x_hi + 1]
                        elif part == 0:
                            # the cells inside the axis
                            k_a = cell_start[row + max(x_lo, 0)]
                            k_b = cell_start[row + min(x_hi, nc[0] - 1) + 1]
                        elif x_lo < 0:
                            k_a = cell_start[row + nc[0] - 1]
                            k_b = cell_start[row + nc[0]]
                        else:
                            k_a = cell_start[row]
                            k_b = cell_start[row + 1]
                        for kk in range(k_a, k_b):
                            # unsigned indices (no negative-index wraparound) and no branch on
                            # the pair tests, which are unpredictable
                            j = np.uint64(cell_items[np.uint64(kk)])
                            ddx, ddy, ddz = _separation(xi, yi, zi, pos, j, axes)
                            rj = rad[j]
                            cut = ri + rj
                            dd = ddx * ddx + ddy * ddy + ddz * ddz
                            uj = uid[j]
                            listed = (uj > ui) & (body[j] != bi) & (dd < cut * cut)
                            # a slot past the row's end (fill) or the buffer's (once) is
                            # never needed: the row has exactly its partners' slots, or the
                            # buffer overflowed and the caller fills the list again
                            if k0 + cnt < k_end:
                                out_j[orow, k0 + cnt] = j
                            r_t = r_touch + rj
                            ntouch += listed & (dd < r_t * r_t)
                            cnt += listed
            counts[i] = cnt
            touch[i] = ntouch
            if k0 + cnt <= k_end:
                # insertion sort of the row by partner uid (rows are short)
                for p in range(k0 + 1, k0 + cnt):
                    kj = out_j[orow, p]
                    ku = uid[kj]
                    q = p - 1
                    while q >= k0 and uid[out_j[orow, q]] > ku:
                        out_j[orow, q + 1] = out_j[orow, q]
                        q -= 1
                    out_j[orow, q + 1] = kj
            w += cnt
        used[t] = w


@njit(parallel=True, cache=True)
def _copy_rows(tmp_j, used, off, nb_j, nb_uid, uid, n, T):
    """Copy each thread's rows (written one after another by :func:`_scan_pairs` ``once``) into the list."""
    for t in prange(T):
        base = off[(n * t) // T]
        for q in range(used[t]):
            j = tmp_j[t, q]
            nb_j[base + q] = j
            nb_uid[base + q] = uid[j]


@njit(parallel=True, cache=True)
def _list_uids(nb_j, nb_uid, uid, total, T):
    """Partner uids of the first ``total`` list slots."""
    for t in prange(T):
        for k in range((total * t) // T, (total * (t + 1)) // T):
            nb_uid[k] = uid[nb_j[k]]


@njit(parallel=True, cache=True)
def _merge_history(uid, off, nb_uid, ht, hr, row_of_uid, old_off, old_uid, old_ht, old_hr, use_hr, T):
    """Copy each surviving pair's history from the old list into the new one (both rows sorted)."""
    n = uid.shape[0]
    for t in prange(T):
        for i in range((n * t) // T, (n * (t + 1)) // T):
            o = row_of_uid[uid[i]]
            p = 0
            pe = 0
            if o >= 0:
                p = old_off[o]
                pe = old_off[o + 1]
            for k in range(off[i], off[i + 1]):
                u = nb_uid[k]
                while p < pe and old_uid[p] < u:
                    p += 1
                if p < pe and old_uid[p] == u:
                    set_row3(ht, k, old_ht[p, 0], old_ht[p, 1], old_ht[p, 2])
                    if use_hr:
                        set_row3(hr, k, old_hr[p, 0], old_hr[p, 1], old_hr[p, 2])
                else:
                    set_row3(ht, k, 0.0, 0.0, 0.0)
                    if use_hr:
                        set_row3(hr, k, 0.0, 0.0, 0.0)


@njit(cache=True)
def build_neighbour_list(sph, ctl, new, old, work):
    """Rebuild the half Verlet list into the spare buffers, merging history from the current list.

    ``sph``: :class:`~wheelloader.dem.state.Spheres`; ``ctl``: the
    :class:`~wheelloader.dem.state.RunControl` (domain, skin, threads, epsd history);
    ``old``: the current :class:`~wheelloader.dem.state.NeighbourList`; the new list is
    written into the spare one ``new`` (arrays grown if too small). Returns the new
    :class:`~wheelloader.dem.state.NeighbourList` (possibly reallocated arrays).
    ``work.bounds`` (T+1,) receives row chunk limits with balanced pair counts.
    """
    pos, rad, uid = sph.pos, sph.rad, sph.uid
    lo, hi, periodic, skin, T, use_hr = ctl.lo, ctl.hi, ctl.periodic, ctl.skin, ctl.threads, ctl.use_hr
    off, nb_j, nb_uid, nb_ht, nb_hr, row_uid = new
    old_off, old_j, old_uid, old_ht, old_hr, old_row_uid = old
    row_of_uid, bounds = work.row_of_uid, work.bounds
    n = pos.shape[0]
    length = hi - lo
    inv_length = 1.0 / length
    rmax = 0.0
    for i in range(n):
        if rad[i] > rmax:
            rmax = rad[i]
    nc, inv_cs = _grid(lo, hi, 2.0 * rmax + skin, n)
    ncell = nc[0] * nc[1] * nc[2]
    cell_of = np.empty(n, dtype=np.int64)
    _bin_spheres(pos, lo, inv_cs, nc, periodic, length, cell_of, T)
    cell_start = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        cell_start[cell_of[i] + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    fillp = cell_start[:-1].copy()
    cell_items = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = cell_of[i]
        cell_items[fillp[c]] = i
        fillp[c] += 1
    counts = np.empty(n, dtype=np.int64)
    touch = np.empty(n, dtype=np.int64)
    used = np.empty(T, dtype=np.int64)
    # one pass into per-thread buffers sized from the last list (+50 %); if one overflows
    # (the first build, or a sudden compaction) a second pass fills the list at known offsets
    cap = (3 * old_off[old_off.shape[0] - 1]) // (2 * T) + 1024 if old_off.shape[0] > 0 else 1024
    tmp_j = np.empty((T, cap), dtype=np.int32)
    cells = (cell_of, cell_start, cell_items, nc)
    dom = Domain(lo, hi, periodic, length, inv_length)
    _scan_pairs(True, sph, cells, dom, skin, counts, touch, off, tmp_j, used, T)
    if off.shape[0] != n + 1:
        off = np.empty(n + 1, dtype=np.int64)
        row_uid = np.empty(n, dtype=np.int64)
    off[0] = 0
    for i in range(n):
        off[i + 1] = off[i] + counts[i]
    total = off[n]
    if total > nb_j.shape[0]:
        cap_list = int(total * 1.3) + 64
        nb_j = np.empty(cap_list, dtype=np.int32)
        nb_uid = np.empty(cap_list, dtype=np.int64)
        nb_ht = np.empty((cap_list, 3))
        if use_hr:
            nb_hr = np.empty((cap_list, 3))
    overflow = False
    for t in range(T):
        if used[t] > cap:
            overflow = True
    if overflow:
        whole = nb_j.reshape((1, nb_j.shape[0]))
        _scan_pairs(False, sph, cells, dom, skin, counts, touch, off, whole, used, T)
        _list_uids(nb_j, nb_uid, uid, total, T)
    else:
        _copy_rows(tmp_j, used, off, nb_j, nb_uid, uid, n, T)
    # map uid -> row of the old list, then merge
    for o in range(old_row_uid.shape[0]):
        row_of_uid[old_row_uid[o]] = o
    _merge_history(uid, off, nb_uid, nb_ht, nb_hr, row_of_uid, old_off, old_uid, old_ht, old_hr, use_hr, T)
    for o in range(old_row_uid.shape[0]):
        row_of_uid[old_row_uid[o]] = -1
    for i in range(n):
        row_uid[i] = uid[i]
    # balance the pair loop: thread t gets rows of about 1/T of the estimated cost, a listed
    # pair counting 1 and a pair in contact CONTACT_COST more (a falling column has its
    # contacts in the impact zone only, so equal pair counts would leave one thread waiting)
    weight = total + CONTACT_COST * np.sum(touch)
    bounds[0] = 0
    r = 0
    acc = 0
    for t in range(1, T):
        target = (weight * t) // T
        while r < n and acc < target:
            acc += off[r + 1] - off[r] + CONTACT_COST * touch[r]
            r += 1
        bounds[t] = r
    bounds[T] = n
    return NeighbourList(off, nb_j, nb_uid, nb_ht, nb_hr, row_uid)
