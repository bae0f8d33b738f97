"""Compiled velocity-Verlet integration kernels of the DEM time loop (numba).

Plain spheres are kicked and drifted directly; rigid clumps integrate their bodies (centre
of mass, world angular momentum, quaternion w-x-y-z) and place their spheres from them.
The error codes :data:`ERR_NONFINITE` and :data:`ERR_MOVED_TOO_FAR` mark a sphere whose
state became non-finite or that moved more than its radius in one step.

Units: SI (m, s, kg, rad).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ._contact_kernels import quat_to_matrix
from ._row_kernels import add_row3, set_row3

ERR_NONFINITE = 1
ERR_MOVED_TOO_FAR = 2


@njit(inline="always", cache=True)
def _omega_from_L(q0, q1, q2, q3, invI, Lx, Ly, Lz):
    """World angular velocity w = R diag(1/I) R^T L [rad/s] of a body with orientation q."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = quat_to_matrix(q0, q1, q2, q3)
    bx = (r00 * Lx + r10 * Ly + r20 * Lz) * invI[0]
    by = (r01 * Lx + r11 * Ly + r21 * Lz) * invI[1]
    bz = (r02 * Lx + r12 * Ly + r22 * Lz) * invI[2]
    return (r00 * bx + r01 * by + r02 * bz, r10 * bx + r11 * by + r12 * bz, r20 * bx + r21 * by + r22 * bz)


@njit(inline="always", cache=True)
def _rotate_quat(q0, q1, q2, q3, wx, wy, wz, h):
    """exp(h w) * q: rotate the orientation q by the angle h|w| about w (world frame)."""
    wm = math.sqrt(wx * wx + wy * wy + wz * wz)
    ang = 0.5 * h * wm
    if wm > 0.0:
        s = math.sin(ang) / wm
    else:
        s = 0.5 * h
    c = math.cos(ang)
    px = s * wx
    py = s * wy
    pz = s * wz
    r0 = c * q0 - px * q1 - py * q2 - pz * q3
    r1 = c * q1 + px * q0 + py * q3 - pz * q2
    r2 = c * q2 - px * q3 + py * q0 + pz * q1
    r3 = c * q3 + px * q2 - py * q1 + pz * q0
    nrm = 1.0 / math.sqrt(r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3)
    return r0 * nrm, r1 * nrm, r2 * nrm, r3 * nrm


# ----------------------------------------------------------------------------- integration
@njit(parallel=True, cache=True)
def kick_drift_spheres(pos, vel, omg, rad, invm, invI, s_force, s_torque, gravity, dt, err, ref, md, T):
    """Half kick with the last forces, then a full drift; flags non-finite or > radius moves.

    Non-finite state is caught here every step at the cost of a few additions: a NaN or
    infinite force makes the velocity (hence the move) non-finite, and the new position is
    folded into the move's test, so a NaN position (which moves by a finite amount) is found
    as a NaN velocity is.

    ``err`` (T, 2): sphere index and kind of the first offending sphere per chunk (-1 if none).
    ``md`` (T,) receives each chunk's largest squared displacement from ``ref`` (the
    positions at the last neighbour build) [m^2], so no separate pass is needed.
    """
    n = pos.shape[0]
    h = 0.5 * dt
    for t in prange(T):
        err[t, 0] = -1
        err[t, 1] = 0
        m2 = 0.0
        for i0 in range((n * t) // T, (n * (t + 1)) // T):
            i = np.uint64(i0)
            im = invm[i]
            vx = vel[i, 0] + h * (s_force[i, 0] * im + gravity[0])
            vy = vel[i, 1] + h * (s_force[i, 1] * im + gravity[1])
            vz = vel[i, 2] + h * (s_force[i, 2] * im + gravity[2])
            vel[i, 0] = vx
            vel[i, 1] = vy
            vel[i, 2] = vz
            ii = invI[i]
            omg[i, 0] += h * s_torque[i, 0] * ii
            omg[i, 1] += h * s_torque[i, 1] * ii
            omg[i, 2] += h * s_torque[i, 2] * ii
            dx = dt * vx
            dy = dt * vy
            dz = dt * vz
            d2 = dx * dx + dy * dy + dz * dz
            px = pos[i, 0] + dx
            py = pos[i, 1] + dy
            pz = pos[i, 2] + dz
            pos[i, 0] = px
            pos[i, 1] = py
            pos[i, 2] = pz
            # 0 * x is 0 for finite x and NaN for NaN/inf, so one test (the move's) also catches
            # a non-finite position; for finite state chk == d2 exactly (spins and velocities
            # are tested after the second half kick, forces enter through the velocity)
            chk = d2 + 0.0 * (px + py + pz)
            if not (chk <= rad[i] * rad[i]):
                if err[t, 0] < 0:
                    err[t, 0] = i0
                    err[t, 1] = ERR_NONFINITE if not math.isfinite(chk) else ERR_MOVED_TOO_FAR
            ex = px - ref[i, 0]
            ey = py - ref[i, 1]
            ez = pz - ref[i, 2]
            e2 = ex * ex + ey * ey + ez * ez
            if not (e2 <= m2):
                m2 = e2
        md[t] = m2


@njit(cache=True)
def _half_kick(i_start, i_end, vel, omg, invm, invI, s_force, s_torque, gravity, h, err, t):
    """Half kick ``h`` [s] of spheres i_start .. i_end; the first non-finite one goes to ``err[t]``."""
    for i0 in range(i_start, i_end):
        i = np.uint64(i0)
        im = invm[i]
        ii = invI[i]
        vel[i, 0] += h * (s_force[i, 0] * im + gravity[0])
        vel[i, 1] += h * (s_force[i, 1] * im + gravity[1])
        vel[i, 2] += h * (s_force[i, 2] * im + gravity[2])
        omg[i, 0] += h * s_torque[i, 0] * ii
        omg[i, 1] += h * s_torque[i, 1] * ii
        omg[i, 2] += h * s_torque[i, 2] * ii
        s = vel[i, 0] + vel[i, 1] + vel[i, 2] + omg[i, 0] + omg[i, 1] + omg[i, 2]
        if not math.isfinite(s) and err[t, 0] < 0:
            err[t, 0] = i0
            err[t, 1] = ERR_NONFINITE


@njit(parallel=True, cache=True)
def kick_spheres(vel, omg, invm, invI, s_force, s_torque, gravity, dt, err, T):
    """Second half kick of velocity Verlet; flags non-finite velocities."""
    n = vel.shape[0]
    for t in prange(T):
        _half_kick(
            (n * t) // T, (n * (t + 1)) // T, vel, omg, invm, invI, s_force, s_torque, gravity, 0.5 * dt,
            err, t,
        )


@njit(parallel=True, cache=True)
def reduce_bodies(b_pos, b_start, s_pos, s_force, s_torque, b_force, b_torque, T):
    """Total force and torque (about the centre of mass) on each clump from its spheres."""
    nb = b_pos.shape[0]
    for t in prange(T):
        for b in range((nb * t) // T, (nb * (t + 1)) // T):
            set_row3(b_force, b, 0.0, 0.0, 0.0)
            set_row3(b_torque, b, 0.0, 0.0, 0.0)
            for s in range(b_start[b], b_start[b + 1]):
                rx = s_pos[s, 0] - b_pos[b, 0]
                ry = s_pos[s, 1] - b_pos[b, 1]
                rz = s_pos[s, 2] - b_pos[b, 2]
                sfx = s_force[s, 0]
                sfy = s_force[s, 1]
                sfz = s_force[s, 2]
                add_row3(b_force, b, sfx, sfy, sfz)
                add_row3(
                    b_torque, b, s_torque[s, 0] + ry * sfz - rz * sfy, s_torque[s, 1] + rz * sfx - rx * sfz,
                    s_torque[s, 2] + rx * sfy - ry * sfx,
                )


@njit(parallel=True, cache=True)
def update_clump_spheres(
    b_pos, b_vel, b_L, b_q, b_invI, b_omg, b_start, s_off, s_pos, s_vel, s_omg, positions, T
):
    """Sphere velocities (and positions if ``positions``) from the rigid-body state."""
    nb = b_pos.shape[0]
    for t in prange(T):
        for b in range((nb * t) // T, (nb * (t + 1)) // T):
            q = b_q[b]
            wx, wy, wz = _omega_from_L(q[0], q[1], q[2], q[3], b_invI[b], b_L[b, 0], b_L[b, 1], b_L[b, 2])
            b_omg[b, 0] = wx
            b_omg[b, 1] = wy
            b_omg[b, 2] = wz
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = quat_to_matrix(q[0], q[1], q[2], q[3])
            for s in range(b_start[b], b_start[b + 1]):
                ox = s_off[s, 0]
                oy = s_off[s, 1]
                oz = s_off[s, 2]
                rx = r00 * ox + r01 * oy + r02 * oz
                ry = r10 * ox + r11 * oy + r12 * oz
                rz = r20 * ox + r21 * oy + r22 * oz
                if positions:
                    s_pos[s, 0] = b_pos[b, 0] + rx
                    s_pos[s, 1] = b_pos[b, 1] + ry
                    s_pos[s, 2] = b_pos[b, 2] + rz
                s_vel[s, 0] = b_vel[b, 0] + wy * rz - wz * ry
                s_vel[s, 1] = b_vel[b, 1] + wz * rx - wx * rz
                s_vel[s, 2] = b_vel[b, 2] + wx * ry - wy * rx
                s_omg[s, 0] = wx
                s_omg[s, 1] = wy
                s_omg[s, 2] = wz


@njit(parallel=True, cache=True)
def kick_drift_bodies(b_pos, b_vel, b_L, b_q, b_invm, b_invI, b_force, b_torque, gravity, dt, drift, T):
    """Half kick of the clumps (linear velocity, world angular momentum) and, if ``drift``, a drift.

    The orientation is advanced with the implicit-midpoint angular velocity: the
    spin at the half-rotated orientation (angular momentum held fixed during the
    drift), a second-order, time-reversible update that keeps |q| = 1.
    """
    nb = b_pos.shape[0]
    h = 0.5 * dt
    for t in prange(T):
        for b in range((nb * t) // T, (nb * (t + 1)) // T):
            im = b_invm[b]
            for a in range(3):
                b_vel[b, a] += h * (b_force[b, a] * im + gravity[a])
                b_L[b, a] += h * b_torque[b, a]
            if drift:
                for a in range(3):
                    b_pos[b, a] += dt * b_vel[b, a]
                q = b_q[b]
                invI = b_invI[b]
                Lx = b_L[b, 0]
                Ly = b_L[b, 1]
                Lz = b_L[b, 2]
                q0 = q[0]
                q1 = q[1]
                q2 = q[2]
                q3 = q[3]
                wx, wy, wz = _omega_from_L(q0, q1, q2, q3, invI, Lx, Ly, Lz)
                # two fixed-point passes of the implicit midpoint rule
                for _ in range(2):
                    h0, h1, h2, h3 = _rotate_quat(q0, q1, q2, q3, wx, wy, wz, h)
                    wx, wy, wz = _omega_from_L(h0, h1, h2, h3, invI, Lx, Ly, Lz)
                r0, r1, r2, r3 = _rotate_quat(q0, q1, q2, q3, wx, wy, wz, dt)
                q[0] = r0
                q[1] = r1
                q[2] = r2
                q[3] = r3


@njit(parallel=True, cache=True)
def max_displacement2(pos, ref, T, out):
    """Largest squared displacement of any sphere since the last neighbour build [m^2]."""
    n = pos.shape[0]
    for t in prange(T):
        m = 0.0
        for i in range((n * t) // T, (n * (t + 1)) // T):
            dx = pos[i, 0] - ref[i, 0]
            dy = pos[i, 1] - ref[i, 1]
            dz = pos[i, 2] - ref[i, 2]
            d2 = dx * dx + dy * dy + dz * dz
            if not (d2 <= m):
                m = d2
        out[t] = m
    m = 0.0
    for t in range(T):
        if not (out[t] <= m):
            m = out[t]
    return m


@njit(cache=True)
def wrap_and_check(pos, lo, hi, periodic, ref, wrap):
    """Wrap positions into periodic axes (if ``wrap``), copy them to ``ref``; count points outside the box."""
    n = pos.shape[0]
    count = 0
    for i in range(n):
        out = False
        for a in range(3):
            x = pos[i, a]
            if periodic[a]:
                if wrap:
                    length = hi[a] - lo[a]
                    x -= length * math.floor((x - lo[a]) / length)
                    pos[i, a] = x
            elif x < lo[a] or x > hi[a]:
                out = True
            ref[i, a] = x
        if out:
            count += 1
    return count


@njit(cache=True)
def wrap_bodies(b_pos, lo, hi, periodic):
    """Wrap clump centres into the periodic axes."""
    for b in range(b_pos.shape[0]):
        for a in range(3):
            if periodic[a]:
                length = hi[a] - lo[a]
                b_pos[b, a] -= length * math.floor((b_pos[b, a] - lo[a]) / length)


@njit(cache=True)
def count_outside(points, lo, hi, periodic):
    """Number of points outside the box along a non-periodic axis."""
    count = 0
    for i in range(points.shape[0]):
        for a in range(3):
            if not periodic[a] and (points[i, a] < lo[a] or points[i, a] > hi[a]):
                count += 1
                break
    return count


@njit(parallel=True, cache=True)
def check_sphere_moves(s_pos, s_vel, s_rad, dt, err, T):
    """Flag a sphere whose velocity or position is non-finite or that moves more than its radius
    in one step (``s_pos`` [m], ``s_vel`` [m/s])."""
    n = s_vel.shape[0]
    for t in prange(T):
        err[t, 0] = -1
        err[t, 1] = 0
        for i in range((n * t) // T, (n * (t + 1)) // T):
            d2 = (s_vel[i, 0] ** 2 + s_vel[i, 1] ** 2 + s_vel[i, 2] ** 2) * dt * dt
            chk = d2 + 0.0 * (s_pos[i, 0] + s_pos[i, 1] + s_pos[i, 2])  # NaN if a position is NaN
            if not (chk <= s_rad[i] * s_rad[i]) and err[t, 0] < 0:
                err[t, 0] = i
                err[t, 1] = ERR_NONFINITE if not math.isfinite(chk) else ERR_MOVED_TOO_FAR


@njit(cache=True)
def _report_first_error(err, T, err_out, step):
    """Whether a chunk flagged a sphere in ``err`` (T, 2); if so ``err_out`` receives the step,
    sphere index and kind of the first flagged one (chunks in order)."""
    for t in range(T):
        if err[t, 0] >= 0:
            err_out[0] = step
            err_out[1] = err[t, 0]
            err_out[2] = err[t, 1]
            return True
    return False
