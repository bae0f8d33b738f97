"""Reference contact laws for the tests: the Hertz-Mindlin law written term by term.

The kernels use the fused, branch-free ``contact.hertz_mindlin_law``; these are the same
laws in the textbook order (Hertz normal force, viscous damping of Tsuji, Tanaka and Ishida,
Powder Technol. 71 (1992) 239-250; Mindlin's no-slip tangential spring with history and the
Coulomb cap, in the conventions of LIGGGHTS 3.8 ``gran model hertz tangential history``),
evaluated contact by contact in the tests to check the compiled kernels. They moved here
from ``wheelloader.dem.contact``, which keeps the laws the engine runs.

Units: SI (m, s, kg, N).
"""

from __future__ import annotations

import math

from numba import njit

from wheelloader.dem.contact import damping_prefactors, hertz_mindlin_law

_SQRT_5_6 = math.sqrt(5.0 / 6.0)


@njit
def hertz_normal_force(overlap, e_star, r_star):
    """Elastic Hertz normal force 4/3 E* sqrt(R*) d^1.5 [N] and stiffness S_n = 2 E* sqrt(R* d) [N/m]."""
    root = math.sqrt(r_star * overlap)
    return (4.0 / 3.0) * e_star * root * overlap, 2.0 * e_star * root


@njit
def normal_force(overlap, vn, e_star, r_star, m_star, beta):
    """Normal force on i along n (unclipped: LIGGGHTS ``limitForce off``) [N] and its elastic part [N].

    ``vn`` [m/s] is the normal relative velocity (v_i - v_j).n with n from j to i;
    negative while approaching, so the damping term is repulsive then.
    Returns ``(fn, fn_elastic, k_n)`` with k_n = 4/3 E* sqrt(R* d) [N/m] (the secant
    stiffness LIGGGHTS calls ``kn``, used by ``epsd``).
    """
    fe, s_n = hertz_normal_force(overlap, e_star, r_star)
    # beta <= 0: the damping coefficient -2 sqrt(5/6) beta sqrt(S_n m*) is >= 0
    gamma_n = -2.0 * _SQRT_5_6 * beta * math.sqrt(s_n * m_star)
    fn = fe - gamma_n * vn
    return fn, fe, fe / overlap


@njit
def tangential_force(hist, nx, ny, nz, vtx, vty, vtz, overlap, fn, g_star, r_star, m_star, beta, mu_s, dt):
    """Mindlin no-slip tangential force with history, LIGGGHTS 3.8 conventions.

    ``hist`` (3,) is the stored tangential displacement [m] of this contact,
    updated in place: incremented by ``v_t dt``, then projected into the current
    tangent plane (its normal component removed), as LIGGGHTS 3.8 does. Returns
    the tangential force on i ``(ftx, fty, ftz)`` [N].
    """
    # increment, then project into the current tangent plane (LIGGGHTS 3.8 order)
    hx = hist[0] + vtx * dt
    hy = hist[1] + vty * dt
    hz = hist[2] + vtz * dt
    hn = hx * nx + hy * ny + hz * nz
    hx -= hn * nx
    hy -= hn * ny
    hz -= hn * nz
    s_t = 8.0 * g_star * math.sqrt(r_star * overlap)
    ftx = -s_t * hx
    fty = -s_t * hy
    ftz = -s_t * hz
    f_shear = s_t * math.sqrt(hx * hx + hy * hy + hz * hz)
    f_coulomb = mu_s * abs(fn)
    if f_shear > f_coulomb:
        # sliding: rescale the spring to the Coulomb limit, no damping
        if f_shear > 0.0:
            ratio = f_coulomb / f_shear
            ftx *= ratio
            fty *= ratio
            ftz *= ratio
            hx = -ftx / s_t
            hy = -fty / s_t
            hz = -ftz / s_t
        else:
            ftx = 0.0
            fty = 0.0
            ftz = 0.0
    else:
        gamma_t = -2.0 * _SQRT_5_6 * beta * math.sqrt(s_t * m_star)
        ftx -= gamma_t * vtx
        fty -= gamma_t * vty
        ftz -= gamma_t * vtz
    hist[0] = hx
    hist[1] = hy
    hist[2] = hz
    return ftx, fty, ftz


@njit
def hertz_mindlin(hist, nx, ny, nz, vrx, vry, vrz, overlap, e_star, g_star, r_star, m_star, beta, mu_s, dt):
    """:func:`hertz_mindlin_law` with the tangential displacement in ``hist`` (3,) [m], updated in place.

    For single contacts (walls, meshes); ``beta`` [1] is the damping ratio of the
    restitution. Returns ``(fx, fy, fz, ftx, fty, ftz, fn, fe, kn)`` as the law does.
    """
    c_n, ratio_t = damping_prefactors(beta, e_star, g_star)
    fx, fy, fz, ftx, fty, ftz, fn, fe, kn, hx, hy, hz = hertz_mindlin_law(
        (nx, ny, nz), (vrx, vry, vrz), overlap, (e_star, g_star, c_n, ratio_t, mu_s), r_star, m_star,
        (hist[0], hist[1], hist[2]), dt,
    )
    hist[0] = hx
    hist[1] = hy
    hist[2] = hz
    return fx, fy, fz, ftx, fty, ftz, fn, fe, kn
