"""Python side of the compiled time loop: the containers of one call and the mesh poses it runs on.

:func:`run_window` builds the :mod:`.state` containers around a simulation's arrays, calls
:func:`~wheelloader.dem._loop_kernels.run_chunk` once and takes its results back (lists, sensors,
step count); :func:`mesh_containers` gives the mesh part.

A moving mesh's pose, velocity and sensor reference point are tabulated for a bounded
window of steps (:data:`MESH_WINDOW_STEPS`); one call of the compiled loop never runs past
its window, and an early return (a particle left the box, a spatial sort) resumes inside
the same window without evaluating the motions again. The cost of moving meshes is thus
linear in the steps run and their memory bounded, whatever the run's length.

Units: SI (m, s, rad).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numba
import numpy as np

from . import _kernels as K
from ._loop_kernels import run_chunk
from .clump import quat_to_matrix
from .mesh import MAX_MESH_CONTACTS
from .state import (
    Bodies,
    Meshes,
    MeshScratch,
    MeshSlots,
    NeighbourList,
    PairTables,
    Planes,
    RunControl,
    Sensors,
    Spheres,
    Work,
)

if TYPE_CHECKING:
    from .simulation import Simulation

__all__ = [
    "MESH_WINDOW_STEPS",
    "PoseWindow",
    "mesh_containers",
    "neighbour_list",
    "run_window",
    "tabulate_poses",
]

#: Steps of mesh poses tabulated at once (2 x 500 x 16 doubles per mesh: 64 kB).
MESH_WINDOW_STEPS = 500


@dataclass
class PoseWindow:
    """Mesh poses for the steps ``first + 1 .. first + len`` (row k: the step that ends at
    step count ``first + k + 1``), valid while ``key`` (time step, time origin, meshes and
    motions) is unchanged.

    ``pose`` (S, M, 7) position [m] and w-x-y-z quaternion; ``vel`` (S, M, 6) linear [m/s]
    and angular [rad/s] velocity; ``ref`` (S, M, 3) sensor torque reference point [m].
    """

    key: tuple[Any, ...]
    first: int
    pose: np.ndarray
    vel: np.ndarray
    ref: np.ndarray

    @property
    def end(self) -> int:
        """Step count after the last tabulated step."""
        return self.first + self.pose.shape[0]

    def holds(self, key: tuple[Any, ...], step: int, nsteps: int = 1) -> bool:
        """True when the window covers ``nsteps`` steps from step count ``step`` under ``key``."""
        return self.key == key and self.first <= step and step + nsteps <= self.end


def tabulate_poses(meshes: list[Any], key: tuple[Any, ...], first: int, times: np.ndarray) -> PoseWindow:
    """Evaluate every mesh's motion at ``times`` (S,) [s], one vectorised call per mesh.

    A mesh without a motion sits at the identity pose with zero velocity.
    """
    S, M = times.shape[0], len(meshes)
    pose = np.zeros((S, M, 7))
    vel = np.zeros((S, M, 6))
    ref = np.zeros((S, M, 3))
    for k, mesh in enumerate(meshes):
        if mesh.motion is None:
            pose[:, k, 3] = 1.0
            ref[:, k] = mesh.reference_point
            continue
        x, q = mesh.motion.poses(times)
        v, w = mesh.motion.velocities(times)
        pose[:, k, :3], pose[:, k, 3:] = x, q
        vel[:, k, :3], vel[:, k, 3:] = v, w
        ref[:, k] = x + np.einsum("kij,j->ki", quat_to_matrix(q), mesh.reference_point)
    return PoseWindow(key, first, pose, vel, ref)


# ============================================================================ one compiled call
def mesh_containers(sim: Simulation, nsteps: int, dt: float, T: int) -> tuple[Meshes, MeshSlots, MeshScratch]:
    """Mesh geometry, per-step poses/velocities for the next ``nsteps`` steps of ``dt`` [s], contact
    slots and the scratch arrays of ``T`` work chunks."""
    KS = MAX_MESH_CONTACTS
    M = len(sim.meshes)
    if sim._mesh_geom is None or sim._mesh_geom["tri_mesh"].shape[0] != sum(
        m.n_triangles for m in sim.meshes
    ):
        if M:
            tris = np.ascontiguousarray(np.concatenate([m.vertices[m.faces] for m in sim.meshes]))
            tri_mesh = np.concatenate(
                [np.full(m.n_triangles, k, dtype=np.int64) for k, m in enumerate(sim.meshes)]
            )
        else:
            tris, tri_mesh = np.zeros((0, 3, 3)), np.zeros(0, dtype=np.int64)
        sim._mesh_geom = {
            "tris_body": tris,
            "tri_mesh": tri_mesh,
            "tris_world": np.zeros_like(tris),
            "tris_cand": np.zeros_like(tris),
        }
        sim._flags[K.F_MESH_POSED] = 0
        sim._flags[K.F_MESH_REBUILD] = 1
    g = sim._mesh_geom
    if M:
        win = sim._mesh_poses(nsteps, dt)
        rows = slice(sim.step_count - win.first, sim.step_count - win.first + nsteps)
        pose, vel, ref = win.pose[rows], win.vel[rows], win.ref[rows]
    else:
        pose, vel, ref = np.zeros((0, 0, 7)), np.zeros((0, 0, 6)), np.zeros((0, 0, 3))
    moving = np.array([m.motion is not None for m in sim.meshes], dtype=np.bool_)
    n = sim._s["uid"].shape[0]
    mc = sim._mc if M else sim._empty_mesh_slots(0)
    if sim._cand_off.shape[0] != n + 1:
        sim._cand_off = np.zeros(n + 1, dtype=np.int64)
        sim._flags[K.F_MESH_REBUILD] = 1
    TT = T if M else 0
    meshes = Meshes(
        tris_body=g["tris_body"], tri_mesh=g["tri_mesh"], tris_world=g["tris_world"],
        tris_cand=g["tris_cand"], pose=pose, vel=vel, ref=ref, moving=moving,
        mat=np.array([sim._material_index(m.material) for m in sim.meshes], dtype=np.int64),
        any_moving=bool(moving.any()), cand_off=sim._cand_off, cand_tri=sim._cand_tri,
    )
    slots = MeshSlots(mesh=mc["mesh"], normal=mc["normal"], valid=mc["valid"], ht=mc["ht"], hr=mc["hr"])
    scratch = MeshScratch(
        point=np.zeros((TT, KS, 3)), normal=np.zeros((TT, KS, 3)), overlap=np.zeros((TT, KS)),
        mesh=np.zeros((TT, KS), dtype=np.int64), tri=np.zeros((TT, KS), dtype=np.int64),
        map=np.zeros((TT, KS), dtype=np.int64), ht=np.zeros((TT, KS, 3)), hr=np.zeros((TT, KS, 3)),
        count=np.zeros(max(TT, 1), dtype=np.int64),
    )
    return meshes, slots, scratch


def run_window(sim: Simulation, nsteps: int, dt: float) -> tuple[int, int]:
    """One call of the compiled loop over at most ``nsteps`` steps of ``dt`` [s]: (steps done, status)."""
    sim._ensure_buffers()
    tab = sim._get_tables()
    s, b, a, sp = sim._s, sim._b, sim._list, sim._spare
    T = sim._effective_threads()
    n_samples_max = nsteps // sim.sensor_every + 2
    W = len(sim.walls)
    samples = np.zeros((n_samples_max, W, 6))
    sample_step = np.zeros(n_samples_max, dtype=np.int64)
    err_out = np.zeros(3, dtype=np.int64)
    P = len(sim.planes)
    if P:
        p_point = np.ascontiguousarray([p.point for p in sim.planes])
        p_normal = np.ascontiguousarray([p.normal for p in sim.planes])
        p_ref = np.ascontiguousarray([p.reference_point for p in sim.planes])
    else:
        p_point = p_normal = p_ref = np.zeros((0, 3))
    p_mat = np.array([sim._material_index(p.material) for p in sim.planes], dtype=np.int64)
    p_hr = sim._p_hr if sim._use_hr else sim._p_ht
    wall_part = np.zeros((T, W, 6))
    b_start = sim._body_start()
    meshes, slots, scratch = sim._mesh_kernel_args(nsteps, dt, T)
    ctl = RunControl(
        nsteps=nsteps, step0=sim.step_count, dt=dt, gravity=sim.gravity, lo=sim.domain.lo,
        hi=sim.domain.hi, periodic=np.array(sim.domain.periodic), skin=sim._skin(), threads=T,
        rigid=sim._rigid, use_hr=sim._use_hr, flags=sim._flags, err_out=err_out,
    )
    spheres = Spheres(
        pos=s["pos"], vel=s["vel"], omg=s["omg"], force=s["force"], torque=s["torque"], ref=s["ref"],
        rad=s["rad"], mat=s["mat"], uid=s["uid"], body=s["body"], meff=s["meff"], ieff=s["ieff"],
        invm=s["invm"], invI=s["invI"], off=s["off"],
    )
    bodies = Bodies(
        pos=b["pos"], vel=b["vel"], L=b["L"], q=b["q"], omg=b["omg"], force=b["force"],
        torque=b["torque"], invm=b["invm"], invI=b["invI"], start=b_start,
    )
    tables = PairTables(
        e_star=tab["e_star"], g_star=tab["g_star"], beta=tab["beta"], mu_s=tab["mu_s"],
        mu_r=tab["mu_r"], eta_r=tab["eta_r"], model=tab["model"],
    )
    planes = Planes(
        point=p_point, normal=p_normal, mat=p_mat, ref=p_ref, ht=sim._p_ht, hr=p_hr, flag=sim._p_flag
    )
    work = Work(row_of_uid=sim._row_of_uid, bounds=sim._bounds, fbuf=sim._fbuf, tbuf=sim._tbuf)
    sensors = Sensors(
        wall_part=wall_part, wall_last=sim._wall_last, wall_acc=sim._wall_acc, every=sim.sensor_every,
        samples=samples, sample_step=sample_step,
    )
    prev_threads = numba.get_num_threads()
    # T is the number of work chunks (it fixes the summation order, hence the results);
    # the OS threads running them are capped at what numba has (e.g. under taskset)
    numba.set_num_threads(min(T, numba.config.NUMBA_NUM_THREADS))
    try:
        out = run_chunk(
            ctl, spheres, bodies, tables, planes, sim._neighbour_list(a), sim._neighbour_list(sp), work,
            sensors, meshes, slots, scratch,
        )
    finally:
        numba.set_num_threads(prev_threads)
    status, done, ns = out.status, out.steps_done, out.n_samples
    new_a, new_b = out.current._asdict(), out.spare._asdict()
    if not sim._use_hr:
        new_a["hr"] = np.zeros((0, 3))
        new_b["hr"] = np.zeros((0, 3))
    sim._list, sim._spare = new_a, new_b
    sim._cand_off, sim._cand_tri = out.cand_off, out.cand_tri
    sim._mesh_contacts = int(scratch.count.sum()) if sim.meshes else 0
    sim.step_count += done
    # wall sensors
    for w, wall in enumerate(sim.walls):
        wall.force = sim._wall_last[w, :3].copy()
        wall.torque = sim._wall_last[w, 3:].copy()
        if ns:
            times = sim._t_ref + (sample_step[:ns] - sim._step_ref) * dt
            wall.history.record(times, samples[:ns, w, :3], samples[:ns, w, 3:])
    if status == K.STATUS_ERROR:
        sim._raise_error(err_out)
    if status == K.STATUS_HOUSEKEEPING:
        sim._housekeeping()
    return done, status


def neighbour_list(sim: Simulation, d: dict[str, np.ndarray]) -> NeighbourList:
    """The kernel container of a list dict (``hr`` is ``ht`` when no pair uses epsd)."""
    return NeighbourList(
        off=d["off"], j=d["j"], uid=d["uid"], ht=d["ht"], hr=d["hr"] if sim._use_hr else d["ht"],
        row=d["row"],
    )
