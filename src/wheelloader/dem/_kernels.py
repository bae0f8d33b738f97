"""Pair and plane forces of the DEM engine (numba), called by the time loop of ``_loop_kernels``.

The loop (:func:`wheelloader.dem._loop_kernels.run_chunk`) takes the containers of
:mod:`wheelloader.dem.state` whole. Its other pieces live in sibling modules: the neighbour
list in ``_neighbour_kernels``, the integration in ``_integrate_kernels``, the mesh contacts
in ``_mesh_kernels`` and the shared wall contact in ``_contact_kernels``.

Layout (all arrays contiguous, internal order = spatially sorted order):

* spheres ``s_*`` (n,) / (n,3): position, velocity, angular velocity, contact force
  and torque (gravity excluded), radius, material index, unique id, owning body;
* bodies ``b_*`` (only for rigid clumps): centre of mass, velocity, world angular
  momentum, quaternion (w, x, y, z), inverse mass, inverse principal inertia,
  first-sphere offsets ``b_start`` (n_b+1,) and body-frame sphere offsets;
* a Verlet half neighbour list in CSR form over spheres: row i lists partner
  spheres j with ``uid[j] > uid[i]`` within ``r_i + r_j + skin``; each slot holds
  the tangential displacement and the epsd rolling torque of that pair. Rows are
  sorted by partner uid so a rebuild merges the old and new rows and carries the
  history over, independent of the internal order.

Determinism: parallel loops run over ``T`` fixed chunks (``for t in prange(T)``)
with per-thread force buffers reduced in a fixed order, so a run is bit-for-bit
reproducible for a given thread count.

Plain-sphere simulations (``rigid=False``) integrate the spheres directly and
never touch the body arrays; clump code runs only when ``rigid=True``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ._cache import invalidate_stale_kernel_cache
from ._contact_kernels import ROLLING_INERTIA_FACTOR, wall_rolling
from ._integrate_kernels import (
    ERR_MOVED_TOO_FAR,
    ERR_NONFINITE,
    _half_kick,
)
from ._neighbour_kernels import CONTACT_COST, _axes, _separation, build_neighbour_list, chunk_bounds
from ._row_kernels import add_row3, set_row3
from .contact import ROLL_CDT, damping_prefactors, hertz_mindlin_law, rolling_torque, rolling_torque_cdt
from .state import PairFactors, PairScratch

invalidate_stale_kernel_cache()

# re-exported: the names callers use from this module
__all__ = [
    "CONTACT_COST",
    "ERR_MOVED_TOO_FAR",
    "ERR_NONFINITE",
    "build_neighbour_list",
    "chunk_bounds",
    "finish_forces",
    "pair_forces",
    "pair_scratch",
    "pair_tables",
    "plane_near_flags",
]

# flags array (int64) entries, persistent between calls and saved in checkpoints
F_FORCE_REBUILD = 0
F_SORT_PENDING = 1
F_REMOVE_PENDING = 2
F_REBUILDS_SINCE_SORT = 3
F_TOTAL_REBUILDS = 4
F_ACC_COUNT = 5
F_SORT_EVERY = 6
F_MESH_REBUILD = 7
F_MESH_POSED = 8
N_FLAGS = 9

STATUS_DONE = 0
STATUS_ERROR = 1
STATUS_HOUSEKEEPING = 2



# ----------------------------------------------------------------------------- forces
# The pair loop runs in blocks of up to PAIR_BLOCK contacts per thread: gather the block's
# pairs in contact into scratch columns (scalar), compute all their forces in one
# branch-free loop that the compiler vectorises (the Hertz-Mindlin arithmetic is most of a
# contact's cost), then scatter the forces. PAIR_BLOCK is not a power of two so the scratch
# columns do not fall into the same cache sets.
PAIR_BLOCK = 136

# Scratch columns (each PAIR_BLOCK entries long, see _col). Pair inputs gathered by
# _gather_block: d = x_i - x_j (3), r_i, r_j, v_i - v_j (3), w_i (3), w_j (3), m_i, m_j, I_i,
# I_j, tangential history (3), E*, G*, mu_s, c_n, ratio_t, mu_r (CDT pairs only, else 0).
(PI_DX, PI_DY, PI_DZ, PI_RI, PI_RJ, PI_VX, PI_VY, PI_VZ, PI_WIX, PI_WIY, PI_WIZ, PI_WJX, PI_WJY, PI_WJZ,
 PI_MI, PI_MJ, PI_II, PI_IJ, PI_HX, PI_HY, PI_HZ, PI_ESTAR, PI_GSTAR, PI_MUS, PI_CN, PI_RATIO_T,
 PI_MU_CDT) = range(27)
PAIR_IN = 27
# pair results of _contact_block: force on i (3), torque on i (3), torque on j (3), new tangential
# history (3), F_n, F_e = k_n d, k_n
(PO_FX, PO_FY, PO_FZ, PO_TIX, PO_TIY, PO_TIZ, PO_TJX, PO_TJY, PO_TJZ, PO_HX, PO_HY, PO_HZ, PO_FN, PO_FE,
 PO_KN) = range(15)
PAIR_OUT = 15
# sphere-plane inputs gathered in finish_forces (they fit in the pair columns): unit normal (3),
# overlap, R_i, v_i (3), w_i (3), m_i, I_i, tangential history (3), E*, G*, mu_s, c_n, ratio_t,
# CDT mu_r
(WI_NX, WI_NY, WI_NZ, WI_OVERLAP, WI_RI, WI_VX, WI_VY, WI_VZ, WI_WX, WI_WY, WI_WZ, WI_M, WI_I, WI_HX,
 WI_HY, WI_HZ, WI_ESTAR, WI_GSTAR, WI_MUS, WI_CN, WI_RATIO_T, WI_MU_CDT) = range(22)
# sphere-plane results of _plane_block: force (3), torque (3), new history (3), F_n, F_e, k_n
(WO_FX, WO_FY, WO_FZ, WO_TX, WO_TY, WO_TZ, WO_HX, WO_HY, WO_HZ, WO_FN, WO_FE, WO_KN) = range(12)
# index columns (uint64): a pair's spheres i, j and list slot, and the slots out of contact;
# a plane contact's sphere and plane
IX_I, IX_J, IX_SLOT, IX_FREE = range(4)
IX_PLANE = 1
_FASTMATH = {"nsz", "arcp", "contract", "afn"}


@njit(inline="always", cache=True)
def _col(c, f):
    """Index of entry c (uint64) of scratch column f: unsigned, so no negative-index wraparound."""
    return c + np.uint64(f * PAIR_BLOCK)


@njit(inline="always", cache=True)
def _get3(X, c, f):
    """Entry c of the three consecutive scratch columns f, f + 1, f + 2 (e.g. a 3-vector)."""
    return X[_col(c, f)], X[_col(c, f + 1)], X[_col(c, f + 2)]


@njit(inline="always", cache=True)
def _put3(X, c, f, x, y, z):
    """Write x, y, z to entry c of the three consecutive scratch columns f, f + 1, f + 2."""
    X[_col(c, f)] = x
    X[_col(c, f + 1)] = y
    X[_col(c, f + 2)] = z


@njit(inline="always", cache=True)
def _put_factors(X, c, f, tab, fac, m1, m2):
    """Write E* [Pa], G* [Pa], mu_s, c_n, ratio_t and the CDT mu_r of the material pair (m1, m2)
    to entry c of the six consecutive scratch columns from f (PI_ESTAR or WI_ESTAR on)."""
    X[_col(c, f)] = tab.e_star[m1, m2]
    X[_col(c, f + 1)] = tab.g_star[m1, m2]
    X[_col(c, f + 2)] = tab.mu_s[m1, m2]
    X[_col(c, f + 3)] = fac.c_n[m1, m2]
    X[_col(c, f + 4)] = fac.ratio_t[m1, m2]
    X[_col(c, f + 5)] = fac.mu_cdt[m1, m2]


@njit(inline="always", cache=True)
def _get_coef(X, c, f):
    """The ``coef`` (E* [Pa], G* [Pa], c_n, ratio_t, mu_s) of :func:`~.contact.hertz_mindlin_law`
    from entry c of the columns that :func:`_put_factors` wrote from f."""
    return X[_col(c, f)], X[_col(c, f + 1)], X[_col(c, f + 3)], X[_col(c, f + 4)], X[_col(c, f + 2)]


@njit(cache=True)
def pair_scratch(T):
    """Per-thread scratch of :func:`pair_forces`: gathered inputs, results, (i, j, slot) of the
    contacts and the slots out of contact, and the sphere range each thread's force buffer
    was written in (initially everything)."""
    touched = np.empty((T, 2), dtype=np.int64)
    touched[:, 0] = 0
    touched[:, 1] = np.iinfo(np.int64).max
    return PairScratch(
        np.zeros((T, PAIR_IN * PAIR_BLOCK)),
        np.zeros((T, PAIR_OUT * PAIR_BLOCK)),
        np.zeros((T, 4 * PAIR_BLOCK), dtype=np.uint64),
        touched,
    )


@njit(cache=True)
def pair_tables(t_estar, t_gstar, t_beta, t_mur, t_model):
    """Per-material-pair factors of :func:`pair_forces` (a :class:`~wheelloader.dem.state.PairFactors`):
    damping c_n, tangential ratio, CDT mu_r, the pairs with another rolling model."""
    c_n, ratio_t = damping_prefactors(t_beta, t_estar, t_gstar)
    mu_cdt = np.where(t_model == ROLL_CDT, t_mur, 0.0)
    other = (t_model != ROLL_CDT) & (t_mur > 0.0)
    return PairFactors(np.ascontiguousarray(c_n), np.ascontiguousarray(ratio_t), mu_cdt, other, other.any())


@njit(fastmath=_FASTMATH, error_model="numpy", cache=True)
def _contact_block(X, Y, nct, dt):
    """Hertz-Mindlin force and CDT rolling torque of ``nct`` gathered contacts (vectorised).

    Columns of ``X``/``Y`` are ``PAIR_BLOCK`` apart (layout in PAIR_IN / PAIR_OUT). The
    indices are unsigned so that no negative-index wraparound is generated.
    """
    for c0 in range(nct):
        c = np.uint64(c0)
        dx, dy, dz = _get3(X, c, PI_DX)
        ri = X[_col(c, PI_RI)]
        rj = X[_col(c, PI_RJ)]
        oix, oiy, oiz = _get3(X, c, PI_WIX)
        ojx, ojy, ojz = _get3(X, c, PI_WJX)
        mei = X[_col(c, PI_MI)]
        mej = X[_col(c, PI_MJ)]
        iei = X[_col(c, PI_II)]
        iej = X[_col(c, PI_IJ)]
        rsum = ri + rj
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        inv = 1.0 / dist
        nx = dx * inv
        ny = dy * inv
        nz = dz * inv
        overlap = rsum - dist
        ai = ri - 0.5 * overlap
        aj = rj - 0.5 * overlap
        r_star = ri * rj / rsum
        # relative velocity of the contact points (i minus j)
        wx = ai * oix + aj * ojx
        wy = ai * oiy + aj * ojy
        wz = ai * oiz + aj * ojz
        vrx = X[_col(c, PI_VX)] - (wy * nz - wz * ny)
        vry = X[_col(c, PI_VY)] - (wz * nx - wx * nz)
        vrz = X[_col(c, PI_VZ)] - (wx * ny - wy * nx)
        fx, fy, fz, ftx, fty, ftz, fn, fe, kn, hx, hy, hz = hertz_mindlin_law(
            (nx, ny, nz), (vrx, vry, vrz), overlap, _get_coef(X, c, PI_ESTAR), r_star,
            mei * mej / (mei + mej), _get3(X, c, PI_HX), dt,
        )
        # torque of the tangential force: (-a n) x F_t on i, (-a_j n) x F_t on j
        cx = ny * ftz - nz * fty
        cy = nz * ftx - nx * ftz
        cz = nx * fty - ny * ftx
        # CDT rolling torque (mu_r is 0 for pairs of other models: zero torque)
        rx, ry, rz = rolling_torque_cdt(
            oix - ojx, oiy - ojy, oiz - ojz, nx, ny, nz, X[_col(c, PI_MU_CDT)] * fe * r_star,
            iei * iej, iei + iej, dt,
        )
        _put3(Y, c, PO_FX, fx, fy, fz)
        _put3(Y, c, PO_TIX, rx - ai * cx, ry - ai * cy, rz - ai * cz)
        _put3(Y, c, PO_TJX, -rx - aj * cx, -ry - aj * cy, -rz - aj * cz)
        _put3(Y, c, PO_HX, hx, hy, hz)
        _put3(Y, c, PO_FN, fn, fe, kn)


@njit(fastmath=_FASTMATH, cache=True)
def _gather_block(sph, nl, dom, tab, fac, X, I, i, k, row_stop):
    """Gather up to PAIR_BLOCK pairs in contact from row i, slot k on; reset the others' history.

    Containers of :mod:`wheelloader.dem.state` as in :func:`pair_forces`; ``X``/``I`` the
    thread's input and index scratch columns.

    Two passes, neither with a branch on the (unpredictable) contact test: the first sorts
    the listed pairs into contacts and non-contacts by writing each to both lists and
    advancing one; the second gathers the contacts' data. Returns ``(count, i, k)``: the
    contacts gathered and where the next block starts.
    """
    pos, vel, omg, rad, mat, meff, ieff = sph.pos, sph.vel, sph.omg, sph.rad, sph.mat, sph.meff, sph.ieff
    off, nb_j, ht = nl.off, nl.j, nl.ht
    axes = _axes(dom)
    nct = 0
    nfree = 0
    while i < row_stop and nct < PAIR_BLOCK and nfree < PAIR_BLOCK:
        iu = np.uint64(i)
        row_end = off[iu + np.uint64(1)]
        xi = pos[iu, 0]
        yi = pos[iu, 1]
        zi = pos[iu, 2]
        ri = rad[iu]
        while k < row_end and nct < PAIR_BLOCK and nfree < PAIR_BLOCK:
            ku = np.uint64(k)
            j = np.uint64(nb_j[ku])
            dx, dy, dz = _separation(xi, yi, zi, pos, j, axes)
            rj = rad[j]
            rsum = ri + rj
            touching = dx * dx + dy * dy + dz * dz < rsum * rsum
            c = np.uint64(nct)
            _put3(X, c, PI_DX, dx, dy, dz)
            X[_col(c, PI_RI)] = ri
            X[_col(c, PI_RJ)] = rj
            _put3(I, c, IX_I, iu, j, ku)
            I[_col(np.uint64(nfree), IX_FREE)] = ku
            nct += touching
            nfree += 1 - touching
            k += 1
        if k >= row_end:
            i += 1
    # pairs out of contact start afresh when they touch again
    for q0 in range(nfree):
        set_row3(ht, I[_col(np.uint64(q0), IX_FREE)], 0.0, 0.0, 0.0)
    for c0 in range(nct):
        c = np.uint64(c0)
        iu, j, ku = _get3(I, c, IX_I)
        _put3(X, c, PI_VX, vel[iu, 0] - vel[j, 0], vel[iu, 1] - vel[j, 1], vel[iu, 2] - vel[j, 2])
        _put3(X, c, PI_WIX, omg[iu, 0], omg[iu, 1], omg[iu, 2])
        _put3(X, c, PI_WJX, omg[j, 0], omg[j, 1], omg[j, 2])
        X[_col(c, PI_MI)] = meff[iu]
        X[_col(c, PI_MJ)] = meff[j]
        X[_col(c, PI_II)] = ieff[iu]
        X[_col(c, PI_IJ)] = ieff[j]
        _put3(X, c, PI_HX, ht[ku, 0], ht[ku, 1], ht[ku, 2])
        _put_factors(X, c, PI_ESTAR, tab, fac, np.uint64(mat[iu]), np.uint64(mat[j]))
    return nct, i, k


@njit(cache=True)
def _other_rolling(X, Y, c, hr, k, roll, dt):
    """Rolling torque of gathered contact ``c`` on (i, j) [N m] for the models that the
    vectorised block leaves out (EDEM standard, epsd): :func:`~.contact.rolling_torque` with
    R* = R_i R_j / (R_i + R_j), levers a = R - d/2, reduced inertia I_i I_j / (I_i + I_j) and
    rolling inertia 1.4 (m_i R_i^2)(m_j R_j^2) / (m_i R_i^2 + m_j R_j^2). ``hr[k]`` is the
    pair's epsd spring torque, ``roll`` = (model code, mu_r, eta_r)."""
    dx, dy, dz = _get3(X, c, PI_DX)
    ri = X[_col(c, PI_RI)]
    rj = X[_col(c, PI_RJ)]
    dist = math.sqrt(dx * dx + dy * dy + dz * dz)
    nx = dx / dist
    ny = dy / dist
    nz = dz / dist
    overlap = ri + rj - dist
    mei = X[_col(c, PI_MI)]
    mej = X[_col(c, PI_MJ)]
    iei = X[_col(c, PI_II)]
    iej = X[_col(c, PI_IJ)]
    ii = mei * ri * ri
    jj = mej * rj * rj
    return rolling_torque(
        roll, (nx, ny, nz), _get3(X, c, PI_WIX), _get3(X, c, PI_WJX),
        (ri - 0.5 * overlap, rj - 0.5 * overlap),
        (iei, iej, iei * iej, iei + iej, ROLLING_INERTIA_FACTOR * ii * jj / (ii + jj)), ri * rj / (ri + rj),
        Y[_col(c, PO_FN)], Y[_col(c, PO_FE)], Y[_col(c, PO_KN)], hr, k, dt,
    )


@njit(parallel=True, cache=True)
def pair_forces(sph, nl, dom, tab, fac, dt, work, T, scr):
    """Sphere-sphere Hertz-Mindlin contacts over the half list into per-thread buffers.

    Containers of :mod:`wheelloader.dem.state`: ``sph`` Spheres, ``nl`` the NeighbourList in
    use, ``dom`` Domain, ``tab`` PairTables, ``fac`` the PairFactors of :func:`pair_tables`,
    ``work`` Work, ``scr`` the PairScratch of :func:`pair_scratch`; ``dt`` [s], ``T`` chunks.
    Buffers ``fbuf``/``tbuf`` (T, n, 3) must be zero on entry (``finish_forces`` zeroes them).
    A pair that is no longer overlapping has its history reset. Thread t
    walks rows ``bounds[t]`` .. ``bounds[t+1]`` in blocks (see PAIR_BLOCK) and records in
    ``touched[t]`` the lowest and highest sphere index its buffer received (spatially sorted
    spheres keep that range near the thread's rows), so ``finish_forces`` reads only there.
    """
    mat = sph.mat
    off, ht, hr = nl.off, nl.ht, nl.hr
    t_mur, t_etar, t_model = tab.mu_r, tab.eta_r, tab.model
    t_other, any_other = fac.other, fac.any_other
    fbuf, tbuf, bounds = work.fbuf, work.tbuf, work.bounds
    xs, ys, idx, touched = scr
    for t in prange(T):
        fb = fbuf[t]
        tb = tbuf[t]
        X = xs[t]
        Y = ys[t]
        I = idx[t]
        row_stop = bounds[t + 1]
        i = bounds[t]
        k = off[i]
        lo = np.uint64(fb.shape[0])
        hi = np.uint64(0)
        while i < row_stop:
            nct, i, k = _gather_block(sph, nl, dom, tab, fac, X, I, i, k, row_stop)
            _contact_block(X, Y, nct, dt)
            for c0 in range(nct):
                c = np.uint64(c0)
                ii, j, kk = _get3(I, c, IX_I)
                fx, fy, fz = _get3(Y, c, PO_FX)
                tix, tiy, tiz = _get3(Y, c, PO_TIX)
                tjx, tjy, tjz = _get3(Y, c, PO_TJX)
                hx, hy, hz = _get3(Y, c, PO_HX)
                set_row3(ht, kk, hx, hy, hz)
                if any_other:
                    mi = mat[ii]
                    mj = mat[j]
                    if t_other[mi, mj]:
                        rix, riy, riz, rjx, rjy, rjz = _other_rolling(
                            X, Y, c, hr, kk, (t_model[mi, mj], t_mur[mi, mj], t_etar[mi, mj]), dt
                        )
                        tix += rix
                        tiy += riy
                        tiz += riz
                        tjx += rjx
                        tjy += rjy
                        tjz += rjz
                lo = min(lo, ii, j)
                hi = max(hi, ii, j)
                add_row3(fb, ii, fx, fy, fz)
                add_row3(fb, j, -fx, -fy, -fz)
                add_row3(tb, ii, tix, tiy, tiz)
                add_row3(tb, j, tjx, tjy, tjz)
        touched[t, 0] = np.int64(lo)
        touched[t, 1] = np.int64(hi)


@njit(fastmath=_FASTMATH, error_model="numpy", cache=True)
def _plane_block(X, Y, nw, dt):
    """Hertz-Mindlin force and CDT torque of ``nw`` gathered sphere-plane contacts (vectorised).

    Planes do not move; R* = R_i, m* = m_i, the contact point is at R_i - d/2 from the centre
    (see :func:`wall_contact`). Columns: unit normal (3), overlap, R_i, v_i (3), w_i (3), m_i,
    I_i, history (3), E*, G*, mu_s, c_n, ratio_t, CDT mu_r; results: force (3), torque (3),
    new history (3), F_n, F_e, k_n.
    """
    for c0 in range(nw):
        c = np.uint64(c0)
        nx, ny, nz = _get3(X, c, WI_NX)
        overlap = X[_col(c, WI_OVERLAP)]
        ri = X[_col(c, WI_RI)]
        oix, oiy, oiz = _get3(X, c, WI_WX)
        a = ri - 0.5 * overlap
        wx = a * oix
        wy = a * oiy
        wz = a * oiz
        vrx = X[_col(c, WI_VX)] - (wy * nz - wz * ny)
        vry = X[_col(c, WI_VY)] - (wz * nx - wx * nz)
        vrz = X[_col(c, WI_VZ)] - (wx * ny - wy * nx)
        fx, fy, fz, ftx, fty, ftz, fn, fe, kn, hx, hy, hz = hertz_mindlin_law(
            (nx, ny, nz), (vrx, vry, vrz), overlap, _get_coef(X, c, WI_ESTAR), ri, X[_col(c, WI_M)],
            _get3(X, c, WI_HX), dt,
        )
        cx = ny * ftz - nz * fty
        cy = nz * ftx - nx * ftz
        cz = nx * fty - ny * ftx
        rx, ry, rz = rolling_torque_cdt(
            oix, oiy, oiz, nx, ny, nz, X[_col(c, WI_MU_CDT)] * fe * ri, X[_col(c, WI_I)], 1.0, dt
        )
        _put3(Y, c, WO_FX, fx, fy, fz)
        _put3(Y, c, WO_TX, rx - a * cx, ry - a * cy, rz - a * cz)
        _put3(Y, c, WO_HX, hx, hy, hz)
        _put3(Y, c, WO_FN, fn, fe, kn)


@njit(parallel=True, cache=True)
def finish_forces(sph, work, planes, p_near, use_p_hr, tab, fac, dt, wall_part, T, kick, gravity, err, scr):
    """Reduce the thread buffers (zeroing them) and add the plane contacts.

    Containers of :mod:`wheelloader.dem.state`: ``sph`` Spheres (forces written), ``work``
    Work (force buffers), ``planes`` Planes, ``tab`` PairTables, ``fac`` PairFactors,
    ``scr`` PairScratch; ``p_near`` (n,) plane bits, ``use_p_hr`` epsd history kept, ``dt`` [s],
    ``gravity`` (3,) [m/s^2].

    Only the planes flagged in ``p_near[i]`` (within reach at the last neighbour build, see
    :func:`plane_near_flags`) or in ``p_flag[i]`` (touching at the last step) are tested.
    Spheres are taken in blocks whose plane contacts are gathered into the scratch of
    :func:`pair_forces` and computed in one vectorised loop (:func:`_plane_block`). Thread
    u's buffer is read only in the range ``touched[u]`` that :func:`pair_forces` wrote.

    ``wall_part`` (T, P, 6) receives each chunk's force and torque ON each plane
    (about its reference point), reduced by the caller in a fixed order. With ``kick``
    (plain spheres, no meshes) the second half kick is fused in, saving a pass; a
    non-finite velocity is flagged in ``err`` (T, 2).
    """
    pos, vel, omg, rad, mat, meff, ieff = sph.pos, sph.vel, sph.omg, sph.rad, sph.mat, sph.meff, sph.ieff
    s_force, s_torque, invm, invI = sph.force, sph.torque, sph.invm, sph.invI
    fbuf, tbuf = work.fbuf, work.tbuf
    p_point, p_normal, p_mat, p_ref, p_ht, p_hr, p_flag = planes
    t_mur, t_etar, t_model = tab.mu_r, tab.eta_r, tab.model
    t_other, any_other = fac.other, fac.any_other
    xs, ys, idx, touched = scr
    half_dt = 0.5 * dt
    n = pos.shape[0]
    P = p_point.shape[0]
    for t in prange(T):
        for p in range(P):
            for c in range(6):
                wall_part[t, p, c] = 0.0
        X = xs[t]
        Y = ys[t]
        I = idx[t]
        b0 = (n * t) // T
        i_end = (n * (t + 1)) // T
        while b0 < i_end:
            # spheres b0 .. b1: forces from the pair buffers, plane contacts gathered
            nw = 0
            b1 = b0
            while b1 < i_end and nw + P <= PAIR_BLOCK:
                # unsigned indices: no negative-index wraparound in the hot loop
                i = np.uint64(b1)
                fx = 0.0
                fy = 0.0
                fz = 0.0
                tx = 0.0
                ty = 0.0
                tz = 0.0
                for u0 in range(T):
                    if b1 < touched[u0, 0] or b1 > touched[u0, 1]:
                        continue
                    u = np.uint64(u0)
                    fx += fbuf[u, i, 0]
                    fy += fbuf[u, i, 1]
                    fz += fbuf[u, i, 2]
                    tx += tbuf[u, i, 0]
                    ty += tbuf[u, i, 1]
                    tz += tbuf[u, i, 2]
                    fbuf[u, i, 0] = 0.0
                    fbuf[u, i, 1] = 0.0
                    fbuf[u, i, 2] = 0.0
                    tbuf[u, i, 0] = 0.0
                    tbuf[u, i, 1] = 0.0
                    tbuf[u, i, 2] = 0.0
                set_row3(s_force, i, fx, fy, fz)
                set_row3(s_torque, i, tx, ty, tz)
                bits = p_flag[i]
                near = p_near[i] | bits
                for p in range(P if near != 0 else 0):
                    bit = np.int64(1) << p
                    if (near & bit) == 0:
                        continue
                    nx = p_normal[p, 0]
                    ny = p_normal[p, 1]
                    nz = p_normal[p, 2]
                    h = (
                        (pos[i, 0] - p_point[p, 0]) * nx
                        + (pos[i, 1] - p_point[p, 1]) * ny
                        + (pos[i, 2] - p_point[p, 2]) * nz
                    )
                    overlap = rad[i] - h
                    if overlap <= 0.0:
                        # contact ended (or never was): clear the history only if it was set
                        if bits & bit:
                            p_ht[p, i, 0] = 0.0
                            p_ht[p, i, 1] = 0.0
                            p_ht[p, i, 2] = 0.0
                            if use_p_hr:
                                p_hr[p, i, 0] = 0.0
                                p_hr[p, i, 1] = 0.0
                                p_hr[p, i, 2] = 0.0
                            bits &= ~bit
                        continue
                    bits |= bit
                    c = np.uint64(nw)
                    _put3(X, c, WI_NX, nx, ny, nz)
                    X[_col(c, WI_OVERLAP)] = overlap
                    X[_col(c, WI_RI)] = rad[i]
                    _put3(X, c, WI_VX, vel[i, 0], vel[i, 1], vel[i, 2])
                    _put3(X, c, WI_WX, omg[i, 0], omg[i, 1], omg[i, 2])
                    X[_col(c, WI_M)] = meff[i]
                    X[_col(c, WI_I)] = ieff[i]
                    _put3(X, c, WI_HX, p_ht[p, i, 0], p_ht[p, i, 1], p_ht[p, i, 2])
                    _put_factors(X, c, WI_ESTAR, tab, fac, mat[i], p_mat[p])
                    I[_col(c, IX_I)] = i
                    I[_col(c, IX_PLANE)] = p
                    nw += 1
                p_flag[i] = bits
                b1 += 1
            _plane_block(X, Y, nw, dt)
            for c0 in range(nw):
                c = np.uint64(c0)
                i = I[_col(c, IX_I)]
                p = np.int64(I[_col(c, IX_PLANE)])
                cfx, cfy, cfz = _get3(Y, c, WO_FX)
                ctx, cty, ctz = _get3(Y, c, WO_TX)
                p_ht[p, i, 0], p_ht[p, i, 1], p_ht[p, i, 2] = _get3(Y, c, WO_HX)
                nx, ny, nz = _get3(X, c, WI_NX)
                overlap = X[_col(c, WI_OVERLAP)]
                if any_other:
                    mi = mat[i]
                    mw = p_mat[p]
                    if t_other[mi, mw]:
                        # planes rest: the spin relative to the wall is the sphere's own
                        rx, ry, rz = wall_rolling(
                            p_hr, (p, i), (nx, ny, nz), overlap, rad[i], (omg[i, 0], omg[i, 1], omg[i, 2]),
                            meff[i], ieff[i], (0.0, 0.0, 0.0),
                            (Y[_col(c, WO_FN)], Y[_col(c, WO_FE)], Y[_col(c, WO_KN)]),
                            (t_model[mi, mw], t_mur[mi, mw], t_etar[mi, mw]), dt,
                        )
                        ctx += rx
                        cty += ry
                        ctz += rz
                add_row3(s_force, i, cfx, cfy, cfz)
                add_row3(s_torque, i, ctx, cty, ctz)
                # reaction on the plane: minus the sphere's force and its moment about the
                # plane's reference point, (c - ref) x F + torque about its centre (the
                # rolling-resistance couple included: angular momentum is conserved pairwise)
                qx = pos[i, 0] - p_ref[p, 0]
                qy = pos[i, 1] - p_ref[p, 1]
                qz = pos[i, 2] - p_ref[p, 2]
                wall_part[t, p, 0] -= cfx
                wall_part[t, p, 1] -= cfy
                wall_part[t, p, 2] -= cfz
                wall_part[t, p, 3] -= qy * cfz - qz * cfy + ctx
                wall_part[t, p, 4] -= qz * cfx - qx * cfz + cty
                wall_part[t, p, 5] -= qx * cfy - qy * cfx + ctz
            if kick:
                _half_kick(b0, b1, vel, omg, invm, invI, s_force, s_torque, gravity, half_dt, err, t)
            b0 = b1


@njit(parallel=True, cache=True)
def plane_near_flags(pos, rad, p_point, p_normal, reach, out, T):
    """Bit p of ``out[i]`` set when sphere i is within its radius + ``reach`` [m] of plane p.

    Built with ``reach`` = the skin at every neighbour build: until the next build no
    sphere moves more than half the skin, so a plane without the bit cannot be touched
    (planes do not move during a run).
    """
    n = pos.shape[0]
    P = p_point.shape[0]
    for t in prange(T):
        for i in range((n * t) // T, (n * (t + 1)) // T):
            bits = np.int64(0)
            for p in range(P):
                h = (
                    (pos[i, 0] - p_point[p, 0]) * p_normal[p, 0]
                    + (pos[i, 1] - p_point[p, 1]) * p_normal[p, 1]
                    + (pos[i, 2] - p_point[p, 2]) * p_normal[p, 2]
                )
                if h < rad[i] + reach:
                    bits |= np.int64(1) << p
            out[i] = bits

