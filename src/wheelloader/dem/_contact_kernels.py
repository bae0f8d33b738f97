"""Compiled contact pieces shared by the plane path (:mod:`._kernels`) and the mesh path
(:mod:`._mesh_kernels`): the sphere-wall Hertz-Mindlin contact with its rolling torque, and
the rotation matrix of a quaternion. Both kernel modules import from here, so neither
imports the other.

Units: SI (m, s, kg, N, N m, rad).
"""

from __future__ import annotations

from numba import njit

from .contact import (
    ROLL_CDT,
    ROLL_EDEM_STANDARD,
    hertz_mindlin_law,
    rolling_torque_cdt,
    rolling_torque_constant,
    rolling_torque_epsd,
)

__all__ = ["ROLLING_INERTIA_FACTOR", "quat_to_matrix", "wall_contact"]

#: Moment of inertia of a solid sphere about a tangent axis through its contact point, in
#: units of m r^2: 2/5 about the centre plus 1 (parallel-axis theorem). The epsd rolling
#: damping takes it as the rolling inertia I_r = 1.4 m r^2 of a sphere on a wall and
#: I_r = 1.4 (m_i r_i^2)(m_j r_j^2) / (m_i r_i^2 + m_j r_j^2) for a pair (Ai, Chen, Rotter and
#: Ooi, "Assessment of rolling resistance models in discrete element simulations", Powder
#: Technol. 206 (2011) 269-282, with solid spheres).
ROLLING_INERTIA_FACTOR = 1.4


@njit(inline="always", cache=True)
def quat_to_matrix(q0, q1, q2, q3):
    """Rotation matrix entries (row-major) of the unit quaternion (w, x, y, z)."""
    return (
        1.0 - 2.0 * (q2 * q2 + q3 * q3),
        2.0 * (q1 * q2 - q0 * q3),
        2.0 * (q1 * q3 + q0 * q2),
        2.0 * (q1 * q2 + q0 * q3),
        1.0 - 2.0 * (q1 * q1 + q3 * q3),
        2.0 * (q2 * q3 - q0 * q1),
        2.0 * (q1 * q3 - q0 * q2),
        2.0 * (q2 * q3 + q0 * q1),
        1.0 - 2.0 * (q1 * q1 + q2 * q2),
    )


@njit(cache=True)
def wall_contact(
    ht3,
    hr3,
    ha,
    hb,
    px,
    py,
    pz,
    nx,
    ny,
    nz,
    overlap,
    ri,
    vix,
    viy,
    viz,
    wix,
    wiy,
    wiz,
    wvx,
    wvy,
    wvz,
    wwx,
    wwy,
    wwz,
    m_i,
    i_i,
    e_star,
    g_star,
    c_n,
    ratio_t,
    mu_s,
    mu_r,
    eta_r,
    model,
    dt,
):
    """Force and torque on a sphere touching a wall (R* = R_i, m* = m_i).

    The contact's tangential history is ``ht3[ha, hb]`` (3,) [m] and its epsd rolling torque
    ``hr3[ha, hb]`` [N m], both updated in place (indices, not views: a view per contact
    costs reference counting in the plane loop).

    ``(px, py, pz)`` is the sphere centre, ``n`` the unit normal from the wall contact
    point to the centre, ``wv``/``ww`` the wall's velocity at the contact point and its
    angular velocity. The contact point is the middle of the overlap, ``a = R_i - d/2``
    from the centre, as for two spheres and as LIGGGHTS 3.8 takes it for walls; ``a`` is
    the lever of the tangential force and of the EDEM-standard rolling torque (CDT takes R*).
    ``c_n``, ``ratio_t``: damping factors of the material pair (:func:`pair_tables`).
    Returns (fx, fy, fz, tx, ty, tz) on the sphere [N, N m].
    """
    a = ri - 0.5 * overlap
    wx = a * wix
    wy = a * wiy
    wz = a * wiz
    vrx = vix - wvx - (wy * nz - wz * ny)
    vry = viy - wvy - (wz * nx - wx * nz)
    vrz = viz - wvz - (wx * ny - wy * nx)
    fx, fy, fz, ftx, fty, ftz, fn, fe, kn, hx, hy, hz = hertz_mindlin_law(
        nx, ny, nz, vrx, vry, vrz, overlap, e_star, g_star, ri, m_i, c_n, ratio_t, mu_s,
        ht3[ha, hb, 0], ht3[ha, hb, 1], ht3[ha, hb, 2], dt,
    )
    ht3[ha, hb, 0] = hx
    ht3[ha, hb, 1] = hy
    ht3[ha, hb, 2] = hz
    cx = ny * ftz - nz * fty
    cy = nz * ftx - nx * ftz
    cz = nx * fty - ny * ftx
    tx = -a * cx
    ty = -a * cy
    tz = -a * cz
    if mu_r > 0.0:
        if model == ROLL_CDT:
            rx, ry, rz = rolling_torque_cdt(
                wix - wwx, wiy - wwy, wiz - wwz, nx, ny, nz, mu_r * fe * ri, i_i, 1.0, dt
            )
        else:
            rx, ry, rz = _other_rolling_wall(
                hr3, ha, hb, nx, ny, nz, overlap, ri, wix, wiy, wiz, wix - wwx, wiy - wwy, wiz - wwz,
                m_i, i_i, fn, fe, kn, model, mu_r, eta_r, dt,
            )
        tx += rx
        ty += ry
        tz += rz
    return fx, fy, fz, tx, ty, tz


@njit(cache=True)
def _other_rolling_wall(
    hr3, ha, hb, nx, ny, nz, overlap, ri, wx, wy, wz, wrx, wry, wrz, m_i, i_i, fn, fe, kn, model, mu_r,
    eta_r, dt,
):
    """EDEM-standard or epsd rolling torque of a sphere on a wall [N m].

    ``w`` is the sphere's own spin (EDEM standard), ``wr`` its spin relative to the wall
    (epsd, whose spring torque ``hr3[ha, hb]`` is updated in place); ``fn``, ``fe`` [N] and
    ``kn`` [N/m] come from the Hertz-Mindlin law of the contact.
    """
    if model == ROLL_EDEM_STANDARD:
        return rolling_torque_constant(wx, wy, wz, mu_r * abs(fn) * (ri - 0.5 * overlap), i_i, dt)
    wn = wrx * nx + wry * ny + wrz * nz
    return rolling_torque_epsd(
        hr3[ha, hb], nx, ny, nz, wrx - wn * nx, wry - wn * ny, wrz - wn * nz, kn, fe, ri, mu_r, eta_r,
        ROLLING_INERTIA_FACTOR * m_i * ri * ri, dt,
    )
