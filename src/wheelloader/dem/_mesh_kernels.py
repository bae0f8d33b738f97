"""Compiled sphere-mesh contact forces (geometry kernels from :mod:`wheelloader.dem.mesh`).

Every sphere keeps ``K`` mesh-contact slots (mesh index, normal, valid flag, tangential
displacement, epsd rolling torque). Each step the contacts found by
``sphere_mesh_contacts`` inherit the history of the stored slot on the same mesh with
the closest normal (``match_history_slots``), so history survives a sphere sliding
from one triangle to the next, and a sphere on a flat triangulated surface feels one
contact. The wall velocity at the contact point, ``v + w x (q - x)``, enters the contact.
"""

from __future__ import annotations

from numba import njit, prange

from ._contact_kernels import quat_to_matrix, wall_contact
from ._row_kernels import add_row3
from .mesh import match_history_slots, sphere_mesh_contacts


@njit(parallel=True, cache=True)
def pose_triangles(tris_body, tri_mesh, mesh_pose, moving, first, tris_world, T):
    """World triangles from body-frame ones: x + R(q) corner for each triangle's mesh pose (M, 7)."""
    m = tris_body.shape[0]
    for t in prange(T):
        for k in range((m * t) // T, (m * (t + 1)) // T):
            w = tri_mesh[k]
            if not moving[w] and not first:
                continue
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = quat_to_matrix(
                mesh_pose[w, 3], mesh_pose[w, 4], mesh_pose[w, 5], mesh_pose[w, 6]
            )
            for c in range(3):
                bx = tris_body[k, c, 0]
                by = tris_body[k, c, 1]
                bz = tris_body[k, c, 2]
                tris_world[k, c, 0] = mesh_pose[w, 0] + r00 * bx + r01 * by + r02 * bz
                tris_world[k, c, 1] = mesh_pose[w, 1] + r10 * bx + r11 * by + r12 * bz
                tris_world[k, c, 2] = mesh_pose[w, 2] + r20 * bx + r21 * by + r22 * bz


@njit(cache=True)
def max_corner_move2(a, b):
    """Largest squared corner displacement between two triangle snapshots [m^2]."""
    best = 0.0
    for k in range(a.shape[0]):
        for c in range(3):
            d2 = (
                (a[k, c, 0] - b[k, c, 0]) ** 2
                + (a[k, c, 1] - b[k, c, 1]) ** 2
                + (a[k, c, 2] - b[k, c, 2]) ** 2
            )
            if d2 > best:
                best = d2
    return best


@njit(parallel=True, cache=True)
def mesh_forces(sph, meshes, step, cand_off, cand_tri, slots, tab, fac, dt, wall_part, P, scr, T):
    """Add the mesh contact forces to ``s_force``/``s_torque``; reactions into ``wall_part[:, P + mesh]``.

    Containers of :mod:`wheelloader.dem.state`: ``sph`` Spheres (forces added), ``meshes``
    Meshes (the poses of call step ``step`` are used), ``slots`` MeshSlots, ``tab``
    PairTables, ``fac`` PairFactors, ``scr`` MeshScratch (per-thread scratch; ``scr.count``
    (T,) receives each chunk's number of mesh contacts); ``cand_off, cand_tri`` the current
    sphere-triangle candidates, ``dt`` [s], ``P`` planes before the meshes in ``wall_part``.
    """
    pos, vel, omg, rad, mat, meff, ieff = sph.pos, sph.vel, sph.omg, sph.rad, sph.mat, sph.meff, sph.ieff
    s_force, s_torque = sph.force, sph.torque
    tris_world, tri_mesh, mesh_mat = meshes.tris_world, meshes.tri_mesh, meshes.mat
    mesh_pose, mesh_vel, mesh_ref = meshes.pose[step], meshes.vel[step], meshes.ref[step]
    mc_mesh, mc_normal, mc_valid, mc_ht, mc_hr = slots
    t_estar, t_gstar, t_mus = tab.e_star, tab.g_star, tab.mu_s
    t_mur, t_etar, t_model = tab.mu_r, tab.eta_r, tab.model
    t_cn, t_gt = fac.c_n, fac.ratio_t
    sc_point, sc_normal, sc_overlap, sc_mesh, sc_tri, sc_map, sc_ht, sc_hr, count = scr
    n = pos.shape[0]
    K = mc_mesh.shape[1]
    W = mesh_mat.shape[0]
    for t in prange(T):
        for w in range(W):
            for c in range(6):
                wall_part[t, P + w, c] = 0.0
        cnt = 0
        for i in range((n * t) // T, (n * (t + 1)) // T):
            a = cand_off[i]
            b = cand_off[i + 1]
            nnew = 0
            if b > a:
                nnew = sphere_mesh_contacts(
                    pos[i],
                    rad[i],
                    cand_tri[a:b],
                    tris_world,
                    tri_mesh,
                    sc_point[t],
                    sc_normal[t],
                    sc_overlap[t],
                    sc_mesh[t],
                    sc_tri[t],
                )
            if nnew == 0:
                for k in range(K):
                    mc_valid[i, k] = False
                continue
            match_history_slots(
                mc_mesh[i], mc_normal[i], mc_valid[i], sc_mesh[t], sc_normal[t], nnew, sc_map[t]
            )
            for j in range(nnew):
                o = sc_map[t, j]
                for c in range(3):
                    sc_ht[t, j, c] = mc_ht[i, o, c] if o >= 0 else 0.0
                    sc_hr[t, j, c] = mc_hr[i, o, c] if o >= 0 else 0.0
            mi = mat[i]
            for j in range(nnew):
                w = sc_mesh[t, j]
                mw = mesh_mat[w]
                nx = sc_normal[t, j, 0]
                ny = sc_normal[t, j, 1]
                nz = sc_normal[t, j, 2]
                qx = sc_point[t, j, 0]
                qy = sc_point[t, j, 1]
                qz = sc_point[t, j, 2]
                # wall velocity at the contact point: v + w x (q - x)
                rx = qx - mesh_pose[w, 0]
                ry = qy - mesh_pose[w, 1]
                rz = qz - mesh_pose[w, 2]
                wwx = mesh_vel[w, 3]
                wwy = mesh_vel[w, 4]
                wwz = mesh_vel[w, 5]
                wvx = mesh_vel[w, 0] + wwy * rz - wwz * ry
                wvy = mesh_vel[w, 1] + wwz * rx - wwx * rz
                wvz = mesh_vel[w, 2] + wwx * ry - wwy * rx
                fx, fy, fz, tx, ty, tz = wall_contact(
                    (sc_ht, sc_hr),
                    (t, j),
                    (nx, ny, nz),
                    sc_overlap[t, j],
                    (rad[i], vel[i, 0], vel[i, 1], vel[i, 2], omg[i, 0], omg[i, 1], omg[i, 2], meff[i],
                     ieff[i]),
                    (wvx, wvy, wvz, wwx, wwy, wwz),
                    (t_estar[mi, mw], t_gstar[mi, mw], t_cn[mi, mw], t_gt[mi, mw], t_mus[mi, mw]),
                    (t_model[mi, mw], t_mur[mi, mw], t_etar[mi, mw]),
                    dt,
                )
                add_row3(s_force, i, fx, fy, fz)
                add_row3(s_torque, i, tx, ty, tz)
                # reaction: minus the sphere's force and its moment about the reference point,
                # (c - ref) x F + torque about its centre, so a rolling-resistance couple reaches
                # the wall too (angular momentum is conserved pairwise)
                ax = pos[i, 0] - mesh_ref[w, 0]
                ay = pos[i, 1] - mesh_ref[w, 1]
                az = pos[i, 2] - mesh_ref[w, 2]
                wall_part[t, P + w, 0] -= fx
                wall_part[t, P + w, 1] -= fy
                wall_part[t, P + w, 2] -= fz
                wall_part[t, P + w, 3] -= ay * fz - az * fy + tx
                wall_part[t, P + w, 4] -= az * fx - ax * fz + ty
                wall_part[t, P + w, 5] -= ax * fy - ay * fx + tz
                cnt += 1
            for j in range(K):
                if j < nnew:
                    mc_valid[i, j] = True
                    mc_mesh[i, j] = sc_mesh[t, j]
                    for c in range(3):
                        mc_normal[i, j, c] = sc_normal[t, j, c]
                        mc_ht[i, j, c] = sc_ht[t, j, c]
                        mc_hr[i, j, c] = sc_hr[t, j, c]
                else:
                    mc_valid[i, j] = False
        count[t] = cnt
