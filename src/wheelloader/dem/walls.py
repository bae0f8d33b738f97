"""Walls of a DEM simulation: infinite planes and rigid triangle meshes behind one interface.

Every wall is a :class:`Wall`: a ``name``, a ``material``, a torque ``reference_point`` [m],
the load the particles exerted on it during the last step (``force`` (3,) [N], ``torque``
(3,) [N m] about the reference point, world frame) and a sampled :class:`WallHistory`. The
particle-wall contact law is the particle-particle one with the wall as a body of infinite
mass and radius (the usual treatment of EDEM geometries and LIGGGHTS ``wall/gran``: DEM
Solutions, *EDEM Theory Reference Guide*; Kloss et al., *Prog. Comput. Fluid Dyn.* 12,
2012). :class:`Plane` is an infinite plane; :class:`MeshWall` a triangle mesh (e.g. the
bucket), fixed or on a prescribed motion.

Units: SI throughout (m, s, N, N m).
"""

from __future__ import annotations

import os
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ._inputs import vec3
from .contact import Material
from .mesh import transform_points, transform_triangles
from .motion import IDENTITY_QUATERNION, PrescribedMotion, quaternion_to_matrix

if TYPE_CHECKING:
    from .simulation import Simulation

__all__ = ["Wall", "WallHistory", "Plane", "MeshWall", "ForceHistory", "MeshHistory", "add_plane", "add_mesh"]


class WallHistory:
    """Sampled load of one wall: ``time (k,)`` [s], ``force (k, 3)`` [N], ``torque (k, 3)``
    [N m] about the wall's reference point, world frame.

    Each sample is the average over the sampling interval (``Simulation(sensor_every=...)``
    steps) of the force and torque the particles exert on the wall. The buffers grow
    geometrically, so appending is amortised O(1) per sample.
    """

    def __init__(self) -> None:
        self._n = 0
        self._time = np.empty(0)
        self._force = np.empty((0, 3))
        self._torque = np.empty((0, 3))

    def record(self, t: Any, force: Any, torque: Any) -> None:
        """Append samples: a scalar time [s] with (3,) force [N] and torque [N m], or times
        (k,) with (k, 3) arrays."""
        ts = np.atleast_1d(np.asarray(t, dtype=np.float64))
        fs = np.asarray(force, dtype=np.float64).reshape(-1, 3)
        ms = np.asarray(torque, dtype=np.float64).reshape(-1, 3)
        if not (ts.ndim == 1 and fs.shape[0] == ts.size and ms.shape[0] == ts.size):
            raise InputError(
                field="history sample",
                value=(ts.shape, fs.shape, ms.shape),
                allowed="needs k times with (k, 3) force and (k, 3) torque",
            )
        end = self._n + ts.size
        if end > self._time.shape[0]:
            cap = max(64, 2 * self._n, end)
            for name, shape in (("_time", (cap,)), ("_force", (cap, 3)), ("_torque", (cap, 3))):
                new = np.empty(shape)
                new[: self._n] = getattr(self, name)[: self._n]
                setattr(self, name, new)
        self._time[self._n : end] = ts
        self._force[self._n : end] = fs
        self._torque[self._n : end] = ms
        self._n = end

    def append(self, t: float, force: Any, torque: Any) -> None:
        """Append one sample: time [s], force (3,) [N], torque (3,) [N m]."""
        self.record(t, force, torque)

    def clear(self) -> None:
        """Forget all samples."""
        self.__init__()

    def __len__(self) -> int:
        return self._n

    @property
    def time(self) -> np.ndarray:
        """Sample times [s], ``(k,)`` (a copy)."""
        return self._time[: self._n].copy()

    @property
    def force(self) -> np.ndarray:
        """Force of the particles on the wall at each sample [N], world frame, ``(k, 3)``."""
        return self._force[: self._n].copy()

    @property
    def torque(self) -> np.ndarray:
        """Torque about the reference point at each sample [N m], world frame, ``(k, 3)``."""
        return self._torque[: self._n].copy()


#: Former names of :class:`WallHistory` (planes and meshes had one each).
ForceHistory = WallHistory
MeshHistory = WallHistory


class Wall:
    """What every wall has: ``name``, ``material``, ``reference_point`` (3,) [m], the load of
    the last step (``force`` (3,) [N], ``torque`` (3,) [N m] about the reference point, world
    frame; written by the simulation) and the sampled ``history`` (:class:`WallHistory`)."""

    def __init__(self, name: str, material: Any, reference_point: np.ndarray) -> None:
        self.name = name
        self.material = material
        self.reference_point = reference_point
        self.force = np.zeros(3)
        self.torque = np.zeros(3)
        self.history = WallHistory()

    def reference_point_world(self, t: float) -> np.ndarray:
        """The torque reference point at time ``t`` [s] in the world frame, ``(3,)`` [m]."""
        return self.reference_point.copy()

    def record(self, t: Any, force: Any, torque: Any) -> None:
        """Append sensor samples to ``history``: time [s], force (3,) [N], torque (3,) [N m]
        (world frame), or k of each (``(k,)``, ``(k, 3)``, ``(k, 3)``)."""
        self.history.record(t, force, torque)

    def reset_sensor(self) -> None:
        """Zero the current force and torque (the history is kept)."""
        self.force[:] = 0.0
        self.torque[:] = 0.0


class Plane(Wall):
    """An infinite plane wall through ``point`` [m] with unit ``normal`` pointing into the domain.

    ``force`` (3,) [N] and ``torque`` (3,) [N m] (about ``reference_point`` [m], default
    ``point``) are the load the particles exerted on the plane during the last step;
    ``history`` is sampled.
    """

    def __init__(
        self, point: Any, normal: Any, material: Any, name: str, reference_point: Any = None
    ) -> None:
        self.point = vec3("point", point)
        nrm = vec3("normal", normal)
        length = float(np.linalg.norm(nrm))
        if length == 0.0:
            raise InputError(field="normal", value=nrm.tolist(), allowed="must be a non-zero vector")
        self.normal = nrm / length
        ref = self.point.copy() if reference_point is None else vec3("reference_point", reference_point)
        super().__init__(name, material, ref)

    def __repr__(self) -> str:
        return f"Plane(name={self.name!r}, point={self.point.tolist()}, normal={self.normal.tolist()})"


def _check_mesh_arrays(vertices: Any, faces: Any, name: str) -> tuple[np.ndarray, np.ndarray]:
    try:
        v = np.array(vertices, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(
            field=f"{name}.vertices", value=type(vertices).__name__, allowed="must be numbers"
        ) from None
    if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] < 3:
        raise InputError(field=f"{name}.vertices", value=v.shape, allowed="must have shape (n >= 3, 3) [m]")
    bad = ~np.all(np.isfinite(v), axis=1)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise InputError(field=f"{name}.vertices[{i}]", value=tuple(v[i]), allowed="must be finite [m]")
    f = np.asarray(faces)
    if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] < 1:
        raise InputError(field=f"{name}.faces", value=f.shape, allowed="must have shape (m >= 1, 3)")
    if not np.issubdtype(f.dtype, np.integer):
        if not np.all(np.isfinite(f)) or np.any(f != np.round(f)):
            raise InputError(
                field=f"{name}.faces", value=str(f.dtype), allowed="must be integer vertex indices"
            )
    f = f.astype(np.int64)
    out = (f < 0) | (f >= v.shape[0])
    if np.any(out):
        k = int(np.argmax(np.any(out, axis=1)))
        raise InputError(
            field=f"{name}.faces[{k}]",
            value=tuple(int(x) for x in f[k]),
            allowed=f"indices must lie in 0..{v.shape[0] - 1}",
        )
    tri = v[f]
    e1 = tri[:, 1] - tri[:, 0]
    e2 = tri[:, 2] - tri[:, 0]
    e3 = tri[:, 2] - tri[:, 1]
    area2 = np.linalg.norm(np.cross(e1, e2), axis=1)
    longest2 = np.max(np.stack([np.sum(e1 * e1, 1), np.sum(e2 * e2, 1), np.sum(e3 * e3, 1)]), axis=0)
    # degenerate: zero area, or so thin that the closest-point walk loses precision
    degenerate = ~(area2 > 1e-10 * longest2)
    if np.any(degenerate):
        k = int(np.argmax(degenerate))
        raise InputError(
            field=f"{name}.faces[{k}]",
            value=tuple(int(x) for x in f[k]),
            allowed="triangles must not be degenerate (zero area or repeated vertices); "
            "read_stl(..., remove_degenerate=True) drops them",
        )
    return np.ascontiguousarray(v), np.ascontiguousarray(f)




class MeshWall(Wall):
    """A rigid triangle-mesh wall (e.g. the bucket), static or on a prescribed motion, with a
    force/torque sensor.

    Parameters
    ----------
    vertices:
        ``(n, 3)`` vertex coordinates in the mesh's body frame [m].
    faces:
        ``(m, 3)`` vertex indices of each triangle (0-based). Winding is free: contacts are
        two-sided.
    material:
        The wall's :class:`~wheelloader.dem.Material` (stored, not inspected here).
    name:
        Label used in output and sensor reports.
    motion:
        ``None`` (the mesh stays where its vertices are; body frame = world frame), a
        :class:`~wheelloader.dem.motion.PrescribedMotion`, or a callable
        ``t -> (position, quaternion)`` (wrapped with ``PrescribedMotion.from_callable``).
    reference_point:
        ``(3,)`` point in the body frame [m] about which the sensor torque is taken (e.g. the
        bucket hinge pin); it moves with the mesh.

    Sensor state, written by the simulation every step: ``force (3,)`` [N] and ``torque (3,)``
    [N m], world frame: the total force the particles exert ON the wall during the last step
    and its moment about :meth:`reference_point_world`. :meth:`record` appends a sample to
    ``history``.
    """

    def __init__(
        self,
        vertices: Any,
        faces: Any,
        material: Any,
        *,
        name: str = "mesh",
        motion: PrescribedMotion | Any | None = None,
        reference_point: Any = (0.0, 0.0, 0.0),
    ) -> None:
        name = str(name)
        self.vertices, self.faces = _check_mesh_arrays(vertices, faces, name)
        self.vertices.flags.writeable = False
        self.faces.flags.writeable = False
        ref = np.asarray(reference_point, dtype=np.float64)
        if ref.shape != (3,) or not np.all(np.isfinite(ref)):
            raise InputError(
                field=f"{name}.reference_point",
                value=reference_point,
                allowed="must be 3 finite numbers [m]",
            )
        super().__init__(name, material, ref)
        self.motion = motion
        #: True after loading a checkpoint whose wall moved on a callable that was not re-attached.
        self.motion_missing = False
        self._static_tris = np.ascontiguousarray(self.vertices[self.faces])

    @property
    def motion(self) -> PrescribedMotion | None:
        """The prescribed motion, or None for a fixed wall. Setting a callable wraps it."""
        return self._motion

    @motion.setter
    def motion(self, value: Any) -> None:
        if value is None or isinstance(value, PrescribedMotion):
            self._motion = value
        elif callable(value):
            self._motion = PrescribedMotion.from_callable(value)
        else:
            raise InputError(
                field=f"{self.name}.motion",
                value=type(value).__name__,
                allowed="must be None, a PrescribedMotion or a callable t -> (position, quaternion)",
            )
        self.motion_missing = False

    @classmethod
    def from_stl(
        cls,
        path: str | os.PathLike[str],
        material: Any,
        *,
        name: str | None = None,
        motion: Any = None,
        reference_point: Any = (0.0, 0.0, 0.0),
        scale: float = 1.0,
        remove_degenerate: bool = False,
    ) -> MeshWall:
        """A wall from an STL file (coordinates times ``scale`` give metres, body frame).

        ``name`` defaults to the file's stem. See :func:`wheelloader.dem.stl.read_stl`.
        """
        from .stl import read_stl

        vertices, faces = read_stl(path, remove_degenerate=remove_degenerate, scale=scale)
        return cls(
            vertices,
            faces,
            material,
            name=name if name is not None else os.path.splitext(os.path.basename(os.fspath(path)))[0],
            motion=motion,
            reference_point=reference_point,
        )

    # ------------------------------------------------------------------ geometry
    @property
    def n_triangles(self) -> int:
        """Number of triangles."""
        return int(self.faces.shape[0])

    @property
    def is_moving(self) -> bool:
        """True if the wall has a prescribed motion."""
        return self._motion is not None

    def pose(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Body-frame pose at time ``t`` [s]: position (3,) [m], unit quaternion (4,) w-x-y-z."""
        if self._motion is None:
            return np.zeros(3), IDENTITY_QUATERNION.copy()
        return self._motion.pose(t)

    def velocity(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Velocity of the body-frame origin (3,) [m/s] and angular velocity (3,) [rad/s], world frame."""
        if self._motion is None:
            return np.zeros(3), np.zeros(3)
        return self._motion.velocity(t)

    def vertices_world(self, t: float) -> np.ndarray:
        """Vertex coordinates at time ``t`` [s] in the world frame, ``(n, 3)`` [m]."""
        if self._motion is None:
            return self.vertices.copy()
        x, q = self._motion.pose(t)
        return transform_points(self.vertices, x, q)

    def triangles_world(self, t: float) -> np.ndarray:
        """Triangles at time ``t`` [s], world frame, ``(m, 3, 3)`` float64 C-contiguous [m]
        (``[k, corner, xyz]``, corners in face order). A fresh array on every call."""
        if self._motion is None:
            return self._static_tris.copy()
        x, q = self._motion.pose(t)
        out = np.empty((self.faces.shape[0], 3, 3))
        transform_triangles(self.vertices, self.faces, x, q, out)
        return out

    def reference_point_world(self, t: float) -> np.ndarray:
        """The torque reference point at time ``t`` [s] in the world frame, ``(3,)`` [m]."""
        if self._motion is None:
            return self.reference_point.copy()
        x, q = self._motion.pose(t)
        return x + quaternion_to_matrix(q) @ self.reference_point

    def point_velocities(self, points: Any, t: float) -> np.ndarray:
        """Velocity [m/s] of the wall's material at world ``points (k, 3)`` [m] at time ``t``:
        ``v + omega x (point - origin)``, ``(k, 3)``."""
        pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
        if self._motion is None:
            return np.zeros_like(pts)
        x, _q = self._motion.pose(t)
        v, w = self._motion.velocity(t)
        return v + np.cross(w, pts - x)

    def bounds(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounding box ``(lo (3,), hi (3,))`` [m] of the wall at time ``t``."""
        vw = self.vertices_world(t)
        return vw.min(axis=0), vw.max(axis=0)

    # ------------------------------------------------------------------ checkpoint
    def to_dict(self) -> dict[str, Any]:
        """Everything needed to rebuild the wall except the material and a callable motion.

        Values are numpy arrays, str, bool or float (HDF5-friendly). ``motion_kind`` is
        ``"none"``, ``"tabulated"`` (table saved under ``motion_times``, ``motion_positions``,
        ``motion_quaternions``) or ``"callable"`` (must be re-attached after loading).
        """
        d: dict[str, Any] = {
            "name": self.name,
            "vertices": np.array(self.vertices),
            "faces": np.array(self.faces),
            "reference_point": self.reference_point.copy(),
            "force": self.force.copy(),
            "torque": self.torque.copy(),
            "history_time": self.history.time,
            "history_force": self.history.force,
            "history_torque": self.history.torque,
            "material_name": str(getattr(self.material, "name", "")),
        }
        if self._motion is None:
            d["motion_kind"] = "callable" if self.motion_missing else "none"
        elif self._motion.is_tabulated:
            d["motion_kind"] = "tabulated"
            arrays = self._motion.to_arrays()
            assert arrays is not None
            for key, val in arrays.items():
                d[f"motion_{key}"] = val
        else:
            d["motion_kind"] = "callable"
        return d

    #: Former name of :meth:`to_dict`, kept for scripts and checkpoints written before.
    state_dict = to_dict

    @classmethod
    def from_dict(cls, d: dict[str, Any], motion: Any = None, *, material: Any = None) -> MeshWall:
        """Rebuild a wall from :meth:`to_dict` output.

        ``motion`` overrides the stored one. A tabulated motion is restored from the table.
        A wall that moved on a callable and gets no ``motion`` here is loaded fixed, with
        ``motion_missing = True`` and a :class:`UserWarning` telling to re-attach it.
        """

        def text(x: Any) -> str:
            return x.decode() if isinstance(x, bytes) else str(x)

        name = text(d["name"])
        kind = text(d.get("motion_kind", "none"))
        missing = False
        if motion is None and kind == "tabulated":
            motion = PrescribedMotion(d["motion_times"], d["motion_positions"], d["motion_quaternions"])
        elif motion is None and kind == "callable":
            warnings.warn(
                f"mesh wall {name!r} moved on a Python callable, which cannot be saved; it is loaded "
                "fixed - re-attach the motion (wall.motion = ...) before continuing",
                UserWarning,
                stacklevel=2,
            )
            missing = True
        wall = cls(
            d["vertices"],
            d["faces"],
            material,
            name=name,
            motion=motion,
            reference_point=d["reference_point"],
        )
        wall.motion_missing = missing
        wall.force[:] = np.asarray(d.get("force", np.zeros(3)), dtype=np.float64)
        wall.torque[:] = np.asarray(d.get("torque", np.zeros(3)), dtype=np.float64)
        ht = np.asarray(d.get("history_time", np.empty(0)), dtype=np.float64)
        hf = np.asarray(d.get("history_force", np.empty((0, 3))), dtype=np.float64).reshape(-1, 3)
        hm = np.asarray(d.get("history_torque", np.empty((0, 3))), dtype=np.float64).reshape(-1, 3)
        wall.history.record(ht, hf, hm)
        return wall

    #: Former name of :meth:`from_dict`.
    from_state_dict = from_dict

    def __repr__(self) -> str:
        kind = "fixed" if self._motion is None else ("tabulated" if self._motion.is_tabulated else "callable")
        return f"MeshWall({self.name!r}, {self.n_triangles} triangles, {kind} motion)"


# ============================================================================ adding walls
# bound as Simulation.add_plane / add_mesh: the first argument is the simulation
def add_plane(
    sim: Simulation,
    point: Any = (0.0, 0.0, 0.0),
    normal: Any = (0.0, 0.0, 1.0),
    material: Material | None = None,
    name: str | None = None,
    reference_point: Any = None,
) -> Plane:
    """Add an infinite plane wall through ``point`` [m]; ``normal`` points to the side the
    particles are on; the sensor torque is taken about ``reference_point`` [m] (default
    ``point``). Returns the :class:`Plane`."""
    if material is None:
        raise InputError(field="material", value=None, allowed="a plane needs a dem.Material")
    sim._material_index(material)
    name = name or f"plane{len(sim.planes)}"
    if any(w.name == name for w in sim.planes + sim.meshes):
        raise InputError(field="name", value=name, allowed="wall names must be unique")
    plane = Plane(point, normal, material, name, reference_point)
    sim.planes.append(plane)
    n = sim._s["uid"].shape[0]
    for name in ("_p_ht", "_p_hr"):
        grown = np.zeros((len(sim.planes), n, 3))
        old = getattr(sim, name)
        if old.shape == (len(sim.planes) - 1, n, 3):
            grown[:-1] = old
        setattr(sim, name, grown)
    sim._resize_walls()
    return plane


def add_mesh(
    sim: Simulation,
    vertices: Any,
    faces: Any,
    material: Material | None = None,
    name: str | None = None,
    motion: Any = None,
    reference_point: Any = (0.0, 0.0, 0.0),
) -> MeshWall:
    """Add a triangle-mesh wall (vertices (n,3) [m] in its body frame, faces (m,3)).

    ``motion``: None (fixed, body frame = world frame), a :class:`PrescribedMotion` or a
    callable ``t -> (position, quaternion)``; ``reference_point`` (body frame [m]) is the
    point about which the sensor torque is taken. Returns the :class:`MeshWall`.
    """
    if material is None:
        raise InputError(field="material", value=None, allowed="a mesh needs a dem.Material")
    sim._material_index(material)
    name = name or f"mesh{len(sim.meshes)}"
    if any(w.name == name for w in sim.walls):
        raise InputError(field="name", value=name, allowed="wall names must be unique")
    wall = MeshWall(vertices, faces, material, name=name, motion=motion, reference_point=reference_point)
    return sim._attach_mesh(wall)
