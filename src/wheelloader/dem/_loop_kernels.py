"""The compiled time loop of the DEM engine (numba): :func:`run_chunk`.

One call advances many velocity-Verlet steps in compiled code over the containers of
:mod:`wheelloader.dem.state`: neighbour list (``_neighbour_kernels``), pair and plane forces
(``_kernels``), mesh contacts (``_mesh_kernels``), integration of spheres and clumps
(``_integrate_kernels``), sensor sampling. None of those modules imports this one.

Determinism: parallel loops run over ``T`` fixed chunks with per-thread force buffers
reduced in a fixed order, so a run is bit-for-bit reproducible for a given thread count.
Units: SI (m, s, kg, N, N m, rad).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._integrate_kernels import (
    ERR_NONFINITE,
    _report_first_error,
    check_sphere_moves,
    count_outside,
    kick_drift_bodies,
    kick_drift_spheres,
    kick_spheres,
    max_displacement2,
    reduce_bodies,
    update_clump_spheres,
    wrap_and_check,
    wrap_bodies,
)
from ._kernels import (
    F_ACC_COUNT,
    F_FORCE_REBUILD,
    F_MESH_POSED,
    F_MESH_REBUILD,
    F_REBUILDS_SINCE_SORT,
    F_REMOVE_PENDING,
    F_SORT_EVERY,
    F_SORT_PENDING,
    F_TOTAL_REBUILDS,
    STATUS_DONE,
    STATUS_ERROR,
    STATUS_HOUSEKEEPING,
    finish_forces,
    pair_forces,
    pair_scratch,
    pair_tables,
    plane_near_flags,
)
from ._mesh_kernels import max_corner_move2, mesh_forces, pose_triangles
from ._neighbour_kernels import build_neighbour_list
from .mesh import mesh_candidates
from .state import ChunkResult, Domain, NeighbourList

__all__ = ["run_chunk"]


@njit(cache=True)
def run_chunk(ctl, sph, bod, tab, planes, cur, spare, work, sensors, meshes, slots, scratch):
    """Advance up to ``ctl.nsteps`` velocity-Verlet steps entirely in compiled code.

    Arguments are the containers of :mod:`wheelloader.dem.state` (``RunControl``,
    ``Spheres``, ``Bodies``, ``PairTables``, ``Planes``, the current and spare
    ``NeighbourList``, ``Work``, ``Sensors``, ``Meshes``, ``MeshSlots``, ``MeshScratch``);
    their arrays are updated in place. Returns a :class:`~wheelloader.dem.state.ChunkResult`:
    ``status`` is STATUS_DONE, STATUS_ERROR (``ctl.err_out`` = step, sphere index, kind) or
    STATUS_HOUSEKEEPING (a spatial sort or a removal of particles that left the box is
    due; the caller does it and calls again), with the steps done, the sensor samples
    written, the two neighbour lists (a build swaps and may regrow them) and the mesh
    candidate lists. Each call ends between two whole steps.
    """
    nsteps, step0, dt, gravity, lo, hi, periodic, skin, T, rigid, use_hr, flags, err_out = ctl
    s_pos, s_vel, s_omg, s_ref, s_rad = sph.pos, sph.vel, sph.omg, sph.ref, sph.rad
    s_force, s_torque = sph.force, sph.torque
    s_invm, s_invI, s_off = sph.invm, sph.invI, sph.off
    b_pos, b_vel, b_L, b_q, b_omg, b_force, b_torque, b_invm, b_invI, b_start = bod
    p_point, p_normal = planes.point, planes.normal
    a_off, a_j, a_uid, a_ht, a_hr, a_row = cur
    b_off, b_j, b_uid, b_ht, b_hr, b_row = spare
    wall_part, wall_last, wall_acc, sample_every, samples, sample_step = sensors
    tris_body, tri_mesh = meshes.tris_body, meshes.tri_mesh
    tris_world, tris_cand = meshes.tris_world, meshes.tris_cand
    mesh_pose, mesh_moving, mesh_mat, any_moving = meshes.pose, meshes.moving, meshes.mat, meshes.any_moving
    cand_off, cand_tri = meshes.cand_off, meshes.cand_tri
    length = hi - lo
    inv_length = 1.0 / length
    err = np.empty((T, 2), dtype=np.int64)
    ns = 0
    W = wall_last.shape[0]
    P = p_point.shape[0]
    half_skin2 = 0.25 * skin * skin
    md_scratch = np.empty(T)
    p_near = np.zeros(s_pos.shape[0], dtype=np.int64)
    fac = pair_tables(tab.e_star, tab.g_star, tab.beta, tab.mu_r, tab.model)
    dom = Domain(lo, hi, periodic, length, inv_length)
    scr = pair_scratch(T)
    if P > 0:
        plane_near_flags(s_pos, s_rad, p_point, p_normal, skin, p_near, T)
    for s in range(nsteps):
        if flags[F_SORT_PENDING] != 0 or flags[F_REMOVE_PENDING] != 0:
            return ChunkResult(
                STATUS_HOUSEKEEPING, s, ns, NeighbourList(a_off, a_j, a_uid, a_ht, a_hr, a_row),
                NeighbourList(b_off, b_j, b_uid, b_ht, b_hr, b_row), cand_off, cand_tri,
            )
        # first half kick and drift
        if rigid:
            kick_drift_bodies(b_pos, b_vel, b_L, b_q, b_invm, b_invI, b_force, b_torque, gravity, dt, True, T)
            update_clump_spheres(
                b_pos, b_vel, b_L, b_q, b_invI, b_omg, b_start, s_off, s_pos, s_vel, s_omg, True, T
            )
            check_sphere_moves(s_pos, s_vel, s_rad, dt, err, T)
        else:
            kick_drift_spheres(
                s_pos, s_vel, s_omg, s_rad, s_invm, s_invI, s_force, s_torque, gravity, dt, err, s_ref,
                md_scratch, T,
            )
        if _report_first_error(err, T, err_out, step0 + s):
            return ChunkResult(
                STATUS_ERROR, s, ns, NeighbourList(a_off, a_j, a_uid, a_ht, a_hr, a_row),
                NeighbourList(b_off, b_j, b_uid, b_ht, b_hr, b_row), cand_off, cand_tri,
            )
        # neighbour list
        need = flags[F_FORCE_REBUILD] != 0
        if not need:
            if rigid:
                need = max_displacement2(s_pos, s_ref, T, md_scratch) > half_skin2
            else:
                for t in range(T):
                    if not (md_scratch[t] <= half_skin2):
                        need = True
        if need:
            if rigid:
                wrap_bodies(b_pos, lo, hi, periodic)
                update_clump_spheres(
                    b_pos, b_vel, b_L, b_q, b_invI, b_omg, b_start, s_off, s_pos, s_vel, s_omg, True, T
                )
                wrap_and_check(s_pos, lo, hi, periodic, s_ref, False)
                outside = count_outside(b_pos, lo, hi, periodic)
            else:
                outside = wrap_and_check(s_pos, lo, hi, periodic, s_ref, True)
            b_off, b_j, b_uid, b_ht, b_hr, b_row = build_neighbour_list(
                sph, ctl, NeighbourList(b_off, b_j, b_uid, b_ht, b_hr, b_row),
                NeighbourList(a_off, a_j, a_uid, a_ht, a_hr, a_row), work,
            )
            a_off, a_j, a_uid, a_ht, a_hr, a_row, b_off, b_j, b_uid, b_ht, b_hr, b_row = (
                b_off,
                b_j,
                b_uid,
                b_ht,
                b_hr,
                b_row,
                a_off,
                a_j,
                a_uid,
                a_ht,
                a_hr,
                a_row,
            )
            if P > 0:
                plane_near_flags(s_pos, s_rad, p_point, p_normal, skin, p_near, T)
            flags[F_FORCE_REBUILD] = 0
            flags[F_TOTAL_REBUILDS] += 1
            flags[F_REBUILDS_SINCE_SORT] += 1
            flags[F_MESH_REBUILD] = 1
            if flags[F_SORT_EVERY] > 0 and flags[F_REBUILDS_SINCE_SORT] >= flags[F_SORT_EVERY]:
                flags[F_SORT_PENDING] = 1
            if outside > 0:
                flags[F_REMOVE_PENDING] = 1
        # forces
        pair_forces(sph, NeighbourList(a_off, a_j, a_uid, a_ht, a_hr, a_row), dom, tab, fac, dt, work, T, scr)
        kick_fused = (not rigid) and mesh_mat.shape[0] == 0
        for t in range(T):
            err[t, 0] = -1
        finish_forces(
            sph, work, planes, p_near, use_hr, tab, fac, dt, wall_part, T, kick_fused, gravity, err, scr
        )
        M = mesh_mat.shape[0]
        if M > 0:
            if flags[F_MESH_POSED] == 0 or any_moving:
                pose_triangles(
                    tris_body, tri_mesh, mesh_pose[s], mesh_moving, flags[F_MESH_POSED] == 0, tris_world, T
                )
                flags[F_MESH_POSED] = 1
            need_c = flags[F_MESH_REBUILD] != 0
            if not need_c and any_moving:
                need_c = max_corner_move2(tris_world, tris_cand) > half_skin2
            if need_c:
                cand_off, cand_tri = mesh_candidates(s_pos, s_rad, tris_world, skin)
                tris_cand[:] = tris_world
                flags[F_MESH_REBUILD] = 0
            mesh_forces(sph, meshes, s, cand_off, cand_tri, slots, tab, fac, dt, wall_part, P, scratch, T)
        for w in range(W):
            for c in range(6):
                v = 0.0
                for t in range(T):
                    v += wall_part[t, w, c]
                wall_last[w, c] = v
        # second half kick
        if rigid:
            reduce_bodies(b_pos, b_start, s_pos, s_force, s_torque, b_force, b_torque, T)
            kick_drift_bodies(
                b_pos, b_vel, b_L, b_q, b_invm, b_invI, b_force, b_torque, gravity, dt, False, T
            )
            update_clump_spheres(
                b_pos, b_vel, b_L, b_q, b_invI, b_omg, b_start, s_off, s_pos, s_vel, s_omg, False, T
            )
            for t in range(T):
                err[t, 0] = -1
            for b in range(b_pos.shape[0]):
                # velocities, angular momenta, positions and orientations of the clumps
                if not math.isfinite(
                    b_vel[b, 0] + b_vel[b, 1] + b_vel[b, 2] + b_L[b, 0] + b_L[b, 1] + b_L[b, 2]
                    + b_pos[b, 0] + b_pos[b, 1] + b_pos[b, 2]
                    + b_q[b, 0] + b_q[b, 1] + b_q[b, 2] + b_q[b, 3]
                ):
                    err[0, 0] = b_start[b]
                    err[0, 1] = ERR_NONFINITE
                    break
        elif not kick_fused:
            for t in range(T):
                err[t, 0] = -1
            kick_spheres(s_vel, s_omg, s_invm, s_invI, s_force, s_torque, gravity, dt, err, T)
        if _report_first_error(err, T, err_out, step0 + s):
            return ChunkResult(
                STATUS_ERROR, s + 1, ns, NeighbourList(a_off, a_j, a_uid, a_ht, a_hr, a_row),
                NeighbourList(b_off, b_j, b_uid, b_ht, b_hr, b_row), cand_off, cand_tri,
            )
        # wall force sensors: average over the sampling interval
        for w in range(W):
            for c in range(6):
                wall_acc[w, c] += wall_last[w, c]
        flags[F_ACC_COUNT] += 1
        if flags[F_ACC_COUNT] >= sample_every:
            inv = 1.0 / flags[F_ACC_COUNT]
            for w in range(W):
                for c in range(6):
                    samples[ns, w, c] = wall_acc[w, c] * inv
                    wall_acc[w, c] = 0.0
            sample_step[ns] = step0 + s + 1
            ns += 1
            flags[F_ACC_COUNT] = 0
    return ChunkResult(
        STATUS_DONE, nsteps, ns, NeighbourList(a_off, a_j, a_uid, a_ht, a_hr, a_row),
        NeighbourList(b_off, b_j, b_uid, b_ht, b_hr, b_row), cand_off, cand_tri,
    )
