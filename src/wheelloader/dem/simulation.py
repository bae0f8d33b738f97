"""The :class:`Simulation`: particles, walls, interaction table and the compiled time loop.

State lives in contiguous numpy arrays in an internal, spatially sorted order; the
user-facing views (``sim.particles``, ``sim.spheres``) return copies ordered by id.
``step(n)`` and ``run(duration)`` call one compiled function that advances many
steps at once (:func:`wheelloader.dem._loop_kernels.run_chunk`).

Units: SI throughout (m, s, kg, N, Pa, rad).
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numba
import numpy as np

from ..constants import GRAVITY
from ..errors import InputError, SimulationError
from ..outputs import failure_folder
from . import _kernels as K
from . import checkpoint, diagnostics, integrator, particles
from . import walls as _walls
from ._inputs import vec3 as _vec3
from .checkpoint import CHECKPOINT_FORMAT  # noqa: F401 - old import path
from .clump import ClumpTemplate
from .contact import (
    ROLL_EPSD,
    Interaction,
    Material,
    interaction_table,
    rayleigh_time,
)
from .diagnostics import SettleStatus
from .integrator import MESH_WINDOW_STEPS, PoseWindow, tabulate_poses
from .particles import ParticleView, SphereView
from .reporters import ProgressReporter, Reporter, write_snapshot
from .walls import ForceHistory, Plane, Wall

__all__ = ["Box", "Plane", "ForceHistory", "Simulation"]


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


# former names of the views, kept for scripts that import them
_Particles = ParticleView
_Spheres = SphereView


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
        Default: :data:`wheelloader.constants.GRAVITY` downwards along -z.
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
    failure_dir : path, "auto" or None
        Where a run that stops on an error saves its checkpoint (None: not saved). ``"auto"``
        (the default): the folder set by :func:`wheelloader.outputs.failure_checkpoints_in`
        (the CLI sets it to the command's output folder), else
        ``<temp dir>/wheelloader-failures``; never the current directory.
    """

    def __init__(
        self,
        domain: Box | None = None,
        gravity: Any = (0.0, 0.0, -GRAVITY),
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
        failure_dir: str | Path | None = "auto",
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
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise InputError(field="seed", value=seed, allowed="an integer >= 0")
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

    time_step_report = diagnostics.time_step_report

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
    # the functions of wheelloader.dem.particles, bound as methods (their first argument is the
    # simulation): add_spheres, add_clumps, fill and the helpers they share
    add_spheres = particles.add_spheres
    add_clumps = particles.add_clumps
    fill = particles.fill
    _check_overlaps = particles.check_overlaps
    _append = particles.append
    _become_rigid = particles.become_rigid

    def _grow_uid_map(self) -> None:
        need = self._next_sphere + 1
        if self._row_of_uid.shape[0] < need:
            grown = np.full(max(need, 2 * self._row_of_uid.shape[0]), -1, dtype=np.int64)
            grown[: self._row_of_uid.shape[0]] = self._row_of_uid
            self._row_of_uid = grown

    # ------------------------------------------------------------------ walls
    # the functions of wheelloader.dem.walls, bound as methods
    add_plane = _walls.add_plane
    add_mesh = _walls.add_mesh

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

    def _attach_mesh(self, wall: Any) -> Any:
        self.meshes.append(wall)
        if self._mc["mesh"].shape[0] != self._s["uid"].shape[0]:
            self._mc = self._empty_mesh_slots(self._s["uid"].shape[0])
        self._mesh_geom = None
        self._flags[K.F_MESH_REBUILD] = 1
        self._flags[K.F_MESH_POSED] = 0
        self._resize_walls()
        return wall

    _mesh_kernel_args = integrator.mesh_containers

    @property
    def walls(self) -> list[Wall]:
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

    _run_window = integrator.run_window

    _neighbour_list = integrator.neighbour_list

    def _raise_error(self, err_out: np.ndarray) -> None:
        step, idx, kind = (int(v) for v in err_out)
        body_idx = int(self._s["body"][idx])
        pid = int(self._b["uid"][body_idx])
        what = (
            "a non-finite position, velocity, spin, orientation or force"
            if kind == K.ERR_NONFINITE
            else "a move of more than its radius in one step (time step too large or overlap too deep)"
        )
        checkpoint = None
        folder = self.failure_dir
        if isinstance(folder, str) and folder == "auto":
            folder = failure_folder() or Path(tempfile.gettempdir()) / "wheelloader-failures"
        if folder is not None:
            path = Path(folder) / f"dem_failure_step{step}.h5"
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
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
        """Advance by ``duration`` [s] (rounded to whole steps); ``progress`` attaches a
        :class:`~wheelloader.dem.reporters.ProgressReporter` (rich bar) for the run."""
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
        bar = ProgressReporter(n, self.time, self.time + n * self.dt, first_step=self.step_count)
        self._writers.append(bar)
        try:
            with bar:
                self._advance(n)
        finally:
            self._writers.remove(bar)

    def settle(
        self,
        max_time: float,
        ke_threshold_per_particle: float = 1e-7,
        check_interval: float = 0.01,
        progress: bool = False,
    ) -> SettleStatus:
        """Run until the kinetic energy per particle falls below ``ke_threshold_per_particle`` [J]
        (checked every ``check_interval`` [s]) or ``max_time`` [s] has passed.

        Returns ``time`` (simulated time spent [s]), ``kinetic_energy_per_particle`` [J] and
        ``settled``.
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
                break
        return SettleStatus(self.time - t0, ke, bool(ke < ke_threshold_per_particle))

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

    elastic_energy = diagnostics.elastic_energy
    _periodic_coordinates = diagnostics.periodic_coordinates
    contact_statistics = diagnostics.contact_statistics

    @property
    def neighbour_rebuilds(self) -> int:
        """Number of neighbour-list rebuilds so far."""
        return int(self._flags[K.F_TOTAL_REBUILDS])

    # ------------------------------------------------------------------ reporters
    @property
    def reporters(self) -> list[Reporter]:
        """The attached reporters (the list itself: ``sim.reporters.append(VTKWriter(...))``);
        each has ``due(step, time) -> bool`` and ``write(sim)``, see :mod:`wheelloader.dem.reporters`."""
        return self._writers

    def add_writer(self, writer: Reporter) -> None:
        """Attach a reporter with ``due(step, time) -> bool`` and ``write(sim)`` (e.g. VTKWriter)."""
        if not (hasattr(writer, "due") and hasattr(writer, "write")):
            raise InputError(field="writer", value=writer, allowed="must have due(step, time) and write(sim)")
        self._writers.append(writer)

    def write_vtk(self, directory: str | Path, prefix: str = "frame") -> list[str]:
        """Write the current particles and meshes as VTK files under ``directory``; returns the paths
        (:func:`wheelloader.dem.reporters.write_snapshot`)."""
        return write_snapshot(self, directory, prefix)

    # ------------------------------------------------------------------ checkpoint / restart
    save = checkpoint.save
    load = classmethod(checkpoint.load)

    def __repr__(self) -> str:
        return (
            f"Simulation(particles={len(self.particles)}, spheres={len(self.spheres)}, "
            f"planes={len(self.planes)}, "
            f"meshes={len(self.meshes)}, time={self.time:.6g} s, steps={self.step_count})"
        )


def _as_sequence(x: Any) -> Sequence[Any]:
    return x if isinstance(x, (list, tuple)) else [x]
