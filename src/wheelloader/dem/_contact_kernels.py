"""Compiled contact pieces shared by the plane path (:mod:`._kernels`) and the mesh path
(:mod:`._mesh_kernels`): the sphere-wall Hertz-Mindlin contact (:func:`wall_contact`), its
rolling torque (:func:`wall_rolling`, the wall form of the one rolling dispatch
:func:`~.contact.rolling_torque`), and the rotation matrix of a quaternion. Both kernel
modules import from here, so neither imports the other.

The normal, tangential and rolling sub-models themselves (:func:`~.contact.normal_hertz`,
:func:`~.contact.tangential_mindlin`, :func:`~.contact.rolling_torque`) live in
:mod:`.contact` and are inlined into every path.

Units: SI (m, s, kg, N, N m, rad).
"""

from __future__ import annotations

from numba import njit

from .contact import hertz_mindlin_law, rolling_torque

__all__ = ["ROLLING_INERTIA_FACTOR", "quat_to_matrix", "wall_contact", "wall_rolling"]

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
def wall_contact(hist, slot, n, overlap, sphere, wall, coef, roll, dt):
    """Force and torque on a sphere touching a wall (R* = R_i, m* = m_i).

    ``hist`` = (ht3, hr3): the contact's tangential history is ``ht3[slot]`` (3,) [m] and its
    epsd rolling torque ``hr3[slot]`` [N m], both updated in place (``slot`` = (a, b) indices,
    not views: a view per contact costs reference counting in the loops).

    ``n`` = (nx, ny, nz) is the unit normal from the wall contact point to the centre,
    ``overlap`` d [m], ``sphere`` = (R_i, v_i (3), w_i (3), m_i, I_i), ``wall`` = (the wall's
    velocity at the contact point (3), its angular velocity (3)). The contact point is the
    middle of the overlap, ``a = R_i - d/2`` from the centre, as for two spheres and as
    LIGGGHTS 3.8 takes it for walls; ``a`` is the lever of the tangential force and of the
    EDEM-standard rolling torque (CDT takes R*). ``coef`` = (E*, G*, c_n, ratio_t, mu_s) of
    the material pair (``c_n``, ``ratio_t``: damping factors, :func:`pair_tables`), ``roll``
    = (rolling model code, mu_r, eta_r). Returns (fx, fy, fz, tx, ty, tz) on the sphere [N, N m].
    """
    ht3, hr3 = hist
    ha, hb = slot
    nx, ny, nz = n
    ri, vix, viy, viz, wix, wiy, wiz, m_i, i_i = sphere
    wvx, wvy, wvz, wwx, wwy, wwz = wall
    a = ri - 0.5 * overlap
    wx = a * wix
    wy = a * wiy
    wz = a * wiz
    vrx = vix - wvx - (wy * nz - wz * ny)
    vry = viy - wvy - (wz * nx - wx * nz)
    vrz = viz - wvz - (wx * ny - wy * nx)
    fx, fy, fz, ftx, fty, ftz, fn, fe, kn, hx, hy, hz = hertz_mindlin_law(
        n, (vrx, vry, vrz), overlap, coef, ri, m_i, (ht3[ha, hb, 0], ht3[ha, hb, 1], ht3[ha, hb, 2]), dt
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
    if roll[1] > 0.0:
        rx, ry, rz = wall_rolling(
            hr3, slot, n, overlap, ri, (wix, wiy, wiz), m_i, i_i, (wwx, wwy, wwz), (fn, fe, kn), roll, dt
        )
        tx += rx
        ty += ry
        tz += rz
    return fx, fy, fz, tx, ty, tz


@njit(cache=True)
def wall_rolling(hr3, slot, n, overlap, ri, w_i, m_i, i_i, wall_w, forces, roll, dt):
    """Rolling torque [N m] on a sphere touching a wall: :func:`~.contact.rolling_torque` with
    R* = R_i, the lever a = R_i - d/2, the inertia I_i and the rolling inertia 1.4 m_i R_i^2.

    ``hr3[slot]`` (3,) is the epsd spring torque, updated in place; ``w_i`` the sphere's spin
    and ``wall_w`` the wall's (zero for a plane) [rad/s]; ``forces`` = (F_n, F_e, k_n) of the
    contact's Hertz-Mindlin law [N, N, N/m]; ``roll`` = (model code, mu_r, eta_r).
    """
    fn, fe, kn = forces
    tx, ty, tz, _, _, _ = rolling_torque(
        roll, n, w_i, wall_w, (ri - 0.5 * overlap, 0.0),
        (i_i, 0.0, i_i, 1.0, ROLLING_INERTIA_FACTOR * m_i * ri * ri), ri, fn, fe, kn, hr3, slot, dt,
    )
    return tx, ty, tz
