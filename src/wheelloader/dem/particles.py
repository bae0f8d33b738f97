"""Particles of a :class:`~wheelloader.dem.Simulation`: the user-facing views and insertion.

The views (``sim.particles``, ``sim.spheres``) return copies ordered by id of the engine's
internal, spatially sorted arrays. Insertion (:func:`add_spheres`, :func:`add_clumps`,
:func:`fill`) checks its input, rejects initial overlaps beyond the simulation's tolerance
and appends to the arrays; clumps are rigid multi-sphere bodies (Favier et al., *Eng.
Comput.* 16, 1999) with their principal frame from :class:`~wheelloader.dem.ClumpTemplate`.

Units: SI throughout (m, s, kg, rad).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from . import _kernels as K
from ._inputs import points as _points
from ._inputs import vec3 as _vec3
from .clump import ClumpTemplate, quat_conjugate, quat_from_matrix, quat_multiply, quat_to_matrix
from .contact import Material

if TYPE_CHECKING:
    from .simulation import Simulation

__all__ = ["ParticleView", "SphereView", "add_spheres", "add_clumps", "fill"]

def _column(key: str, doc: str) -> property:
    """A read-only view property: ``self._get(key)``, a copy in id order."""

    def get(self: _View) -> np.ndarray:
        return self._get(key)

    return property(get, doc=doc)


class _View:
    def __init__(self, sim: Simulation) -> None:
        self._sim = sim

    def _get(self, key: str) -> np.ndarray:
        raise NotImplementedError


class ParticleView(_View):
    """Rigid bodies (spheres and clumps) in id order; every property returns a copy."""

    def _get(self, key: str) -> np.ndarray:
        sim = self._sim
        order = sim._body_order()
        if not sim._rigid and key in ("pos", "vel", "omg"):
            return sim._s[key][order].copy()  # plain spheres: sphere i is body i
        return sim._b[key][order].copy()

    ids = _column("uid", "Particle ids (int64, ascending).")
    positions = _column("pos", "Centres of mass [m] (n,3).")
    velocities = _column("vel", "Centre-of-mass velocities [m/s] (n,3).")
    angular_velocities = _column("omg", "World-frame angular velocities [rad/s] (n,3).")
    masses = _column("mass", "Masses [kg] (n,).")
    principal_inertia = _column(
        "inertia", "Principal moments of inertia about the centre of mass [kg m^2] (n,3)."
    )
    scales = _column("scale", "Size scale factor of each clump relative to its template (n,) [1].")

    @property
    def orientations(self) -> np.ndarray:
        """Orientation quaternions (w, x, y, z) of the template frame (n,4); identity for plain
        spheres (their orientation is not integrated)."""
        sim = self._sim
        order = sim._body_order()
        if not sim._rigid:
            q = np.zeros((order.size, 4))
            q[:, 0] = 1.0
            return q
        q = sim._b["q"][order]
        qref = sim._b["qref"][order]
        return quat_multiply(q, quat_conjugate(qref))

    @property
    def angular_momenta(self) -> np.ndarray:
        """World-frame angular momenta about the centres of mass [kg m^2/s] (n,3)."""
        sim = self._sim
        order = sim._body_order()
        if sim._rigid:
            return sim._b["L"][order].copy()
        return sim._s["omg"][order] * sim._b["inertia"][order]

    def __len__(self) -> int:
        return int(self._sim._b["uid"].shape[0])


class SphereView(_View):
    """Constituent spheres, ordered by particle id then sphere; every property returns a copy."""

    def _get(self, key: str) -> np.ndarray:
        sim = self._sim
        return sim._s[key][sim._sphere_order()].copy()

    positions = _column("pos", "Sphere centres [m] (n,3).")
    radii = _column("rad", "Radii [m] (n,).")
    velocities = _column("vel", "Sphere-centre velocities [m/s] (n,3).")
    angular_velocities = _column("omg", "Angular velocities [rad/s] (n,3) (the body's, for clump spheres).")
    forces = _column(
        "force", "Net contact force on each sphere in the last step (gravity excluded) [N] (n,3)."
    )

    @property
    def body(self) -> np.ndarray:
        """Id of the particle each sphere belongs to (n,) int64."""
        sim = self._sim
        order = sim._sphere_order()
        return sim._b["uid"][sim._s["body"][order]].copy()

    @property
    def contact_force_magnitude(self) -> np.ndarray:
        """Magnitude of the net contact force on each sphere in the last step [N] (n,)."""
        return np.linalg.norm(self._get("force"), axis=1)

    def __len__(self) -> int:
        return int(self._sim._s["uid"].shape[0])


def check_overlaps(sim: Simulation, pos: np.ndarray, rad: np.ndarray, body: np.ndarray, name: str) -> None:
    """Reject overlaps beyond the tolerance among the new spheres and with existing ones."""
    from scipy.spatial import cKDTree

    all_pos = np.concatenate([sim._s["pos"], pos])
    all_rad = np.concatenate([sim._s["rad"], rad])
    all_body = np.concatenate([sim._s["body"] + 0, body + 10**15])
    n_old = sim._s["pos"].shape[0]
    if all_pos.shape[0] < 2:
        return
    wrapped, boxsize = sim._periodic_coordinates(all_pos, float(all_rad.max()))
    tree = cKDTree(wrapped, boxsize=boxsize)
    pairs = tree.query_pairs(2.0 * float(all_rad.max()), output_type="ndarray")
    if pairs.size == 0:
        return
    pairs = pairs[(pairs[:, 0] >= n_old) | (pairs[:, 1] >= n_old)]
    pairs = pairs[all_body[pairs[:, 0]] != all_body[pairs[:, 1]]]
    if pairs.size == 0:
        return
    d = wrapped[pairs[:, 0]] - wrapped[pairs[:, 1]]
    if boxsize is not None:
        d -= boxsize * np.round(d / boxsize)
    dist = np.linalg.norm(d, axis=1)
    rmin = np.minimum(all_rad[pairs[:, 0]], all_rad[pairs[:, 1]])
    overlap = all_rad[pairs[:, 0]] + all_rad[pairs[:, 1]] - dist
    bad = np.flatnonzero(overlap > sim.overlap_tolerance * rmin)
    if bad.size:
        p = pairs[bad[0]]
        k = int(max(p) - n_old)
        raise InputError(
            field=f"{name}[{k}]",
            value=all_pos[max(p)].tolist(),
            allowed=f"initial overlaps must not exceed {sim.overlap_tolerance:g} x the smaller "
            f"radius (overlap here {overlap[bad[0]]:.3g} m)",
        )

def append(sim: Simulation, sph: dict[str, np.ndarray], bod: dict[str, np.ndarray]) -> np.ndarray:
    """Append new spheres and bodies to ``sim``'s arrays (and grow the per-sphere wall state);
    returns the new particle ids."""
    from .simulation import _RIGID_BODY_KEYS, _RIGID_SPHERE_KEYS

    nb_old = sim._b["uid"].shape[0]
    sph["body"] = sph["body"] + nb_old
    for k in sim._s:
        if k in _RIGID_SPHERE_KEYS and not sim._rigid:
            continue  # plain-sphere runs do not store rigid-body state (memory)
        sim._s[k] = np.ascontiguousarray(np.concatenate([sim._s[k], sph[k]]))
    for k in sim._b:
        if k in _RIGID_BODY_KEYS and not sim._rigid:
            continue
        sim._b[k] = np.ascontiguousarray(np.concatenate([sim._b[k], bod[k]]))
    n = sim._s["uid"].shape[0]
    for name in ("_p_ht", "_p_hr"):
        old = getattr(sim, name)
        if old.shape[0] > 0:
            new = np.zeros((old.shape[0], n, 3))
            new[:, : old.shape[1]] = old
            setattr(sim, name, new)
    if sim.meshes:
        extra = sim._empty_mesh_slots(n - sim._mc["mesh"].shape[0])
        sim._mc = {k: np.ascontiguousarray(np.concatenate([sim._mc[k], extra[k]])) for k in sim._mc}
    sim._flags[K.F_MESH_REBUILD] = 1
    sim._grow_uid_map()
    sim._flags[K.F_FORCE_REBUILD] = 1
    sim._invalidate_order()
    if sim._dt_user is None:
        if sim._dt is not None:  # keep the clock: the automatic step may change from here on
            sim._t_ref, sim._step_ref = sim.time, sim.step_count
        sim._dt = None
    return bod["uid"].copy()

def kinematics(n: int, velocities: Any, angular_velocities: Any) -> tuple[np.ndarray, np.ndarray]:
    vel = np.zeros((n, 3)) if velocities is None else _points("velocities", velocities, n)
    omg = (
        np.zeros((n, 3))
        if angular_velocities is None
        else _points("angular_velocities", angular_velocities, n)
    )
    return vel, omg

def _positive_per_particle(name: str, value: Any, n: int, unit: str) -> np.ndarray:
    """A scalar or (n,) array as (n,) float64, every entry finite and > 0 (in ``unit``)."""
    try:
        a = np.broadcast_to(np.asarray(value, dtype=np.float64), (n,)).copy()
    except ValueError:
        raise InputError(
            field=name, value=np.shape(value), allowed=f"must be a scalar or shape ({n},)"
        ) from None
    bad = np.flatnonzero(~(a > 0.0) | ~np.isfinite(a))
    if bad.size:
        raise InputError(
            field=f"{name}[{bad[0]}]", value=float(a[bad[0]]), allowed=f"must be finite and > 0{unit}"
        )
    return a


def _unit_quaternions(orientations: Any, n: int) -> np.ndarray:
    """(n, 4) w-x-y-z quaternions normalised to unit length; identity for ``None``."""
    if orientations is None:
        qu = np.zeros((n, 4))
        qu[:, 0] = 1.0
        return qu
    try:
        qu = np.array(orientations, dtype=np.float64).reshape(n, 4)
    except ValueError:
        raise InputError(
            field="orientations", value=np.shape(orientations), allowed=f"must have shape ({n}, 4)"
        ) from None
    norm = np.linalg.norm(qu, axis=1)
    bad = np.flatnonzero(~(norm > 0.0) | ~np.isfinite(norm))
    if bad.size:
        raise InputError(
            field=f"orientations[{bad[0]}]",
            value=qu[bad[0]].tolist(),
            allowed="must be a finite non-zero quaternion (w, x, y, z)",
        )
    return qu / norm[:, None]


def add_spheres(
    sim: Simulation,
    positions: Any,
    radii: Any,
    material: Material,
    velocities: Any = None,
    angular_velocities: Any = None,
) -> np.ndarray:
    """Add plain spheres: ``positions`` (n,3) [m], ``radii`` (n,) or scalar [m], optional
    ``velocities`` (n,3) [m/s] and ``angular_velocities`` (n,3) [rad/s].

    Returns the new particle ids (n,) int64.
    """
    pos = _points("positions", positions)
    n = pos.shape[0]
    rad = _positive_per_particle("radii", radii, n, " m")
    vel, omg = kinematics(n, velocities, angular_velocities)
    k = sim._material_index(material)
    check_overlaps(sim, pos, rad, np.arange(n), "positions")
    mass = material.density * 4.0 / 3.0 * math.pi * rad**3
    inertia = 0.4 * mass * rad**2
    sph = sim._empty_spheres(n)
    sph.update(
        pos=pos.copy(),
        vel=vel,
        omg=omg,
        ref=pos.copy(),
        rad=rad,
        meff=mass,
        ieff=inertia,
        invm=1.0 / mass,
        invI=1.0 / inertia,
        mat=np.full(n, k, dtype=np.int64),
        uid=np.arange(sim._next_sphere, sim._next_sphere + n, dtype=np.int64),
        body=np.arange(n, dtype=np.int64),
    )
    bod = sim._empty_bodies(n)
    bod.update(
        pos=pos.copy(),
        vel=vel.copy(),
        omg=omg.copy(),
        L=omg * inertia[:, None],
        invI=np.repeat(1.0 / inertia[:, None], 3, axis=1),
        inertia=np.repeat(inertia[:, None], 3, axis=1),
        invm=1.0 / mass,
        mass=mass,
        scale=rad.copy(),
        uid=np.arange(sim._next_body, sim._next_body + n, dtype=np.int64),
        nsph=np.ones(n, dtype=np.int64),
        template=np.full(n, -1, dtype=np.int64),
    )
    bod["q"][:, 0] = 1.0
    bod["qref"][:, 0] = 1.0
    sim._next_sphere += n
    sim._next_body += n
    return append(sim, sph, bod)

def add_clumps(
    sim: Simulation,
    template: ClumpTemplate,
    positions: Any,
    material: Material,
    orientations: Any = None,
    scale: Any = 1.0,
    velocities: Any = None,
    angular_velocities: Any = None,
) -> np.ndarray:
    """Add multi-sphere clumps of ``template`` with centres of mass at ``positions`` (n,3) [m].

    ``orientations`` (n,4) w-x-y-z quaternions of the template frame (default identity),
    ``scale`` scalar or (n,) size factor, ``velocities`` (n,3) [m/s], ``angular_velocities``
    world frame [rad/s].
    Returns the new particle ids.
    """
    if not isinstance(template, ClumpTemplate):
        raise InputError(field="template", value=template, allowed="must be a dem.ClumpTemplate")
    pos = _points("positions", positions)
    n = pos.shape[0]
    sc = _positive_per_particle("scale", scale, n, "")
    qu = _unit_quaternions(orientations, n)
    vel, omg = kinematics(n, velocities, angular_velocities)
    k = sim._material_index(material)
    if template not in sim.templates:
        sim.templates.append(template)
    tid = sim.templates.index(template)
    become_rigid(sim)
    props = template.properties
    qref = quat_from_matrix(props.axes)
    q = quat_multiply(qu, qref[None, :])
    rot = quat_to_matrix(q)
    ks = template.radii.size
    off_unit = template.body_offsets(1.0)
    mass = material.density * props.volume * sc**3
    inertia = material.density * props.principal_moments[None, :] * sc[:, None] ** 5
    off = (off_unit[None, :, :] * sc[:, None, None]).reshape(n * ks, 3)
    spos = (pos[:, None, :] + np.einsum("nij,nkj->nki", rot, off.reshape(n, ks, 3))).reshape(n * ks, 3)
    rad = (template.radii[None, :] * sc[:, None]).ravel()
    check_overlaps(sim, spos, rad, np.repeat(np.arange(n), ks), "positions")
    # world angular momentum L = R I R^T w
    L = np.einsum("nij,nj->ni", rot, inertia * np.einsum("nji,nj->ni", rot, omg))
    sph = sim._empty_spheres(n * ks)
    body = np.repeat(np.arange(n, dtype=np.int64), ks)
    sph.update(
        pos=spos,
        ref=spos.copy(),
        off=off,
        rad=rad,
        meff=mass[body],
        ieff=inertia.min(axis=1)[body],
        invm=1.0 / mass[body],
        invI=1.0 / inertia.min(axis=1)[body],
        mat=np.full(n * ks, k, dtype=np.int64),
        uid=np.arange(sim._next_sphere, sim._next_sphere + n * ks, dtype=np.int64),
        body=body,
    )
    sph["omg"] = omg[body]
    sph["vel"] = vel[body] + np.cross(omg[body], spos - pos[body])
    bod = sim._empty_bodies(n)
    bod.update(
        pos=pos.copy(),
        vel=vel,
        L=L,
        omg=omg.copy(),
        invI=1.0 / inertia,
        inertia=inertia,
        invm=1.0 / mass,
        mass=mass,
        scale=sc,
        q=q,
        qref=np.repeat(qref[None, :], n, axis=0),
        uid=np.arange(sim._next_body, sim._next_body + n, dtype=np.int64),
        nsph=np.full(n, ks, dtype=np.int64),
        template=np.full(n, tid, dtype=np.int64),
    )
    sim._next_sphere += n * ks
    sim._next_body += n
    return append(sim, sph, bod)

def fill(
    sim: Simulation,
    region: Any,
    count: int | None = None,
    volume: float | None = None,
    radius: Any = None,
    template: ClumpTemplate | None = None,
    material: Material | None = None,
    size_distribution: Any = None,
    seed: int | None = None,
    velocity: Any = (0.0, 0.0, 0.0),
    max_attempts_per_particle: int = 1000,
) -> np.ndarray:
    """Fill ``region`` with a random loose packing of spheres or clumps, without overlaps.

    Give ``count`` (number of particles) or ``volume`` (target solid volume [m^3]).
    Spheres: ``radius`` [m] as a number or a size distribution (``dem.Uniform`` ...).
    Clumps: ``template`` with ``size_distribution`` of scale factors (default 1) and
    uniformly random orientations; ``velocity`` (3,) [m/s] of every new particle.
    Reproducible by ``seed`` (default: the simulation's generator). Particles do not overlap
    existing ones. If the region is full, fewer are placed and a warning says how many.
    Returns the new particle ids.
    """
    import warnings

    from .distributions import Constant, SizeDistribution
    from .insertion import Region, count_for_volume, random_loose_packing, random_quaternions

    if not isinstance(region, Region):
        raise InputError(
            field="region", value=region, allowed="must be a dem BoxRegion, CylinderRegion or MeshRegion"
        )
    if material is None:
        raise InputError(field="material", value=None, allowed="fill needs a dem.Material")
    if (count is None) == (volume is None):
        raise InputError(
            field="count", value=(count, volume), allowed="give exactly one of count or volume"
        )
    rng = sim._rng if seed is None else np.random.default_rng(seed)
    dist = size_distribution
    if template is None:
        if dist is None:
            dist = radius
        if dist is None:
            raise InputError(
                field="radius", value=None, allowed="give radius (a number or a distribution) [m]"
            )
        unit_volume = 4.0 / 3.0 * math.pi
    else:
        if dist is None:
            dist = Constant(1.0)
        unit_volume = template.volume
    if not isinstance(dist, SizeDistribution):
        dist = Constant(float(dist))
    from ..resources import check_particle_memory

    per = len(template.radii) if template is not None and hasattr(template, "radii") else 1
    if count is not None:
        if int(count) < 1:
            raise InputError(field="count", value=count, allowed="must be >= 1")
        check_particle_memory(int(count), spheres_per_particle=per)
        sizes = dist.sample(int(count), rng)
    else:
        if not (float(volume) > 0.0):
            raise InputError(field="volume", value=volume, allowed="must be > 0 m^3")
        _, sizes = count_for_volume(dist, unit_volume, float(volume), rng, return_sizes=True)
        check_particle_memory(int(sizes.size), field="volume (particles for it)", spheres_per_particle=per)
    bounding = sizes * (template.bounding_radius if template is not None else 1.0)
    pos, idx = random_loose_packing(
        region,
        bounding,
        rng,
        max_attempts_per_particle=max_attempts_per_particle,
        existing_positions=sim._s["pos"],
        existing_radii=sim._s["rad"],
    )
    if idx.size < sizes.size:
        warnings.warn(
            f"fill: the region is full, placed {idx.size} of {sizes.size} particles",
            UserWarning,
            stacklevel=2,
        )
    if idx.size == 0:
        return np.zeros(0, dtype=np.int64)
    vel = np.broadcast_to(_vec3("velocity", velocity), (idx.size, 3))
    if template is None:
        return add_spheres(sim, pos, sizes[idx], material, velocities=vel)
    q = random_quaternions(idx.size, rng)
    return add_clumps(sim, template, pos, material, orientations=q, scale=sizes[idx], velocities=vel)

def become_rigid(sim: Simulation) -> None:
    """Switch to rigid-body integration (first clump): bodies take over the sphere state."""
    if sim._rigid:
        return
    b, s = sim._b, sim._s
    n = s["uid"].shape[0]
    b["pos"] = s["pos"].copy()
    b["vel"] = s["vel"].copy()
    b["omg"] = s["omg"].copy()
    b["L"] = s["omg"] * b["inertia"]
    b["force"] = s["force"].copy()
    b["torque"] = s["torque"].copy()
    b["invI"] = 1.0 / b["inertia"]
    b["q"] = np.zeros((n, 4))
    b["q"][:, 0] = 1.0
    b["qref"] = b["q"].copy()
    s["off"] = np.zeros((n, 3))
    sim._rigid = True
