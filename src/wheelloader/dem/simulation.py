"""The :class:`Simulation`: particles, walls, interaction table and the compiled time loop.

State lives in contiguous numpy arrays in an internal, spatially sorted order; the
user-facing views (``sim.particles``, ``sim.spheres``) return copies ordered by id.
``step(n)`` and ``run(duration)`` call one compiled function that advances many
steps at once (:func:`wheelloader.dem._kernels.run_chunk`).

Units: SI throughout (m, s, kg, N, Pa, rad).
"""

from __future__ import annotations

import json
import math
import time as _wallclock
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numba
import numpy as np

from ..errors import InputError, SimulationError
from . import _kernels as K
from .clump import ClumpTemplate, quat_conjugate, quat_from_matrix, quat_multiply, quat_to_matrix
from .contact import (
    ROLL_EPSD,
    Interaction,
    Material,
    effective_mass,
    effective_radius,
    hertz_contact_time,
    interaction_table,
    rayleigh_time,
)
from .integrator import MESH_WINDOW_STEPS, PoseWindow, tabulate_poses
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

__all__ = ["Box", "Plane", "ForceHistory", "Simulation"]

CHECKPOINT_FORMAT = "wheelloader-dem-1"


def _vec3(name: str, value: Any) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=np.float64).reshape(3)
    except (TypeError, ValueError):
        raise InputError(field=name, value=value, allowed="must be 3 numbers") from None
    if not np.all(np.isfinite(v)):
        raise InputError(field=name, value=v.tolist(), allowed="must be finite")
    return v


def _points(name: str, value: Any, n: int | None = None) -> np.ndarray:
    try:
        a = np.array(value, dtype=np.float64, ndmin=2)
    except (TypeError, ValueError):
        raise InputError(field=name, value=value, allowed="must be an (n, 3) array of numbers") from None
    if a.ndim != 2 or a.shape[1] != 3 or (n is not None and a.shape[0] != n):
        raise InputError(
            field=name, value=a.shape, allowed=f"must have shape ({n if n is not None else 'n'}, 3)"
        )
    bad = np.flatnonzero(~np.all(np.isfinite(a), axis=1))
    if bad.size:
        raise InputError(field=f"{name}[{bad[0]}]", value=a[bad[0]].tolist(), allowed="must be finite")
    return np.ascontiguousarray(a)


@dataclass(frozen=True)
class Box:
    """Axis-aligned simulation domain ``lo`` .. ``hi`` [m]; ``periodic`` per axis.

    Particles whose centre leaves the box along a non-periodic axis are removed and
    counted (``Simulation.removed_count``); the box is not a wall (add planes for that).
    """

    lo: Any = (0.0, 0.0, 0.0)
    hi: Any = (1.0, 1.0, 1.0)
    periodic: Any = (False, False, False)

    def __post_init__(self) -> None:
        lo, hi = _vec3("lo", self.lo), _vec3("hi", self.hi)
        if np.any(hi <= lo):
            raise InputError(
                field="hi", value=hi.tolist(), allowed=f"must exceed lo = {lo.tolist()} on every axis"
            )
        per = tuple(bool(p) for p in np.broadcast_to(np.asarray(self.periodic, dtype=bool), (3,)))
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        object.__setattr__(self, "periodic", per)

    @property
    def lengths(self) -> np.ndarray:
        """Edge lengths [m] (3,)."""
        return self.hi - self.lo


class ForceHistory:
    """Sampled wall load: ``time`` (k,) [s], ``force`` (k,3) [N], ``torque`` (k,3) [N m].

    Each sample is the average over the sampling interval (``Simulation(sensor_every=...)``
    steps) of the force and torque the particles exert on the wall.
    """

    def __init__(self) -> None:
        self._t: list[np.ndarray] = []
        self._f: list[np.ndarray] = []
        self._m: list[np.ndarray] = []

    def record(self, t: Any, force: Any, torque: Any) -> None:
        """Append samples (scalars or arrays of times with (k,3) force/torque)."""
        self._t.append(np.atleast_1d(np.asarray(t, dtype=np.float64)))
        self._f.append(np.asarray(force, dtype=np.float64).reshape(-1, 3))
        self._m.append(np.asarray(torque, dtype=np.float64).reshape(-1, 3))

    @property
    def time(self) -> np.ndarray:
        return np.concatenate(self._t) if self._t else np.zeros(0)

    @property
    def force(self) -> np.ndarray:
        return np.concatenate(self._f) if self._f else np.zeros((0, 3))

    @property
    def torque(self) -> np.ndarray:
        return np.concatenate(self._m) if self._m else np.zeros((0, 3))

    def __len__(self) -> int:
        return int(sum(len(t) for t in self._t))


class Plane:
    """An infinite plane wall through ``point`` [m] with unit ``normal`` pointing into the domain.

    ``force`` (3,) [N] and ``torque`` (3,) [N m] (about ``reference_point``) are the load
    the particles exerted on the plane during the last step; ``history`` is sampled.
    """

    def __init__(
        self, point: Any, normal: Any, material: Material, name: str, reference_point: Any = None
    ) -> None:
        self.point = _vec3("point", point)
        nrm = _vec3("normal", normal)
        length = float(np.linalg.norm(nrm))
        if length == 0.0:
            raise InputError(field="normal", value=nrm.tolist(), allowed="must be a non-zero vector")
        self.normal = nrm / length
        self.material = material
        self.name = name
        self.reference_point = (
            self.point.copy() if reference_point is None else _vec3("reference_point", reference_point)
        )
        self.force = np.zeros(3)
        self.torque = np.zeros(3)
        self.history = ForceHistory()

    def __repr__(self) -> str:
        return f"Plane(name={self.name!r}, point={self.point.tolist()}, normal={self.normal.tolist()})"


class _Particles:
    """Rigid bodies (spheres and clumps) in id order; every property returns a copy."""

    def __init__(self, sim: Simulation) -> None:
        self._sim = sim

    def _get(self, key: str) -> np.ndarray:
        sim = self._sim
        order = sim._body_order()
        if not sim._rigid and key in ("pos", "vel", "omg"):
            return sim._s[key][order].copy()  # plain spheres: sphere i is body i
        return sim._b[key][order].copy()

    @property
    def ids(self) -> np.ndarray:
        """Particle ids (int64, ascending)."""
        return self._get("uid")

    @property
    def positions(self) -> np.ndarray:
        """Centres of mass [m] (n,3)."""
        return self._get("pos")

    @property
    def velocities(self) -> np.ndarray:
        """Centre-of-mass velocities [m/s] (n,3)."""
        return self._get("vel")

    @property
    def angular_velocities(self) -> np.ndarray:
        """World-frame angular velocities [rad/s] (n,3)."""
        return self._get("omg")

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
    def masses(self) -> np.ndarray:
        """Masses [kg] (n,)."""
        return self._get("mass")

    @property
    def principal_inertia(self) -> np.ndarray:
        """Principal moments of inertia about the centre of mass [kg m^2] (n,3)."""
        return self._get("inertia")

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


class _Spheres:
    """Constituent spheres, ordered by particle id then sphere; every property returns a copy."""

    def __init__(self, sim: Simulation) -> None:
        self._sim = sim

    def _get(self, key: str) -> np.ndarray:
        sim = self._sim
        return sim._s[key][sim._sphere_order()].copy()

    @property
    def positions(self) -> np.ndarray:
        """Sphere centres [m] (n,3)."""
        return self._get("pos")

    @property
    def radii(self) -> np.ndarray:
        """Radii [m] (n,)."""
        return self._get("rad")

    @property
    def velocities(self) -> np.ndarray:
        """Sphere-centre velocities [m/s] (n,3)."""
        return self._get("vel")

    @property
    def angular_velocities(self) -> np.ndarray:
        """Angular velocities [rad/s] (n,3) (the body's, for clump spheres)."""
        return self._get("omg")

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

    @property
    def forces(self) -> np.ndarray:
        """Net contact force on each sphere in the last step (gravity excluded) [N] (n,3)."""
        return self._get("force")

    def __len__(self) -> int:
        return int(self._sim._s["uid"].shape[0])


_SPHERE_KEYS_F3 = ("pos", "vel", "omg", "force", "torque", "ref", "off")
_SPHERE_KEYS_F1 = ("rad", "meff", "ieff", "invm", "invI")
_SPHERE_KEYS_I = ("mat", "uid", "body")
_BODY_KEYS_F3 = ("pos", "vel", "L", "omg", "force", "torque", "invI", "inertia")
_BODY_KEYS_F1 = ("invm", "mass", "scale")
_BODY_KEYS_I = ("uid", "nsph", "template")
_BODY_KEYS_F4 = ("q", "qref")
# stored only once a simulation holds clumps (plain spheres integrate the sphere arrays)
_RIGID_BODY_KEYS = ("pos", "vel", "L", "omg", "force", "torque", "invI", "q", "qref")
_RIGID_SPHERE_KEYS = ("off",)


class Simulation:
    """A DEM simulation: particles (spheres, clumps), walls (planes, meshes), contacts, time loop.

    Parameters
    ----------
    domain : Box
        The simulation box (periodic axes allowed).
    gravity : (3,) [m/s^2]
    dt : float, optional
        Time step [s]; ``None`` picks ``dt_fraction`` x the Rayleigh time of the
        smallest sphere when the run starts. A step above the Rayleigh time (the
        stability limit) is rejected.
    seed : int
        Seed for every random choice (insertion).
    skin : float, optional
        Verlet skin [m]; default 0.2 x the smallest sphere diameter.
    dt_fraction : float
        Fraction of the Rayleigh time used for the automatic step (EDEM: 0.2).
    sensor_every : int
        Wall force/torque samples are averaged over this many steps.
    max_impact_speed : float
        Largest expected impact speed [m/s] for the Hertz-time report.
    threads : int, optional
        Numba threads (default: numba's current setting). Results are bit-for-bit
        reproducible for a given thread count.
    overlap_tolerance : float
        Initial overlaps larger than this fraction of the smaller radius are rejected.
    sort_every : int
        Re-sort particles spatially every this many neighbour-list rebuilds (0: never).
    failure_dir : path or None
        Where a run that stops on an error saves its checkpoint (None: not saved).
    """

    def __init__(
        self,
        domain: Box | None = None,
        gravity: Any = (0.0, 0.0, -9.81),
        dt: float | None = None,
        seed: int = 0,
        *,
        skin: float | None = None,
        dt_fraction: float = 0.2,
        sensor_every: int = 10,
        max_impact_speed: float = 5.0,
        threads: int | None = None,
        overlap_tolerance: float = 0.01,
        sort_every: int = 25,
        failure_dir: str | Path | None = ".",
    ) -> None:
        if domain is None:
            domain = Box()
        if not isinstance(domain, Box):
            raise InputError(field="domain", value=domain, allowed="must be a dem.Box")
        self.domain = domain
        self.gravity = _vec3("gravity", gravity)
        if not (0.0 < float(dt_fraction) <= 1.0):
            raise InputError(field="dt_fraction", value=dt_fraction, allowed="must be in (0, 1]")
        self.dt_fraction = float(dt_fraction)
        if int(sensor_every) < 1:
            raise InputError(field="sensor_every", value=sensor_every, allowed="must be >= 1 step")
        self.sensor_every = int(sensor_every)
        if not (float(max_impact_speed) > 0.0):
            raise InputError(field="max_impact_speed", value=max_impact_speed, allowed="must be > 0 m/s")
        self.max_impact_speed = float(max_impact_speed)
        if skin is not None and not (float(skin) > 0.0):
            raise InputError(field="skin", value=skin, allowed="must be > 0 m")
        self._skin_user = None if skin is None else float(skin)
        if not (0.0 <= float(overlap_tolerance) < 1.0):
            raise InputError(field="overlap_tolerance", value=overlap_tolerance, allowed="must be in [0, 1)")
        self.overlap_tolerance = float(overlap_tolerance)
        self.failure_dir = failure_dir
        self.seed = int(seed)
        self._rng = np.random.default_rng(self.seed)
        self.threads = int(threads) if threads is not None else int(numba.get_num_threads())
        if self.threads < 1:
            raise InputError(field="threads", value=threads, allowed="must be >= 1")
        self._dt_user: float | None = None
        self._dt: float | None = None
        self.step_count = 0
        self._t_ref = 0.0
        self._step_ref = 0
        self.removed_count = 0
        self.materials: list[Material] = []
        self._interactions: dict[tuple[int, int], Interaction] = {}
        self.templates: list[ClumpTemplate] = []
        self.planes: list[Plane] = []
        self.meshes: list[Any] = []
        self._writers: list[Any] = []
        self._rigid = False
        self._next_body = 0
        self._next_sphere = 0
        self._s = self._empty_spheres(0)
        self._b = self._empty_bodies(0)
        self._flags = np.zeros(K.N_FLAGS, dtype=np.int64)
        self._flags[K.F_FORCE_REBUILD] = 1
        self._flags[K.F_SORT_EVERY] = int(sort_every)
        self._list = self._empty_list()
        self._spare = self._empty_list()
        self._bounds = np.zeros(self.threads + 1, dtype=np.int64)
        self._row_of_uid = np.full(0, -1, dtype=np.int64)
        self._p_ht = np.zeros((0, 0, 3))
        self._p_hr = np.zeros((0, 0, 3))
        self._p_flag = np.zeros(0, dtype=np.int64)  # bit p set: sphere touches plane p
        self._wall_acc = np.zeros((0, 6))
        self._wall_last = np.zeros((0, 6))
        self._mc = self._empty_mesh_slots(0)
        self._mesh_geom: dict[str, np.ndarray] | None = None
        self._cand_off = np.zeros(1, dtype=np.int64)
        self._cand_tri = np.zeros(0, dtype=np.int64)
        self._mesh_contacts = 0
        self._pose_window: PoseWindow | None = None
        self._fbuf: np.ndarray | None = None
        self._tbuf: np.ndarray | None = None
        self._use_hr = False
        self._order_cache: np.ndarray | None = None
        self._sphere_order_cache: np.ndarray | None = None
        self._tables: dict[str, np.ndarray] | None = None
        self.particles = _Particles(self)
        self.spheres = _Spheres(self)
        if dt is not None:
            self.dt = dt

    # ------------------------------------------------------------------ storage helpers
    @staticmethod
    def _empty_spheres(n: int) -> dict[str, np.ndarray]:
        d: dict[str, np.ndarray] = {k: np.zeros((n, 3)) for k in _SPHERE_KEYS_F3}
        d.update({k: np.zeros(n) for k in _SPHERE_KEYS_F1})
        d.update({k: np.zeros(n, dtype=np.int64) for k in _SPHERE_KEYS_I})
        return d

    @staticmethod
    def _empty_bodies(n: int) -> dict[str, np.ndarray]:
        d: dict[str, np.ndarray] = {k: np.zeros((n, 3)) for k in _BODY_KEYS_F3}
        d.update({k: np.zeros(n) for k in _BODY_KEYS_F1})
        d.update({k: np.zeros(n, dtype=np.int64) for k in _BODY_KEYS_I})
        d.update({k: np.zeros((n, 4)) for k in _BODY_KEYS_F4})
        return d

    @staticmethod
    def _empty_list() -> dict[str, np.ndarray]:
        return {
            "off": np.zeros(1, dtype=np.int64),
            "j": np.zeros(0, dtype=np.int32),
            "uid": np.zeros(0, dtype=np.int64),
            "ht": np.zeros((0, 3)),
            "hr": np.zeros((0, 3)),
            "row": np.zeros(0, dtype=np.int64),
        }

    def _invalidate_order(self) -> None:
        self._order_cache = None
        self._sphere_order_cache = None

    def _body_order(self) -> np.ndarray:
        if self._order_cache is None:
            self._order_cache = np.argsort(self._b["uid"], kind="stable")
        return self._order_cache

    def _sphere_order(self) -> np.ndarray:
        if self._sphere_order_cache is None:
            self._sphere_order_cache = np.argsort(self._s["uid"], kind="stable")
        return self._sphere_order_cache

    def _body_start(self) -> np.ndarray:
        start = np.zeros(self._b["uid"].shape[0] + 1, dtype=np.int64)
        np.cumsum(self._b["nsph"], out=start[1:])
        return start

    # ------------------------------------------------------------------ materials and interactions
    def _material_index(self, material: Material) -> int:
        if not isinstance(material, Material):
            raise InputError(field="material", value=material, allowed="must be a dem.Material")
        for k, m in enumerate(self.materials):
            if m.name == material.name:
                if m != material:
                    raise InputError(
                        field="material",
                        value=material.name,
                        allowed="a different material with this name is already in use",
                    )
                return k
        self.materials.append(material)
        self._tables = None
        return len(self.materials) - 1

    def set_interaction(self, a: Material, b: Material, interaction: Interaction) -> None:
        """Set the contact coefficients of the material pair (a, b) (order does not matter)."""
        if not isinstance(interaction, Interaction):
            raise InputError(field="interaction", value=interaction, allowed="must be a dem.Interaction")
        i, j = self._material_index(a), self._material_index(b)
        self._interactions[(min(i, j), max(i, j))] = interaction
        self._tables = None

    def interaction(self, a: Material, b: Material) -> Interaction | None:
        """The interaction of a material pair, or None."""
        i, j = self._material_index(a), self._material_index(b)
        return self._interactions.get((min(i, j), max(i, j)))

    def _get_tables(self) -> dict[str, np.ndarray]:
        if self._tables is None:
            self._tables = interaction_table(self.materials, self._interactions)
        return self._tables

    # ------------------------------------------------------------------ time step
    @property
    def time(self) -> float:
        """Simulated time [s]."""
        if self._dt is None:
            return self._t_ref
        return self._t_ref + (self.step_count - self._step_ref) * self._dt

    def rayleigh_time(self) -> float:
        """Rayleigh time of the smallest sphere [s] (the stability limit of the step)."""
        if self._s["rad"].shape[0] == 0:
            raise InputError(
                field="dt", value=None, allowed="add particles before asking for the Rayleigh time"
            )
        best = math.inf
        for k, m in enumerate(self.materials):
            sel = self._s["mat"] == k
            if np.any(sel):
                r = float(self._s["rad"][sel].min())
                best = min(best, rayleigh_time(r, m.density, m.shear_modulus, m.poisson_ratio))
        return best

    def time_step_report(self, impact_speed: float | None = None) -> dict[str, float]:
        """Rayleigh time, recommended and current step, Hertz time at the largest impact speed [s]."""
        v = self.max_impact_speed if impact_speed is None else float(impact_speed)
        tr = self.rayleigh_time()
        sel = int(np.argmin(self._s["rad"]))
        m = self.materials[int(self._s["mat"][sel])]
        r = float(self._s["rad"][sel])
        mass = m.density * 4.0 / 3.0 * math.pi * r**3
        tab = self._get_tables()
        k = int(self._s["mat"][sel])
        th = hertz_contact_time(
            effective_mass(mass, mass), effective_radius(r, r), float(tab["e_star"][k, k]), v
        )
        return {
            "rayleigh_time": tr,
            "recommended_dt": self.dt_fraction * tr,
            "dt": self.dt,
            "hertz_time": th,
            "impact_speed": v,
            "steps_per_hertz_time": th / self.dt,
        }

    @property
    def dt(self) -> float:
        """Time step [s] (automatic unless set)."""
        if self._dt is None:
            self._dt = self.dt_fraction * self.rayleigh_time()
        return self._dt

    @dt.setter
    def dt(self, value: float) -> None:
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise InputError(field="dt", value=value, allowed="must be a number > 0 s") from None
        if not (v > 0.0 and math.isfinite(v)):
            raise InputError(field="dt", value=value, allowed="must be finite and > 0 s")
        if self._s["rad"].shape[0] > 0:
            limit = self.rayleigh_time()
            if v > limit:
                raise InputError(
                    field="dt",
                    value=v,
                    allowed=f"must not exceed the stability limit (Rayleigh time) {limit:.4g} s; "
                    f"recommended {self.dt_fraction * limit:.4g} s",
                )
        self._t_ref = self.time
        self._step_ref = self.step_count
        self._dt_user = v
        self._dt = v

    # ------------------------------------------------------------------ adding particles
    def _check_overlaps(self, pos: np.ndarray, rad: np.ndarray, body: np.ndarray, name: str) -> None:
        """Reject overlaps beyond the tolerance among the new spheres and with existing ones."""
        from scipy.spatial import cKDTree

        all_pos = np.concatenate([self._s["pos"], pos])
        all_rad = np.concatenate([self._s["rad"], rad])
        all_body = np.concatenate([self._s["body"] + 0, body + 10**15])
        n_old = self._s["pos"].shape[0]
        if all_pos.shape[0] < 2:
            return
        wrapped, boxsize = self._periodic_coordinates(all_pos, float(all_rad.max()))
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
        bad = np.flatnonzero(overlap > self.overlap_tolerance * rmin)
        if bad.size:
            p = pairs[bad[0]]
            k = int(max(p) - n_old)
            raise InputError(
                field=f"{name}[{k}]",
                value=all_pos[max(p)].tolist(),
                allowed=f"initial overlaps must not exceed {self.overlap_tolerance:g} x the smaller "
                f"radius (overlap here {overlap[bad[0]]:.3g} m)",
            )

    def _append(self, sph: dict[str, np.ndarray], bod: dict[str, np.ndarray]) -> np.ndarray:
        nb_old = self._b["uid"].shape[0]
        sph["body"] = sph["body"] + nb_old
        for k in self._s:
            if k in _RIGID_SPHERE_KEYS and not self._rigid:
                continue  # plain-sphere runs do not store rigid-body state (memory)
            self._s[k] = np.ascontiguousarray(np.concatenate([self._s[k], sph[k]]))
        for k in self._b:
            if k in _RIGID_BODY_KEYS and not self._rigid:
                continue
            self._b[k] = np.ascontiguousarray(np.concatenate([self._b[k], bod[k]]))
        n = self._s["uid"].shape[0]
        for name in ("_p_ht", "_p_hr"):
            old = getattr(self, name)
            if old.shape[0] > 0:
                new = np.zeros((old.shape[0], n, 3))
                new[:, : old.shape[1]] = old
                setattr(self, name, new)
        if self.meshes:
            extra = self._empty_mesh_slots(n - self._mc["mesh"].shape[0])
            self._mc = {k: np.ascontiguousarray(np.concatenate([self._mc[k], extra[k]])) for k in self._mc}
        self._flags[K.F_MESH_REBUILD] = 1
        self._grow_uid_map()
        self._flags[K.F_FORCE_REBUILD] = 1
        self._invalidate_order()
        if self._dt_user is None:
            self._dt = None
        return bod["uid"].copy()

    def _grow_uid_map(self) -> None:
        need = self._next_sphere + 1
        if self._row_of_uid.shape[0] < need:
            grown = np.full(max(need, 2 * self._row_of_uid.shape[0]), -1, dtype=np.int64)
            grown[: self._row_of_uid.shape[0]] = self._row_of_uid
            self._row_of_uid = grown

    def _kinematics(self, n: int, velocities: Any, angular_velocities: Any) -> tuple[np.ndarray, np.ndarray]:
        vel = np.zeros((n, 3)) if velocities is None else _points("velocities", velocities, n)
        omg = (
            np.zeros((n, 3))
            if angular_velocities is None
            else _points("angular_velocities", angular_velocities, n)
        )
        return vel, omg

    def add_spheres(
        self,
        positions: Any,
        radii: Any,
        material: Material,
        velocities: Any = None,
        angular_velocities: Any = None,
    ) -> np.ndarray:
        """Add plain spheres: ``positions`` (n,3) [m], ``radii`` (n,) or scalar [m].

        Returns the new particle ids (n,) int64.
        """
        pos = _points("positions", positions)
        n = pos.shape[0]
        try:
            rad = np.broadcast_to(np.asarray(radii, dtype=np.float64), (n,)).copy()
        except ValueError:
            raise InputError(
                field="radii", value=np.shape(radii), allowed=f"must be a scalar or shape ({n},)"
            ) from None
        bad = np.flatnonzero(~(rad > 0.0) | ~np.isfinite(rad))
        if bad.size:
            raise InputError(
                field=f"radii[{bad[0]}]", value=float(rad[bad[0]]), allowed="must be finite and > 0 m"
            )
        vel, omg = self._kinematics(n, velocities, angular_velocities)
        k = self._material_index(material)
        self._check_overlaps(pos, rad, np.arange(n), "positions")
        mass = material.density * 4.0 / 3.0 * math.pi * rad**3
        inertia = 0.4 * mass * rad**2
        sph = self._empty_spheres(n)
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
            uid=np.arange(self._next_sphere, self._next_sphere + n, dtype=np.int64),
            body=np.arange(n, dtype=np.int64),
        )
        bod = self._empty_bodies(n)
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
            uid=np.arange(self._next_body, self._next_body + n, dtype=np.int64),
            nsph=np.ones(n, dtype=np.int64),
            template=np.full(n, -1, dtype=np.int64),
        )
        bod["q"][:, 0] = 1.0
        bod["qref"][:, 0] = 1.0
        self._next_sphere += n
        self._next_body += n
        return self._append(sph, bod)

    def add_clumps(
        self,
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
        ``scale`` scalar or (n,) size factor, ``angular_velocities`` world frame [rad/s].
        Returns the new particle ids.
        """
        if not isinstance(template, ClumpTemplate):
            raise InputError(field="template", value=template, allowed="must be a dem.ClumpTemplate")
        pos = _points("positions", positions)
        n = pos.shape[0]
        try:
            sc = np.broadcast_to(np.asarray(scale, dtype=np.float64), (n,)).copy()
        except ValueError:
            raise InputError(
                field="scale", value=np.shape(scale), allowed=f"must be a scalar or shape ({n},)"
            ) from None
        bad = np.flatnonzero(~(sc > 0.0) | ~np.isfinite(sc))
        if bad.size:
            raise InputError(
                field=f"scale[{bad[0]}]", value=float(sc[bad[0]]), allowed="must be finite and > 0"
            )
        if orientations is None:
            qu = np.zeros((n, 4))
            qu[:, 0] = 1.0
        else:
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
            qu = qu / norm[:, None]
        vel, omg = self._kinematics(n, velocities, angular_velocities)
        k = self._material_index(material)
        if template not in self.templates:
            self.templates.append(template)
        tid = self.templates.index(template)
        self._become_rigid()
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
        self._check_overlaps(spos, rad, np.repeat(np.arange(n), ks), "positions")
        # world angular momentum L = R I R^T w
        L = np.einsum("nij,nj->ni", rot, inertia * np.einsum("nji,nj->ni", rot, omg))
        sph = self._empty_spheres(n * ks)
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
            uid=np.arange(self._next_sphere, self._next_sphere + n * ks, dtype=np.int64),
            body=body,
        )
        sph["omg"] = omg[body]
        sph["vel"] = vel[body] + np.cross(omg[body], spos - pos[body])
        bod = self._empty_bodies(n)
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
            uid=np.arange(self._next_body, self._next_body + n, dtype=np.int64),
            nsph=np.full(n, ks, dtype=np.int64),
            template=np.full(n, tid, dtype=np.int64),
        )
        self._next_sphere += n * ks
        self._next_body += n
        return self._append(sph, bod)

    def fill(
        self,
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
        uniformly random orientations. Reproducible by ``seed`` (default: the simulation's
        generator). Particles do not overlap existing ones. If the region is full, fewer are
        placed and a warning says how many. Returns the new particle ids.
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
        rng = self._rng if seed is None else np.random.default_rng(seed)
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
        if count is not None:
            if int(count) < 1:
                raise InputError(field="count", value=count, allowed="must be >= 1")
            sizes = dist.sample(int(count), rng)
        else:
            if not (float(volume) > 0.0):
                raise InputError(field="volume", value=volume, allowed="must be > 0 m^3")
            _, sizes = count_for_volume(dist, unit_volume, float(volume), rng, return_sizes=True)
        bounding = sizes * (template.bounding_radius if template is not None else 1.0)
        pos, idx = random_loose_packing(
            region,
            bounding,
            rng,
            max_attempts_per_particle=max_attempts_per_particle,
            existing_positions=self._s["pos"],
            existing_radii=self._s["rad"],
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
            return self.add_spheres(pos, sizes[idx], material, velocities=vel)
        q = random_quaternions(idx.size, rng)
        return self.add_clumps(template, pos, material, orientations=q, scale=sizes[idx], velocities=vel)

    def _become_rigid(self) -> None:
        """Switch to rigid-body integration (first clump): bodies take over the sphere state."""
        if self._rigid:
            return
        b, s = self._b, self._s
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
        self._rigid = True

    # ------------------------------------------------------------------ walls
    def add_plane(
        self,
        point: Any = (0.0, 0.0, 0.0),
        normal: Any = (0.0, 0.0, 1.0),
        material: Material | None = None,
        name: str | None = None,
        reference_point: Any = None,
    ) -> Plane:
        """Add an infinite plane wall; ``normal`` points to the side the particles are on."""
        if material is None:
            raise InputError(field="material", value=None, allowed="a plane needs a dem.Material")
        self._material_index(material)
        name = name or f"plane{len(self.planes)}"
        if any(w.name == name for w in self.planes + self.meshes):
            raise InputError(field="name", value=name, allowed="wall names must be unique")
        plane = Plane(point, normal, material, name, reference_point)
        self.planes.append(plane)
        n = self._s["uid"].shape[0]
        for name in ("_p_ht", "_p_hr"):
            grown = np.zeros((len(self.planes), n, 3))
            old = getattr(self, name)
            if old.shape == (len(self.planes) - 1, n, 3):
                grown[:-1] = old
            setattr(self, name, grown)
        self._resize_walls()
        return plane

    def _resize_walls(self) -> None:
        w = len(self.planes) + len(self.meshes)
        acc = np.zeros((w, 6))
        acc[: self._wall_acc.shape[0]] = self._wall_acc[:w]
        self._wall_acc = acc
        self._wall_last = np.zeros((w, 6))

    @staticmethod
    def _empty_mesh_slots(n: int) -> dict[str, np.ndarray]:
        from .mesh import MAX_MESH_CONTACTS as KS

        return {
            "mesh": np.zeros((n, KS), dtype=np.int64),
            "normal": np.zeros((n, KS, 3)),
            "valid": np.zeros((n, KS), dtype=np.bool_),
            "ht": np.zeros((n, KS, 3)),
            "hr": np.zeros((n, KS, 3)),
        }

    def add_mesh(
        self,
        vertices: Any,
        faces: Any,
        material: Material | None = None,
        name: str | None = None,
        motion: Any = None,
        reference_point: Any = (0.0, 0.0, 0.0),
    ) -> Any:
        """Add a triangle-mesh wall (vertices (n,3) [m] in its body frame, faces (m,3)).

        ``motion``: None (fixed, body frame = world frame), a :class:`PrescribedMotion` or a
        callable ``t -> (position, quaternion)``; ``reference_point`` (body frame [m]) is the
        point about which the sensor torque is taken. Returns the :class:`MeshWall`.
        """
        from .mesh import MeshWall

        if material is None:
            raise InputError(field="material", value=None, allowed="a mesh needs a dem.Material")
        self._material_index(material)
        name = name or f"mesh{len(self.meshes)}"
        if any(w.name == name for w in self.walls):
            raise InputError(field="name", value=name, allowed="wall names must be unique")
        wall = MeshWall(vertices, faces, material, name=name, motion=motion, reference_point=reference_point)
        return self._attach_mesh(wall)

    def _attach_mesh(self, wall: Any) -> Any:
        self.meshes.append(wall)
        if self._mc["mesh"].shape[0] != self._s["uid"].shape[0]:
            self._mc = self._empty_mesh_slots(self._s["uid"].shape[0])
        self._mesh_geom = None
        self._flags[K.F_MESH_REBUILD] = 1
        self._flags[K.F_MESH_POSED] = 0
        self._resize_walls()
        return wall

    def _mesh_kernel_args(self, nsteps: int, dt: float, T: int) -> tuple[Meshes, MeshSlots, MeshScratch]:
        """Mesh geometry, per-step poses/velocities of this chunk, contact slots and scratch arrays."""
        from .mesh import MAX_MESH_CONTACTS as KS

        M = len(self.meshes)
        if self._mesh_geom is None or self._mesh_geom["tri_mesh"].shape[0] != sum(
            m.n_triangles for m in self.meshes
        ):
            if M:
                tris = np.ascontiguousarray(np.concatenate([m.vertices[m.faces] for m in self.meshes]))
                tri_mesh = np.concatenate(
                    [np.full(m.n_triangles, k, dtype=np.int64) for k, m in enumerate(self.meshes)]
                )
            else:
                tris, tri_mesh = np.zeros((0, 3, 3)), np.zeros(0, dtype=np.int64)
            self._mesh_geom = {
                "tris_body": tris,
                "tri_mesh": tri_mesh,
                "tris_world": np.zeros_like(tris),
                "tris_cand": np.zeros_like(tris),
            }
            self._flags[K.F_MESH_POSED] = 0
            self._flags[K.F_MESH_REBUILD] = 1
        g = self._mesh_geom
        if M:
            win = self._mesh_poses(nsteps, dt)
            rows = slice(self.step_count - win.first, self.step_count - win.first + nsteps)
            pose, vel, ref = win.pose[rows], win.vel[rows], win.ref[rows]
        else:
            pose, vel, ref = np.zeros((0, 0, 7)), np.zeros((0, 0, 6)), np.zeros((0, 0, 3))
        moving = np.array([m.motion is not None for m in self.meshes], dtype=np.bool_)
        n = self._s["uid"].shape[0]
        mc = self._mc if M else self._empty_mesh_slots(0)
        if self._cand_off.shape[0] != n + 1:
            self._cand_off = np.zeros(n + 1, dtype=np.int64)
            self._flags[K.F_MESH_REBUILD] = 1
        TT = T if M else 0
        meshes = Meshes(
            tris_body=g["tris_body"], tri_mesh=g["tri_mesh"], tris_world=g["tris_world"],
            tris_cand=g["tris_cand"], pose=pose, vel=vel, ref=ref, moving=moving,
            mat=np.array([self._material_index(m.material) for m in self.meshes], dtype=np.int64),
            any_moving=bool(moving.any()), cand_off=self._cand_off, cand_tri=self._cand_tri,
        )
        slots = MeshSlots(mesh=mc["mesh"], normal=mc["normal"], valid=mc["valid"], ht=mc["ht"], hr=mc["hr"])
        scratch = MeshScratch(
            point=np.zeros((TT, KS, 3)), normal=np.zeros((TT, KS, 3)), overlap=np.zeros((TT, KS)),
            mesh=np.zeros((TT, KS), dtype=np.int64), tri=np.zeros((TT, KS), dtype=np.int64),
            map=np.zeros((TT, KS), dtype=np.int64), ht=np.zeros((TT, KS, 3)), hr=np.zeros((TT, KS, 3)),
            count=np.zeros(max(TT, 1), dtype=np.int64),
        )
        return meshes, slots, scratch

    @property
    def walls(self) -> list[Any]:
        """Planes then meshes, in the order of the force sensors."""
        return list(self.planes) + list(self.meshes)

    # ------------------------------------------------------------------ running
    def _skin(self) -> float:
        if self._skin_user is not None:
            return self._skin_user
        # 0.2 diameters: LIGGGHTS' 2 mm on the 5 mm settle spheres; fewer list pairs than a
        # wider skin, and a rebuild only every ~0.5 mm of motion
        return 0.4 * float(self._s["rad"].min())

    def _prepare(self) -> None:
        n = self._s["uid"].shape[0]
        if n == 0:
            raise InputError(field="particles", value=0, allowed="add particles before running")
        tab = self._get_tables()
        mats = np.unique(self._s["mat"])
        for a in mats:
            for b in mats:
                if not tab["defined"][a, b]:
                    raise InputError(
                        field="interaction",
                        value=f"{self.materials[a].name}-{self.materials[b].name}",
                        allowed="call sim.set_interaction for every pair of materials in contact",
                    )
            for w in self.walls:
                kw = self._material_index(w.material)
                if not tab["defined"][a, kw]:
                    raise InputError(
                        field="interaction",
                        value=f"{self.materials[a].name}-{w.material.name} (wall {w.name})",
                        allowed="call sim.set_interaction for every particle-wall material pair",
                    )
        per = self.domain.periodic
        cs = 2.0 * float(self._s["rad"].max()) + self._skin()
        for a in range(3):
            if per[a] and self.domain.lengths[a] < 3.0 * cs:
                raise InputError(
                    field="domain",
                    value=self.domain.lengths.tolist(),
                    allowed=f"a periodic axis must be at least 3 x (largest diameter + skin) = "
                    f"{3 * cs:.4g} m long",
                )
        if self._dt is not None and self._dt_user is not None:
            limit = self.rayleigh_time()
            if self._dt > limit:
                raise InputError(
                    field="dt",
                    value=self._dt,
                    allowed=f"must not exceed the stability limit (Rayleigh time) {limit:.4g} s",
                )
        self._ensure_buffers()

    def _effective_threads(self) -> int:
        """Threads used: at most one per 1000 spheres (tiny systems do not gain from threads)."""
        return max(1, min(self.threads, self._s["uid"].shape[0] // 1000))

    def _ensure_buffers(self) -> None:
        """(Re)allocate the work arrays whose size follows the particle and wall counts."""
        n = self._s["uid"].shape[0]
        tab = self._get_tables()
        T = self._effective_threads()
        if self._fbuf is None or self._fbuf.shape != (T, n, 3):
            self._fbuf = np.zeros((T, n, 3))
            self._tbuf = np.zeros((T, n, 3))
        if self._bounds.shape[0] != T + 1:
            self._bounds = np.zeros(T + 1, dtype=np.int64)
            self._flags[K.F_FORCE_REBUILD] = 1
        P = len(self.planes)
        if self._p_ht.shape != (P, n, 3):
            self._p_ht = np.zeros((P, n, 3))
            self._p_flag = np.zeros(n, dtype=np.int64)
        if self._p_flag.shape != (n,):
            grown = np.zeros(n, dtype=np.int64)
            grown[: min(n, self._p_flag.shape[0])] = self._p_flag[:n]
            self._p_flag = grown
        use_hr = bool(np.any(tab["model"][tab["defined"]] == ROLL_EPSD))
        if use_hr and self._p_hr.shape != (P, n, 3):
            self._p_hr = np.zeros((P, n, 3))
        if use_hr and self._list["hr"].shape[0] != self._list["ht"].shape[0]:
            self._list["hr"] = np.zeros_like(self._list["ht"])
            self._spare["hr"] = np.zeros_like(self._spare["ht"])
        self._use_hr = use_hr
        self._grow_uid_map()

    def step(self, n: int = 1) -> None:
        """Advance ``n`` time steps."""
        n = int(n)
        if n < 0:
            raise InputError(field="n", value=n, allowed="must be >= 0 steps")
        self._advance(n)

    def _advance(self, n: int) -> None:
        if n == 0:
            return
        self._prepare()
        dt = self.dt
        remaining = n
        while remaining > 0:
            for w in self._writers:
                if w.due(self.step_count, self.time):
                    w.write(self)
            chunk = remaining
            for w in self._writers:
                k = self._steps_to_next_frame(w, dt)
                if 0 < k < chunk:
                    chunk = k
            done = self._run_kernel(chunk, dt)
            remaining -= done
        for w in self._writers:
            if w.due(self.step_count, self.time):
                w.write(self)

    def _steps_to_next_frame(self, writer: Any, dt: float) -> int:
        """Steps until the writer's next frame (0: no schedule known)."""
        every = getattr(writer, "every_steps", None)
        best = 0
        if every:
            best = int(every) - self.step_count % int(every)
        every_t = getattr(writer, "every_time", None)
        if every_t:
            nxt = (math.floor(self.time / every_t + 1e-9) + 1) * every_t
            k = max(1, int(math.ceil((nxt - self.time) / dt - 1e-9)))
            best = k if best == 0 else min(best, k)
        return best

    def _pose_key(self, dt: float) -> tuple[Any, ...]:
        return (dt, self._t_ref, self._step_ref, tuple((m, m.motion, m.reference_point.tobytes())
                                                        for m in self.meshes))

    def _pose_window_steps(self, nsteps: int, dt: float) -> int:
        """Steps the next compiled call may run: at most to the end of the tabulated pose window."""
        if not self.meshes:
            return nsteps
        win = self._pose_window
        if win is not None and win.holds(self._pose_key(dt), self.step_count):
            return min(nsteps, win.end - self.step_count)
        return min(nsteps, MESH_WINDOW_STEPS)

    def _mesh_poses(self, nsteps: int, dt: float) -> PoseWindow:
        """The pose window holding the next ``nsteps`` steps (tabulated anew only when the last
        one does not; an early return of the compiled loop reuses it)."""
        key = self._pose_key(dt)
        if self._pose_window is None or not self._pose_window.holds(key, self.step_count, nsteps):
            times = self._t_ref + (self.step_count + 1 + np.arange(nsteps) - self._step_ref) * dt
            self._pose_window = tabulate_poses(self.meshes, key, self.step_count, times)
        return self._pose_window

    def _run_kernel(self, nsteps: int, dt: float) -> int:
        """Calls of the compiled loop, one per mesh pose window, until ``nsteps`` steps are done
        or a call stops early for housekeeping (done here; returns the steps done) or an error."""
        done = 0
        while done < nsteps:
            window = self._pose_window_steps(nsteps - done, dt)
            k, status = self._run_window(window, dt)
            done += k
            if status != K.STATUS_DONE:
                break
        return done

    def _run_window(self, nsteps: int, dt: float) -> tuple[int, int]:
        """One call of the compiled loop: (steps done, status)."""
        self._ensure_buffers()
        tab = self._get_tables()
        s, b, a, sp = self._s, self._b, self._list, self._spare
        T = self._effective_threads()
        n_samples_max = nsteps // self.sensor_every + 2
        W = len(self.walls)
        samples = np.zeros((n_samples_max, W, 6))
        sample_step = np.zeros(n_samples_max, dtype=np.int64)
        err_out = np.zeros(3, dtype=np.int64)
        P = len(self.planes)
        if P:
            p_point = np.ascontiguousarray([p.point for p in self.planes])
            p_normal = np.ascontiguousarray([p.normal for p in self.planes])
            p_ref = np.ascontiguousarray([p.reference_point for p in self.planes])
        else:
            p_point = p_normal = p_ref = np.zeros((0, 3))
        p_mat = np.array([self._material_index(p.material) for p in self.planes], dtype=np.int64)
        p_hr = self._p_hr if self._use_hr else self._p_ht
        wall_part = np.zeros((T, W, 6))
        b_start = self._body_start()
        meshes, slots, scratch = self._mesh_kernel_args(nsteps, dt, T)
        ctl = RunControl(
            nsteps=nsteps, step0=self.step_count, dt=dt, gravity=self.gravity, lo=self.domain.lo,
            hi=self.domain.hi, periodic=np.array(self.domain.periodic), skin=self._skin(), threads=T,
            rigid=self._rigid, use_hr=self._use_hr, flags=self._flags, err_out=err_out,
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
            point=p_point, normal=p_normal, mat=p_mat, ref=p_ref, ht=self._p_ht, hr=p_hr, flag=self._p_flag
        )
        work = Work(row_of_uid=self._row_of_uid, bounds=self._bounds, fbuf=self._fbuf, tbuf=self._tbuf)
        sensors = Sensors(
            wall_part=wall_part, wall_last=self._wall_last, wall_acc=self._wall_acc, every=self.sensor_every,
            samples=samples, sample_step=sample_step,
        )
        prev_threads = numba.get_num_threads()
        # T is the number of work chunks (it fixes the summation order, hence the results);
        # the OS threads running them are capped at what numba has (e.g. under taskset)
        numba.set_num_threads(min(T, numba.config.NUMBA_NUM_THREADS))
        try:
            out = K.run_chunk(
                ctl, spheres, bodies, tables, planes, self._neighbour_list(a), self._neighbour_list(sp), work,
                sensors, meshes, slots, scratch,
            )
        finally:
            numba.set_num_threads(prev_threads)
        status, done, ns = out.status, out.steps_done, out.n_samples
        new_a, new_b = out.current._asdict(), out.spare._asdict()
        if not self._use_hr:
            new_a["hr"] = np.zeros((0, 3))
            new_b["hr"] = np.zeros((0, 3))
        self._list, self._spare = new_a, new_b
        self._cand_off, self._cand_tri = out.cand_off, out.cand_tri
        self._mesh_contacts = int(scratch.count.sum()) if self.meshes else 0
        self.step_count += done
        # wall sensors
        for w, wall in enumerate(self.walls):
            wall.force = self._wall_last[w, :3].copy()
            wall.torque = self._wall_last[w, 3:].copy()
            if ns:
                times = self._t_ref + (sample_step[:ns] - self._step_ref) * dt
                wall.history.record(times, samples[:ns, w, :3], samples[:ns, w, 3:])
        if status == K.STATUS_ERROR:
            self._raise_error(err_out)
        if status == K.STATUS_HOUSEKEEPING:
            self._housekeeping()
        return done, status

    def _neighbour_list(self, d: dict[str, np.ndarray]) -> NeighbourList:
        """The kernel container of a list dict (``hr`` is ``ht`` when no pair uses epsd)."""
        return NeighbourList(
            off=d["off"], j=d["j"], uid=d["uid"], ht=d["ht"], hr=d["hr"] if self._use_hr else d["ht"],
            row=d["row"],
        )

    def _raise_error(self, err_out: np.ndarray) -> None:
        step, idx, kind = (int(v) for v in err_out)
        body_idx = int(self._s["body"][idx])
        pid = int(self._b["uid"][body_idx])
        what = (
            "a non-finite position or velocity"
            if kind == K.ERR_NONFINITE
            else "a move of more than its radius in one step (time step too large or overlap too deep)"
        )
        checkpoint = None
        if self.failure_dir is not None:
            path = Path(self.failure_dir) / f"dem_failure_step{step}.h5"
            try:
                self.save(path)
                checkpoint = str(path)
            except Exception:  # noqa: BLE001 - the original error matters more than a failed save
                checkpoint = None
        raise SimulationError(
            f"DEM run stopped at step {step}: particle {pid} had {what}",
            step=step,
            particle=pid,
            checkpoint=checkpoint,
        )

    def _housekeeping(self) -> None:
        if self._flags[K.F_REMOVE_PENDING]:
            self._remove_outside()
            self._flags[K.F_REMOVE_PENDING] = 0
        if self._flags[K.F_SORT_PENDING]:
            self._spatial_sort()
            self._flags[K.F_SORT_PENDING] = 0
            self._flags[K.F_REBUILDS_SINCE_SORT] = 0
        self._flags[K.F_FORCE_REBUILD] = 1

    def _centres(self) -> np.ndarray:
        return self._b["pos"] if self._rigid else self._s["pos"]

    def _remove_outside(self) -> None:
        lo, hi, per = self.domain.lo, self.domain.hi, np.array(self.domain.periodic)
        c = self._centres()
        out = np.any(((c < lo) | (c > hi)) & ~per, axis=1)
        if np.any(out):
            self._keep_bodies(np.flatnonzero(~out))
            self.removed_count += int(out.sum())

    def _keep_bodies(self, keep_bodies: np.ndarray) -> None:
        """Keep (and reorder to) the given internal body indices; spheres follow their bodies."""
        start = self._body_start()
        nsph = self._b["nsph"][keep_bodies]
        if np.all(nsph == 1):
            sph_idx = start[keep_bodies]
        else:  # the spheres of each kept body in order, without a Python loop over bodies
            before = np.cumsum(nsph) - nsph  # new index of each kept body's first sphere
            sph_idx = np.repeat(start[keep_bodies] - before, nsph) + np.arange(int(nsph.sum()))
        for k in self._b:
            if self._b[k].shape[0] == start.shape[0] - 1:
                self._b[k] = np.ascontiguousarray(self._b[k][keep_bodies])
        for k in self._s:
            if self._s[k].shape[0] == start[-1]:
                self._s[k] = np.ascontiguousarray(self._s[k][sph_idx])
        self._s["body"] = np.repeat(np.arange(keep_bodies.size, dtype=np.int64), nsph)
        if self._p_ht.shape[0]:
            self._p_ht = np.ascontiguousarray(self._p_ht[:, sph_idx])
        if self._p_hr.shape[0] and self._p_hr.shape[1] == start[-1]:
            self._p_hr = np.ascontiguousarray(self._p_hr[:, sph_idx])
        if self._p_flag.shape[0] == start[-1]:
            self._p_flag = np.ascontiguousarray(self._p_flag[sph_idx])
        if self.meshes:
            self._mc = {k: np.ascontiguousarray(v[sph_idx]) for k, v in self._mc.items()}
        self._flags[K.F_MESH_REBUILD] = 1
        self._fbuf = None
        self._invalidate_order()
        self._flags[K.F_FORCE_REBUILD] = 1

    def _spatial_sort(self) -> None:
        """Reorder bodies (and their spheres) along a cell grid for memory locality."""
        c = self._centres()
        lo, length = self.domain.lo, self.domain.lengths
        cs = 2.0 * float(self._s["rad"].max()) + self._skin()
        nc = np.maximum(1, np.floor(length / cs)).astype(np.int64)
        u = (c - lo) / length
        u = u - np.floor(u) * np.array(self.domain.periodic)
        idx = np.clip((u * nc).astype(np.int64), 0, nc - 1)
        key = (idx[:, 2] * nc[1] + idx[:, 1]) * nc[0] + idx[:, 0]
        order = np.argsort(key, kind="stable")
        if np.array_equal(order, np.arange(order.size)):
            return
        self._keep_bodies(order)

    def run(self, duration: float, progress: bool = True) -> None:
        """Advance by ``duration`` [s] (rounded to whole steps) with a progress bar (rich)."""
        try:
            d = float(duration)
        except (TypeError, ValueError):
            raise InputError(field="duration", value=duration, allowed="must be a number >= 0 s") from None
        if not (d >= 0.0 and math.isfinite(d)):
            raise InputError(field="duration", value=duration, allowed="must be finite and >= 0 s")
        self._prepare()
        n = int(round(d / self.dt))
        if not progress:
            self._advance(n)
            return
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        t_end = self.time + n * self.dt
        with Progress(
            TextColumn("DEM"),
            BarColumn(),
            TextColumn("t = {task.fields[t]:.4g} / {task.fields[te]:.4g} s"),
            TextColumn("{task.fields[rate]:.3g} steps/s"),
            TimeRemainingColumn(),
            transient=True,
        ) as bar:
            task = bar.add_task("run", total=n, t=self.time, te=t_end, rate=0.0)
            done = 0
            chunk = 200
            t0 = _wallclock.perf_counter()
            while done < n:
                k = min(chunk, n - done)
                c0 = _wallclock.perf_counter()
                self._advance(k)
                elapsed = _wallclock.perf_counter() - c0
                done += k
                # aim at about 0.3 s of wall time per progress update
                if elapsed > 0:
                    chunk = int(min(max(50, k * 0.3 / elapsed), 20000))
                bar.update(
                    task, completed=done, t=self.time, rate=done / max(_wallclock.perf_counter() - t0, 1e-9)
                )

    def settle(
        self,
        max_time: float,
        ke_threshold_per_particle: float = 1e-7,
        check_interval: float = 0.01,
        progress: bool = False,
    ) -> dict[str, float]:
        """Run until the kinetic energy per particle falls below ``ke_threshold_per_particle`` [J]
        (checked every ``check_interval`` [s]) or ``max_time`` [s] has passed.

        Returns ``time`` (simulated time spent [s]), ``kinetic_energy_per_particle`` [J] and
        ``settled`` (bool as 0/1).
        """
        for name, v in (
            ("max_time", max_time),
            ("ke_threshold_per_particle", ke_threshold_per_particle),
            ("check_interval", check_interval),
        ):
            if not (float(v) > 0.0 and math.isfinite(float(v))):
                raise InputError(field=name, value=v, allowed="must be finite and > 0")
        t0 = self.time
        n_body = max(len(self.particles), 1)
        ke = self.kinetic_energy() / n_body
        while self.time - t0 < max_time - 0.5 * self.dt:
            self.run(min(check_interval, max_time - (self.time - t0)), progress=progress)
            n_body = max(len(self.particles), 1)
            ke = self.kinetic_energy() / n_body
            if ke < ke_threshold_per_particle:
                return {"time": self.time - t0, "kinetic_energy_per_particle": ke, "settled": 1}
        return {
            "time": self.time - t0,
            "kinetic_energy_per_particle": ke,
            "settled": int(ke < ke_threshold_per_particle),
        }

    # ------------------------------------------------------------------ diagnostics
    def kinetic_energy(self) -> float:
        """Translational plus rotational kinetic energy [J]."""
        if self._s["uid"].shape[0] == 0:
            return 0.0
        if self._rigid:
            b = self._b
            return float(
                0.5 * np.sum(b["mass"] * np.einsum("ij,ij->i", b["vel"], b["vel"]))
                + 0.5 * np.sum(np.einsum("ij,ij->i", b["L"], b["omg"]))
            )
        s = self._s
        return float(
            0.5 * np.sum(np.einsum("ij,ij->i", s["vel"], s["vel"]) / s["invm"])
            + 0.5 * np.sum(np.einsum("ij,ij->i", s["omg"], s["omg"]) / s["invI"])
        )

    def potential_energy(self) -> float:
        """Gravitational potential energy -sum m g.x [J] (zero at the origin)."""
        c = self._centres()
        return float(-np.sum(self._b["mass"] * (c @ self.gravity)))

    def elastic_energy(self) -> float:
        """Elastic Hertz normal energy 8/15 E* sqrt(R*) d^2.5 stored in the current contacts [J]."""
        tab = self._get_tables()
        pairs, overlap, r_star, e_star = self._pair_overlaps(tab)
        energy = float(np.sum(8.0 / 15.0 * e_star * np.sqrt(r_star) * overlap**2.5))
        for plane in self.planes:
            h = (self._s["pos"] - plane.point) @ plane.normal
            d = self._s["rad"] - h
            sel = d > 0
            kw = self._material_index(plane.material)
            es = tab["e_star"][self._s["mat"][sel], kw]
            energy += float(np.sum(8.0 / 15.0 * es * np.sqrt(self._s["rad"][sel]) * d[sel] ** 2.5))
        return energy

    def _periodic_coordinates(self, pos: np.ndarray, rmax: float) -> tuple[np.ndarray, np.ndarray | None]:
        """Positions wrapped for a periodic cKDTree and its box size (None without periodic axes)."""
        per = np.array(self.domain.periodic)
        if not np.any(per) or pos.shape[0] == 0:
            return pos.copy(), None
        # cKDTree periodic boxes need every axis; use a period far larger than the span on open ones
        span = (pos.max(axis=0) - pos.min(axis=0)) + 10.0 * rmax + 1.0
        lengths = np.where(per, self.domain.lengths, span * 4.0)
        shift = np.where(per, self.domain.lo, pos.min(axis=0) - span)
        return (pos - shift) % lengths, lengths

    def _pair_overlaps(
        self, tab: dict[str, np.ndarray]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Overlapping sphere pairs of different bodies from the current positions."""
        from scipy.spatial import cKDTree

        s = self._s
        n = s["uid"].shape[0]
        if n < 2:
            z = np.zeros(0)
            return np.zeros((0, 2), dtype=np.int64), z, z, z
        pos, boxsize = self._periodic_coordinates(s["pos"], float(s["rad"].max()))
        tree = cKDTree(pos, boxsize=boxsize)
        pairs = tree.query_pairs(2.0 * float(s["rad"].max()), output_type="ndarray")
        if pairs.size == 0:
            z = np.zeros(0)
            return np.zeros((0, 2), dtype=np.int64), z, z, z
        pairs = pairs[s["body"][pairs[:, 0]] != s["body"][pairs[:, 1]]]
        d = pos[pairs[:, 0]] - pos[pairs[:, 1]]
        if boxsize is not None:
            d -= boxsize * np.round(d / boxsize)
        dist = np.linalg.norm(d, axis=1)
        ri, rj = s["rad"][pairs[:, 0]], s["rad"][pairs[:, 1]]
        overlap = ri + rj - dist
        sel = overlap > 0
        pairs, overlap, ri, rj = pairs[sel], overlap[sel], ri[sel], rj[sel]
        return (
            pairs,
            overlap,
            ri * rj / (ri + rj),
            tab["e_star"][s["mat"][pairs[:, 0]], s["mat"][pairs[:, 1]]],
        )

    def contact_statistics(self) -> dict[str, float]:
        """Contacts with geometric overlap > 0 (as LIGGGHTS ``contact/atom`` counts them).

        Returns ``particle_contacts`` (pairs of different particles; several sphere
        contacts between the same two clumps count once), ``wall_contacts`` and
        ``coordination`` = 2 particle_contacts / number of particles.
        """
        tab = self._get_tables()
        pairs, _, _, _ = self._pair_overlaps(tab)
        nb = self._b["uid"].shape[0]
        if pairs.shape[0]:
            bp = np.sort(self._s["body"][pairs], axis=1)
            n_pc = int(np.unique(bp[:, 0] * (nb + 1) + bp[:, 1]).size)
        else:
            n_pc = 0
        n_wc = 0
        for plane in self.planes:
            h = (self._s["pos"] - plane.point) @ plane.normal
            n_wc += int(np.sum(self._s["rad"] - h > 0))
        n_wc += self._mesh_contacts
        return {
            "particle_contacts": n_pc,
            "wall_contacts": n_wc,
            "coordination": 2.0 * n_pc / nb if nb else 0.0,
        }

    @property
    def neighbour_rebuilds(self) -> int:
        """Number of neighbour-list rebuilds so far."""
        return int(self._flags[K.F_TOTAL_REBUILDS])

    # ------------------------------------------------------------------ output writers
    def add_writer(self, writer: Any) -> None:
        """Attach an output writer with ``due(step, time) -> bool`` and ``write(sim)`` (e.g. VTKWriter)."""
        if not (hasattr(writer, "due") and hasattr(writer, "write")):
            raise InputError(field="writer", value=writer, allowed="must have due(step, time) and write(sim)")
        self._writers.append(writer)

    def write_vtk(self, directory: str | Path, prefix: str = "frame") -> list[str]:
        """Write the current particles and meshes as VTK files under ``directory``; returns the paths."""
        from .vtk import write_mesh_vtk, write_particles_vtk

        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        sp = self.spheres
        files = [
            write_particles_vtk(
                str(out / f"{prefix}_particles_{self.step_count:08d}"),
                sp.positions,
                sp.radii,
                {
                    "radius": sp.radii,
                    "velocity": sp.velocities,
                    "angular_velocity": sp.angular_velocities,
                    "body": sp.body.astype(np.float64),
                    "contact_force_magnitude": sp.contact_force_magnitude,
                },
            )
        ]
        for mesh in self.meshes:
            tris = mesh.triangles_world(self.time)
            verts = tris.reshape(-1, 3)
            faces = np.arange(verts.shape[0], dtype=np.int64).reshape(-1, 3)
            files.append(
                write_mesh_vtk(str(out / f"{prefix}_{mesh.name}_{self.step_count:08d}"), verts, faces)
            )
        return files

    # ------------------------------------------------------------------ checkpoint / restart
    def save(self, path: str | Path) -> Path:
        """Write the complete state to one HDF5 file; a run continued from it is bit-for-bit identical
        to the unbroken run with the same thread count."""
        import h5py

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with h5py.File(path, "w") as f:
            f.attrs["format"] = CHECKPOINT_FORMAT
            meta = {
                "seed": self.seed,
                "threads": self.threads,
                "dt_user": self._dt_user,
                "dt": self._dt,
                "step_count": self.step_count,
                "t_ref": self._t_ref,
                "step_ref": self._step_ref,
                "removed_count": self.removed_count,
                "rigid": self._rigid,
                "next_body": self._next_body,
                "next_sphere": self._next_sphere,
                "gravity": self.gravity.tolist(),
                "dt_fraction": self.dt_fraction,
                "sensor_every": self.sensor_every,
                "max_impact_speed": self.max_impact_speed,
                "skin": self._skin_user,
                "overlap_tolerance": self.overlap_tolerance,
                "domain": {
                    "lo": self.domain.lo.tolist(),
                    "hi": self.domain.hi.tolist(),
                    "periodic": list(self.domain.periodic),
                },
                "materials": [m.to_dict() for m in self.materials],
                "interactions": [[i, j, inter.to_dict()] for (i, j), inter in self._interactions.items()],
                "rng": self._rng.bit_generator.state,
                "planes": [
                    {
                        "name": p.name,
                        "point": p.point.tolist(),
                        "normal": p.normal.tolist(),
                        "material": p.material.name,
                        "reference_point": p.reference_point.tolist(),
                    }
                    for p in self.planes
                ],
            }
            f.attrs["meta"] = json.dumps(meta)
            for group, data in (("spheres", self._s), ("bodies", self._b), ("list", self._list)):
                g = f.create_group(group)
                for k, v in data.items():
                    g.create_dataset(k, data=v)
            g = f.create_group("state")
            for name in (
                "_flags",
                "_bounds",
                "_row_of_uid",
                "_p_ht",
                "_p_hr",
                "_p_flag",
                "_wall_acc",
                "_wall_last",
            ):
                g.create_dataset(name, data=getattr(self, name))
            g = f.create_group("templates")
            for k, t in enumerate(self.templates):
                tg = g.create_group(str(k))
                tg.create_dataset("offsets", data=t.offsets)
                tg.create_dataset("radii", data=t.radii)
                tg.attrs["name"] = t.name
            g = f.create_group("walls")
            for w, wall in enumerate(self.walls):
                wg = g.create_group(str(w))
                wg.attrs["name"] = wall.name
                wg.create_dataset("time", data=wall.history.time)
                wg.create_dataset("force", data=wall.history.force)
                wg.create_dataset("torque", data=wall.history.torque)
            self._save_meshes(f)
        return path

    def _save_meshes(self, f: Any) -> None:
        if not self.meshes:
            return
        g = f.create_group("meshes")
        for k, mesh in enumerate(self.meshes):
            mg = g.create_group(str(k))
            meta = {}
            for key, value in mesh.state_dict().items():
                if isinstance(value, np.ndarray):
                    mg.create_dataset(key, data=value)
                else:
                    meta[key] = value
            meta["material"] = mesh.material.name
            mg.attrs["meta"] = json.dumps(meta)
        for key, value in self._mc.items():
            g.create_dataset("slot_" + key, data=value)
        g.create_dataset("cand_off", data=self._cand_off)
        g.create_dataset("cand_tri", data=self._cand_tri)
        if self._mesh_geom is not None:
            for key, value in self._mesh_geom.items():
                g.create_dataset("geom_" + key, data=value)

    @classmethod
    def load(
        cls, path: str | Path, motions: dict[str, Any] | None = None, threads: int | None = None
    ) -> Simulation:
        """Restore a simulation saved by :meth:`save`.

        Prescribed motions given as tables are restored; callables cannot be saved: pass them
        again as ``motions={"mesh name": PrescribedMotion.from_callable(f)}`` (the loader names
        any that are missing).
        """
        import h5py

        path = Path(path)
        if not path.exists():
            raise InputError(field="path", value=str(path), allowed="the checkpoint file must exist")
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != CHECKPOINT_FORMAT:
                raise InputError(
                    field="format",
                    value=f.attrs.get("format"),
                    source=str(path),
                    allowed=f"must be a {CHECKPOINT_FORMAT} checkpoint",
                )
            meta = json.loads(f.attrs["meta"])
            dom = meta["domain"]
            sim = cls(
                Box(dom["lo"], dom["hi"], dom["periodic"]),
                gravity=meta["gravity"],
                seed=meta["seed"],
                skin=meta["skin"],
                dt_fraction=meta["dt_fraction"],
                sensor_every=meta["sensor_every"],
                max_impact_speed=meta["max_impact_speed"],
                threads=threads if threads is not None else meta["threads"],
                overlap_tolerance=meta["overlap_tolerance"],
            )
            sim.materials = [Material.from_dict(m) for m in meta["materials"]]
            sim._interactions = {
                (int(i), int(j)): Interaction.from_dict(d) for i, j, d in meta["interactions"]
            }
            sim._rng.bit_generator.state = meta["rng"]
            for k in ("step_count", "removed_count", "next_body", "next_sphere"):
                setattr(sim, k if k in ("step_count", "removed_count") else "_" + k, int(meta[k]))
            sim._dt_user, sim._dt = meta["dt_user"], meta["dt"]
            sim._t_ref, sim._step_ref, sim._rigid = (
                float(meta["t_ref"]),
                int(meta["step_ref"]),
                bool(meta["rigid"]),
            )
            sim._s = {k: np.ascontiguousarray(f["spheres"][k][()]) for k in f["spheres"]}
            sim._b = {k: np.ascontiguousarray(f["bodies"][k][()]) for k in f["bodies"]}
            sim._list = {k: np.ascontiguousarray(f["list"][k][()]) for k in f["list"]}
            for name in f["state"]:
                setattr(sim, name, np.ascontiguousarray(f["state"][name][()]))
            sim.templates = [
                ClumpTemplate(
                    f["templates"][str(k)]["offsets"][()],
                    f["templates"][str(k)]["radii"][()],
                    name=str(f["templates"][str(k)].attrs["name"]),
                )
                for k in range(len(f["templates"]))
            ]
            mats = {m.name: m for m in sim.materials}
            for p in meta["planes"]:
                sim.planes.append(
                    Plane(p["point"], p["normal"], mats[p["material"]], p["name"], p["reference_point"])
                )
            sim._load_meshes(f, mats, motions or {}, path)
            for w, wall in enumerate(sim.walls):
                wg = f["walls"][str(w)]
                if isinstance(wall, Plane):
                    wall.history.record(wg["time"][()], wg["force"][()], wg["torque"][()])
                wall.force = sim._wall_last[w, :3].copy()
                wall.torque = sim._wall_last[w, 3:].copy()
        if sim.threads != meta["threads"]:
            sim._flags[K.F_FORCE_REBUILD] = 1  # new thread partition; results are no longer bit-identical
        sim._invalidate_order()
        return sim

    def _load_meshes(self, f: Any, mats: dict[str, Material], motions: dict[str, Any], path: Path) -> None:
        if "meshes" not in f:
            return
        from .mesh import MeshWall

        g = f["meshes"]
        k = 0
        while str(k) in g:
            mg = g[str(k)]
            meta = json.loads(mg.attrs["meta"])
            d = {key: mg[key][()] for key in mg}
            d.update(meta)
            name = meta["name"]
            if meta.get("motion_kind") == "callable" and name not in motions:
                raise InputError(
                    field=f"motions[{name!r}]",
                    value=None,
                    source=str(path),
                    allowed=f"mesh {name!r} moved on a Python callable, which cannot be saved: "
                    f"re-attach it with Simulation.load(path, motions={{{name!r}: ...}})",
                )
            wall = MeshWall.from_state_dict(d, motion=motions.get(name), material=mats[meta["material"]])
            self.meshes.append(wall)
            k += 1
        unknown = set(motions) - {m.name for m in self.meshes}
        if unknown:
            raise InputError(
                field="motions",
                value=sorted(unknown),
                source=str(path),
                allowed=f"names must be meshes of the checkpoint: {[m.name for m in self.meshes]}",
            )
        self._mc = {key[5:]: np.ascontiguousarray(g[key][()]) for key in g if key.startswith("slot_")}
        self._cand_off = np.ascontiguousarray(g["cand_off"][()])
        self._cand_tri = np.ascontiguousarray(g["cand_tri"][()])
        if "geom_tris_body" in g:
            self._mesh_geom = {
                key[5:]: np.ascontiguousarray(g[key][()]) for key in g if key.startswith("geom_")
            }

    def __repr__(self) -> str:
        return (
            f"Simulation(particles={len(self.particles)}, spheres={len(self.spheres)}, "
            f"planes={len(self.planes)}, "
            f"meshes={len(self.meshes)}, time={self.time:.6g} s, steps={self.step_count})"
        )


def _as_sequence(x: Any) -> Sequence[Any]:
    return x if isinstance(x, (list, tuple)) else [x]
