"""A bucket-in-pile ("shoveling") case for the reference engine LIGGGHTS-PUBLIC 3.8.

Writes, runs and reads back one case: spheres in a box on a ground plane, a rigid triangle
mesh (the bucket) driven along a tabulated pose, the force and torque of the particles on the
mesh. Units: SI throughout (m, s, kg, N, N m, Pa, rad).

What it writes (:func:`write_case`):

* ``data.particles``: ``read_data`` file, ``atom_style granular`` (columns ``id type
  diameter density x y z``; particles are atom type 1, the walls type 2).
* ``bucket.stl``: the mesh as ASCII STL, placed at its pose at ``times[0]``.
* ``in.shovel``: the input script; ``case.json``: what :func:`read_force` needs (time origin,
  step, sample interval).

LIGGGHTS syntax used (LIGGGHTS-PUBLIC documentation, "fix mesh/surface", "fix wall/gran",
"fix move/mesh", "mesh module stress", "gran model hertz", "gran rolling_friction cdt"):

* contact law ``pair_style gran model hertz tangential history rolling_friction cdt`` and the
  same in ``fix wall/gran`` for the ground (``primitive type 2 zplane z0``) and the mesh
  (``mesh n_meshes 1 meshes bucket``); material constants as ``fix property/global``
  (``youngsModulus``/``poissonsRatio peratomtype``, ``coefficientRestitution``,
  ``coefficientFriction``, ``coefficientRollingFriction peratomtypepair 2``);
  ``hard_particles yes`` because LIGGGHTS refuses E > 1e9 Pa (the steel wall) without it.
* ``fix bucket all mesh/surface/stress file bucket.stl type 2 stress on reference_point ...``
  for the total force and torque; ``fix ave/time 1 N N f_bucket[1] .. f_bucket[6] file
  force.txt`` averages them over each sample interval (N steps), like our engine's sensor.
* the motion: LIGGGHTS has no table-driven rigid motion, so the table becomes segments of
  constant velocity (:func:`motion_segments`), one ``run`` each, with ``fix move/mesh mesh
  bucket linear vx vy vz`` and then ``fix move/mesh mesh bucket rotate origin <pin at the
  segment start> axis ax ay az period P``, unfixed in reverse order after the run.

Two behaviours of LIGGGHTS 3.8 (the Debian build of LIGGGHTS-PUBLIC 3.8.0) this relies on,
both checked against the binary (see ``tests/shovel/test_liggghts_export.py``):

* Superposed ``move/mesh`` fixes do not commute. With ``linear`` defined BEFORE ``rotate``
  the mesh rotates about the rotation origin carried along by the translation, i.e. about
  the moving pin: a rigid motion that ends exactly on the next table pose. With ``rotate``
  defined first the origin stays fixed in space while the mesh translates, and every point
  ends off by ``(R(theta) - I) d`` (d = the segment's translation), at most
  ``2 sin(theta/2) |d|`` per segment; this module never writes that order.
* The stress fix's ``reference_point`` moves and turns with the mesh under ``move/mesh``
  (it is a mesh property), so giving the pin's position at ``times[0]`` yields the torque
  about the moving pin directly; no ``r x F`` correction is needed.

Pose accuracy: at every kept knot the pose is the table's (exact in exact arithmetic; the
knot time is rounded to the step grid, a shift of at most ``dt/2``, hence a pose error of at
most ``(|v| + |omega| r_max) dt / 2``). Between knots the path is the knots' piecewise
linear/uniform-rotation interpolant (:func:`segment_pose`), which differs from a smooth
interpolant of the same table by at most ``h^2/8 max|x''|`` (h the knot spacing); give our
engine :func:`segment_pose` (``PrescribedMotion.from_callable``) to follow the same path.

LIGGGHTS-PUBLIC has no rigid multi-sphere clumps (``fix multisphere`` is in the commercial
LIGGGHTS-PREMIUM only): the particles here are plain spheres.

Rolling friction is LIGGGHTS' ``cdt`` (constant directional torque, Ai et al., Powder
Technol. 206 (2011) 269, model A): ``tau = mu_r k_n d_n R* w_rel/|w_rel|`` with the
effective radius ``R*``. EDEM's "standard" model uses each particle's own radius, so for
equal spheres (``R* = R/2``) an EDEM coefficient maps by ``mu_cdt = 2 mu_std``
(:func:`cdt_from_edem_standard`); against a wall ``R* = R_i`` and the coefficient carries
over unchanged (``/work/shared/REFERENCES.md``, "Rolling friction").
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from wheelloader.constants import GRAVITY
from wheelloader.dem.motion import normalize_quaternions, quaternion_to_matrix
from wheelloader.errors import InputError, SimulationError

__all__ = [
    "LiggghtsCase",
    "MotionSegment",
    "motion_segments",
    "segment_pose",
    "segment_velocity",
    "cdt_from_edem_standard",
    "write_case",
    "run_case",
    "read_force",
    "INSTALL_HINT",
]

#: How to get the reference engine on Debian/Ubuntu.
INSTALL_HINT = "apt-get install -y liggghts openmpi-bin"

#: Rotations smaller than this over a segment [rad] are written as pure translations.
MIN_SEGMENT_ANGLE = 1e-12


# ============================================================================ small math
def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of w-x-y-z quaternions (rotation ``b`` first, then ``a``)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def _qconj(q: np.ndarray) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]])


def _axis_angle(q: np.ndarray) -> tuple[np.ndarray, float]:
    """Unit axis (3,) and angle [rad] in [0, pi] of a unit w-x-y-z quaternion."""
    if q[0] < 0.0:
        q = -q
    s = float(np.linalg.norm(q[1:]))
    angle = 2.0 * math.atan2(s, float(q[0]))
    if s < 1e-300:
        return np.array([0.0, 1.0, 0.0]), 0.0
    return q[1:] / s, angle


def _quat_axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    h = 0.5 * angle
    return np.concatenate([[math.cos(h)], math.sin(h) * np.asarray(axis, dtype=np.float64)])


def cdt_from_edem_standard(mu_std: float, *, wall: bool = False) -> float:
    """LIGGGHTS ``cdt`` rolling friction [1] equivalent to an EDEM "standard" coefficient.

    For two equal spheres ``R* = R/2``, so ``mu_cdt = 2 mu_std``; against a wall ``R* = R``
    and ``mu_cdt = mu_std`` (``wall=True``). Unequal spheres have no exact map (the standard
    model gives the two spheres different torques). Source: REFERENCES.md, "Rolling friction";
    Ai et al., Powder Technol. 206 (2011) 269.
    """
    return float(mu_std) if wall else 2.0 * float(mu_std)


# ============================================================================ the case
def _array(name: str, value: Any, shape: tuple[int | None, ...]) -> np.ndarray:
    a = np.array(value, dtype=np.float64)
    if a.ndim != len(shape) or any(s is not None and a.shape[i] != s for i, s in enumerate(shape)):
        raise InputError(field=name, value=a.shape, allowed=f"must have shape {shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(field=name, value="non-finite entries", allowed="must be finite")
    a.flags.writeable = False
    return a


def _positive(name: str, value: Any, unit: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(field=name, value=value, allowed=f"must be finite and > 0 {unit}")
    return v


@dataclass(frozen=True, eq=False)
class LiggghtsCase:
    """One bucket-in-pile case, as LIGGGHTS will run it. SI units.

    Particles (plain spheres; LIGGGHTS-PUBLIC has no rigid multi-sphere clumps):
    ``positions (n, 3)`` [m], ``radii (n,)`` [m], ``density`` [kg/m^3],
    ``particle_youngs_modulus`` [Pa], ``particle_poisson_ratio`` [1].
    Wall (ground and bucket, one material, e.g. steel): ``wall_youngs_modulus`` [Pa],
    ``wall_poisson_ratio`` [1]. Contact coefficients [1], particle-particle (``_pp``) and
    particle-wall (``_pw``): ``restitution_*`` in (0, 1], ``friction_*`` (static, Coulomb),
    ``rolling_friction_*`` in LIGGGHTS' ``cdt`` convention (lever arm R*; an EDEM
    "standard" coefficient maps by ``mu_cdt = 2 mu_std`` for equal spheres and unchanged
    against a wall: :func:`cdt_from_edem_standard`).
    Domain: ``box_lo``, ``box_hi`` (3,) [m], ``periodic`` (3 bools); the mesh must stay inside
    the box along its whole path. ``ground_z`` [m]: height of the ground plane (a
    ``wall/gran`` primitive ``zplane``; None for none).
    Bucket: ``mesh_vertices (k, 3)`` [m] in the body frame, ``mesh_faces (m, 3)`` (0-based),
    ``motion_times (T,)`` [s], ``motion_positions (T, 3)`` [m] of the body origin,
    ``motion_quaternions (T, 4)`` w-x-y-z body -> world (any axis; a general axis per
    segment), ``reference_point`` (3,) [m] in the body frame: the torque is taken about this
    point as it moves (the hinge pin).
    Run: ``dt`` [s]; ``sample_interval`` [s] of the force output (rounded to whole steps;
    each sample is the mean over its interval); ``gravity`` (3,) [m/s^2]; ``skin`` [m] of
    the neighbour lists (default 0.4 x the smallest radius); ``thermo_every`` [steps].
    """

    positions: Any
    radii: Any
    density: float
    particle_youngs_modulus: float
    particle_poisson_ratio: float
    wall_youngs_modulus: float
    wall_poisson_ratio: float
    restitution_pp: float
    restitution_pw: float
    friction_pp: float
    friction_pw: float
    rolling_friction_pp: float
    rolling_friction_pw: float
    box_lo: Any
    box_hi: Any
    periodic: Any
    ground_z: float | None
    mesh_vertices: Any
    mesh_faces: Any
    motion_times: Any
    motion_positions: Any
    motion_quaternions: Any
    reference_point: Any
    dt: float
    sample_interval: float
    gravity: Any = (0.0, 0.0, -GRAVITY)
    skin: float | None = None
    thermo_every: int = 1000
    back_wall_x: float | None = None
    _segments: tuple[MotionSegment, ...] = field(default=(), init=False, repr=False)

    def __post_init__(self) -> None:
        s = object.__setattr__
        pos = _array("positions", self.positions, (None, 3))
        n = pos.shape[0]
        if n < 1:
            raise InputError(field="positions", value=pos.shape, allowed="needs at least one particle")
        rad = _array("radii", np.broadcast_to(np.asarray(self.radii, dtype=np.float64), (n,)), (n,))
        if np.any(rad <= 0.0):
            raise InputError(field="radii", value=float(rad.min()), allowed="must be > 0 m")
        s(self, "positions", pos)
        s(self, "radii", rad)
        s(self, "density", _positive("density", self.density, "kg/m^3"))
        for name in ("particle_youngs_modulus", "wall_youngs_modulus"):
            s(self, name, _positive(name, getattr(self, name), "Pa"))
        for name in ("particle_poisson_ratio", "wall_poisson_ratio"):
            v = float(getattr(self, name))
            if not -1.0 < v < 0.5:
                raise InputError(field=name, value=v, allowed="must be in (-1, 0.5)")
            s(self, name, v)
        for name in ("restitution_pp", "restitution_pw"):
            v = float(getattr(self, name))
            if not 0.0 < v <= 1.0:
                raise InputError(field=name, value=v, allowed="must be in (0, 1]")
            s(self, name, v)
        for name in ("friction_pp", "friction_pw", "rolling_friction_pp", "rolling_friction_pw"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v >= 0.0):
                raise InputError(field=name, value=v, allowed="must be finite and >= 0")
            s(self, name, v)
        lo, hi = _array("box_lo", self.box_lo, (3,)), _array("box_hi", self.box_hi, (3,))
        if np.any(hi <= lo):
            raise InputError(field="box_hi", value=hi.tolist(), allowed=f"must exceed box_lo = {lo.tolist()}")
        s(self, "box_lo", lo)
        s(self, "box_hi", hi)
        per = tuple(bool(p) for p in np.broadcast_to(np.asarray(self.periodic, dtype=bool), (3,)))
        s(self, "periodic", per)
        if self.ground_z is not None:
            gz = float(self.ground_z)
            if not lo[2] <= gz < hi[2]:
                raise InputError(field="ground_z", value=gz, allowed=f"must lie in [{lo[2]}, {hi[2]}) m")
            s(self, "ground_z", gz)
        verts = _array("mesh_vertices", self.mesh_vertices, (None, 3))
        faces = np.array(self.mesh_faces, dtype=np.int64)
        if faces.ndim != 2 or faces.shape[1] != 3 or faces.shape[0] < 1:
            raise InputError(field="mesh_faces", value=faces.shape, allowed="must have shape (m, 3), m >= 1")
        if faces.min() < 0 or faces.max() >= verts.shape[0]:
            raise InputError(field="mesh_faces", value=int(faces.max()), allowed="indices must be in [0, k)")
        faces.flags.writeable = False
        s(self, "mesh_vertices", verts)
        s(self, "mesh_faces", faces)
        t = _array("motion_times", self.motion_times, (None,))
        if t.size < 2 or np.any(np.diff(t) <= 0.0):
            raise InputError(
                field="motion_times", value=t.size, allowed="needs >= 2 strictly increasing times [s]"
            )
        s(self, "motion_times", t)
        s(self, "motion_positions", _array("motion_positions", self.motion_positions, (t.size, 3)))
        q = normalize_quaternions(_array("motion_quaternions", self.motion_quaternions, (t.size, 4)))
        q.flags.writeable = False
        s(self, "motion_quaternions", q)
        s(self, "reference_point", _array("reference_point", self.reference_point, (3,)))
        s(self, "dt", _positive("dt", self.dt, "s"))
        s(self, "sample_interval", _positive("sample_interval", self.sample_interval, "s"))
        if self.sample_every < 1:
            raise InputError(
                field="sample_interval", value=self.sample_interval, allowed=f"must be >= dt = {self.dt} s"
            )
        s(self, "gravity", _array("gravity", self.gravity, (3,)))
        if self.skin is not None:
            s(self, "skin", _positive("skin", self.skin, "m"))
        if int(self.thermo_every) < 1:
            raise InputError(field="thermo_every", value=self.thermo_every, allowed="must be >= 1 step")
        s(self, "thermo_every", int(self.thermo_every))
        s(self, "_segments", tuple(_build_segments(self)))
        if not self._segments:
            raise InputError(
                field="motion_times", value=t.tolist(), allowed=f"must span >= one step dt = {self.dt} s"
            )

    # ------------------------------------------------------------------ derived
    @property
    def n_particles(self) -> int:
        """Number of spheres."""
        return int(self.positions.shape[0])

    @property
    def particle_shear_modulus(self) -> float:
        """Shear modulus of the particles [Pa], ``E / (2 (1 + nu))``."""
        return self.particle_youngs_modulus / (2.0 * (1.0 + self.particle_poisson_ratio))

    @property
    def wall_shear_modulus(self) -> float:
        """Shear modulus of the wall [Pa], ``E / (2 (1 + nu))``."""
        return self.wall_youngs_modulus / (2.0 * (1.0 + self.wall_poisson_ratio))

    @property
    def sample_every(self) -> int:
        """Steps per force sample (``sample_interval / dt``, rounded)."""
        return int(round(self.sample_interval / self.dt))

    @property
    def total_steps(self) -> int:
        """Steps from ``times[0]`` to the last kept knot."""
        return sum(seg.steps for seg in self._segments)

    @property
    def skin_m(self) -> float:
        """Neighbour-list skin [m]: ``skin`` or 0.4 x the smallest radius."""
        return float(self.skin) if self.skin is not None else 0.4 * float(self.radii.min())

    def pin_world(self, k: int) -> np.ndarray:
        """World position (3,) [m] of the reference point at table knot ``k``."""
        r = quaternion_to_matrix(self.motion_quaternions[k])
        return self.motion_positions[k] + r @ self.reference_point


# ============================================================================ motion
@dataclass(frozen=True, eq=False)
class MotionSegment:
    """One constant-velocity piece of the bucket path (one LIGGGHTS ``run``). SI units.

    From step ``start_step`` for ``steps`` steps (``duration = steps dt`` [s]) the pin moves
    with ``velocity`` (3,) [m/s] from ``origin`` (3,) [m] (its world position at the start)
    while the body turns by ``angle`` [rad] about the unit ``axis`` (3,) (world frame)
    through the moving pin; ``q_start`` (4,) is the orientation at the start (w-x-y-z).
    """

    start_step: int
    steps: int
    duration: float
    velocity: np.ndarray
    origin: np.ndarray
    axis: np.ndarray
    angle: float
    q_start: np.ndarray

    @property
    def rotates(self) -> bool:
        """True if the segment has a rotation (a ``rotate`` fix)."""
        return self.angle > MIN_SEGMENT_ANGLE

    @property
    def period(self) -> float:
        """LIGGGHTS ``rotate ... period`` [s]: ``2 pi duration / angle`` (inf if no rotation)."""
        return 2.0 * math.pi * self.duration / self.angle if self.rotates else math.inf

    @property
    def omega(self) -> np.ndarray:
        """Angular velocity (3,) [rad/s], world frame."""
        return self.axis * (self.angle / self.duration)


def _build_segments(case: LiggghtsCase) -> list[MotionSegment]:
    t, dt = case.motion_times, case.dt
    steps = np.rint((t - t[0]) / dt).astype(np.int64)
    # knots that land on the same step as their predecessor are dropped (the last knot wins)
    keep = [0]
    for k in range(1, t.size):
        if steps[k] > steps[keep[-1]]:
            keep.append(k)
        elif k == t.size - 1 and len(keep) > 1:
            keep[-1] = k
    segs: list[MotionSegment] = []
    for a, b in zip(keep[:-1], keep[1:], strict=True):
        n = int(steps[b] - steps[a])
        duration = n * dt
        qa, qb = case.motion_quaternions[a], case.motion_quaternions[b]
        axis, angle = _axis_angle(_qmul(qb, _qconj(qa)))
        pa, pb = case.pin_world(a), case.pin_world(b)
        segs.append(
            MotionSegment(
                start_step=int(steps[a]),
                steps=n,
                duration=duration,
                velocity=(pb - pa) / duration,
                origin=pa,
                axis=axis,
                angle=angle,
                q_start=qa.copy(),
            )
        )
    return segs


def motion_segments(case: LiggghtsCase) -> list[MotionSegment]:
    """The constant-velocity segments that :func:`write_case` turns into ``fix move/mesh``.

    Each segment joins two table knots whose times, rounded to the step grid, differ (knots
    closer than one step are dropped). Over a segment the pin moves uniformly from its
    position at one knot to the next, and the body turns uniformly about the fixed world
    axis of the relative rotation ``q_b q_a^-1`` (the shorter way, angle <= pi), so each
    segment ends exactly on the next knot's pose.
    """
    return list(case._segments)


def segment_pose(case: LiggghtsCase, t: float) -> tuple[np.ndarray, np.ndarray]:
    """The pose LIGGGHTS follows at time ``t`` [s]: body origin (3,) [m] and quaternion (4,)
    w-x-y-z. Held at the ends outside the segments. Usable as our engine's motion via
    ``PrescribedMotion.from_callable(lambda t: segment_pose(case, t))``."""
    segs = case._segments
    tau = (float(t) - float(case.motion_times[0])) / case.dt  # in steps
    if tau <= 0.0:
        seg, frac = segs[0], 0.0
    elif tau >= segs[-1].start_step + segs[-1].steps:
        seg, frac = segs[-1], 1.0
    else:
        starts = np.array([sg.start_step for sg in segs])
        seg = segs[int(np.searchsorted(starts, tau, side="right")) - 1]
        frac = (tau - seg.start_step) / seg.steps
    q = _qmul(_quat_axis_angle(seg.axis, seg.angle * frac), seg.q_start)
    pin = seg.origin + seg.velocity * (frac * seg.duration)
    return pin - quaternion_to_matrix(q) @ case.reference_point, q


def segment_velocity(case: LiggghtsCase, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Velocity (3,) [m/s] of the body origin and angular velocity (3,) [rad/s] (world frame)
    on the path of :func:`segment_pose` at time ``t`` [s] (the segment that starts at ``t``
    on a knot; zero outside the segments)."""
    segs = case._segments
    tau = (float(t) - float(case.motion_times[0])) / case.dt
    if tau < 0.0 or tau >= segs[-1].start_step + segs[-1].steps:
        return np.zeros(3), np.zeros(3)
    starts = np.array([sg.start_step for sg in segs])
    seg = segs[int(np.searchsorted(starts, tau, side="right")) - 1]
    x, q = segment_pose(case, t)
    pin = x + quaternion_to_matrix(q) @ case.reference_point
    w = seg.omega
    return seg.velocity + np.cross(w, x - pin), w


# ============================================================================ writing
def _g(x: float) -> str:
    return repr(float(x))


def _write_stl(path: Path, tris: np.ndarray) -> None:
    lines = ["solid bucket"]
    for a, b, c in tris:
        n = np.cross(b - a, c - a)
        norm = float(np.linalg.norm(n))
        n = n / norm if norm > 0.0 else n
        lines.append(f"facet normal {n[0]:.9e} {n[1]:.9e} {n[2]:.9e}")
        lines.append("outer loop")
        for v in (a, b, c):
            lines.append(f"vertex {v[0]:.15e} {v[1]:.15e} {v[2]:.15e}")
        lines.append("endloop")
        lines.append("endfacet")
    lines.append("endsolid bucket")
    path.write_text("\n".join(lines) + "\n")


def _pair(pp: float, pw: float) -> str:
    # peratomtypepair 2: (1,1) (1,2) (2,1) (2,2); wall-wall never touches, give it pw
    return f"2 {_g(pp)} {_g(pw)} {_g(pw)} {_g(pw)}"


def _write_particles(case: LiggghtsCase, path: Path) -> None:
    """The ``read_data`` file: the box and one granular atom per sphere (type 1, diameter and
    density), positions on periodic axes wrapped into the box."""
    lo, hi = case.box_lo, case.box_hi
    pos = case.positions.copy()
    for a in range(3):
        if case.periodic[a]:
            pos[:, a] = lo[a] + np.mod(pos[:, a] - lo[a], hi[a] - lo[a])
    rows = [
        "LIGGGHTS data file: bucket-in-pile case written by wheelloader.shovel.liggghts (SI units)",
        "",
        f"{case.n_particles} atoms",
        "2 atom types",
        "",
        f"{_g(lo[0])} {_g(hi[0])} xlo xhi",
        f"{_g(lo[1])} {_g(hi[1])} ylo yhi",
        f"{_g(lo[2])} {_g(hi[2])} zlo zhi",
        "",
        "Atoms",
        "",
    ]
    diam = 2.0 * case.radii
    rows += [
        f"{i + 1} 1 {_g(diam[i])} {_g(case.density)} {_g(pos[i, 0])} {_g(pos[i, 1])} {_g(pos[i, 2])}"
        for i in range(case.n_particles)
    ]
    path.write_text("\n".join(rows) + "\n")


def _script_setup(case: LiggghtsCase, pin0: np.ndarray) -> list[str]:
    """The input script up to the motion: box, materials, contact law, walls, the bucket's
    stress fix with its reference point ``pin0`` [m], the force output and the thermo lines."""
    segs = case._segments
    g = float(np.linalg.norm(case.gravity))
    boundary = " ".join("p" if p else "f" for p in case.periodic)
    n_out = case.sample_every
    total = case.total_steps
    contact = "model hertz tangential history rolling_friction cdt"
    s = [
        "# bucket-in-pile case, written by wheelloader.shovel.liggghts (LIGGGHTS-PUBLIC 3.8, SI units)",
        f"# {case.n_particles} spheres, {len(segs)} motion segments, {total} steps of {_g(case.dt)} s",
        "atom_style      granular",
        "atom_modify     map array",
        f"boundary        {boundary}",
        "newton          off",
        "communicate     single vel yes",
        "units           si",
        "hard_particles  yes",
        "read_data       data.particles",
        f"neighbor        {_g(case.skin_m)} bin",
        "neigh_modify    delay 0",
        "",
        "# materials: type 1 particles, type 2 walls (ground and bucket)",
        f"fix m1 all property/global youngsModulus peratomtype {_g(case.particle_youngs_modulus)} "
        f"{_g(case.wall_youngs_modulus)}",
        f"fix m2 all property/global poissonsRatio peratomtype {_g(case.particle_poisson_ratio)} "
        f"{_g(case.wall_poisson_ratio)}",
        "fix m3 all property/global coefficientRestitution peratomtypepair "
        f"{_pair(case.restitution_pp, case.restitution_pw)}",
        "fix m4 all property/global coefficientFriction peratomtypepair "
        f"{_pair(case.friction_pp, case.friction_pw)}",
        "fix m5 all property/global coefficientRollingFriction peratomtypepair "
        f"{_pair(case.rolling_friction_pp, case.rolling_friction_pw)}",
        "",
        f"pair_style      gran {contact}",
        "pair_coeff      * *",
        f"timestep        {_g(case.dt)}",
    ]
    if g > 0.0:
        gv = case.gravity / g
        s.append(f"fix gravi all gravity {_g(g)} vector {_g(gv[0])} {_g(gv[1])} {_g(gv[2])}")
    if case.ground_z is not None:
        s.append(f"fix ground all wall/gran {contact} primitive type 2 zplane {_g(case.ground_z)}")
    if case.back_wall_x is not None:
        s.append(f"fix backwall all wall/gran {contact} primitive type 2 xplane {_g(case.back_wall_x)}")
    s += [
        "",
        "# the bucket; the stress fix's reference point moves with the mesh (the pin)",
        "fix bucket all mesh/surface/stress file bucket.stl type 2 stress on "
        f"reference_point {_g(pin0[0])} {_g(pin0[1])} {_g(pin0[2])}",
        f"fix wbucket all wall/gran {contact} mesh n_meshes 1 meshes bucket",
        "fix integr all nve/sphere",
        "",
        "# force [N] and torque about the pin [N m] of the particles on the bucket, mean per sample",
        f"fix fout all ave/time 1 {n_out} {n_out} f_bucket[1] f_bucket[2] f_bucket[3] "
        "f_bucket[4] f_bucket[5] f_bucket[6] file force.txt",
        f"dump dmesh all mesh/stl {max(total, 1)} mesh_*.stl",
        "thermo_style    custom step atoms ke cpu",
        f"thermo          {case.thermo_every}",
        "thermo_modify   lost ignore norm no",
        "",
    ]
    return s


def _script_motion(case: LiggghtsCase) -> list[str]:
    """One ``run`` per motion segment: ``linear`` fixed before ``rotate`` (the module docstring
    says why), both unfixed after the run."""
    s: list[str] = []
    for k, seg in enumerate(case._segments):
        t_a = float(case.motion_times[0]) + seg.start_step * case.dt
        v, o, ax = seg.velocity, seg.origin, seg.axis
        s.append(f"# segment {k}: t = {_g(t_a)} .. {_g(t_a + seg.duration)} s, turn {_g(seg.angle)} rad")
        s.append(f"fix mv_lin all move/mesh mesh bucket linear {_g(v[0])} {_g(v[1])} {_g(v[2])}")
        if seg.rotates:
            s.append(
                f"fix mv_rot all move/mesh mesh bucket rotate origin {_g(o[0])} {_g(o[1])} {_g(o[2])} "
                f"axis {_g(ax[0])} {_g(ax[1])} {_g(ax[2])} period {_g(seg.period)}"
            )
        s.append(f"run {seg.steps}")
        if seg.rotates:
            s.append("unfix mv_rot")
        s.append("unfix mv_lin")
    return s


def write_case(case: LiggghtsCase, directory: str | os.PathLike[str]) -> Path:
    """Write ``data.particles``, ``bucket.stl``, ``in.shovel`` and ``case.json`` into
    ``directory`` (created if needed) and return the path of ``in.shovel``.

    Positions on periodic axes are wrapped into the box. The mesh is written at its pose at
    ``motion_times[0]``; the script moves it segment by segment (:func:`motion_segments`),
    ``linear`` defined before ``rotate`` (see the module docstring), and averages the force
    [N] and torque [N m] of the particles on the mesh over each sample interval into
    ``force.txt``. A final ``dump mesh/stl`` writes the mesh at the first and the last step
    (``mesh_<step>.stl``) so that the end pose can be checked.
    """
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    _write_particles(case, d / "data.particles")
    # mesh at its first pose
    r0 = quaternion_to_matrix(case.motion_quaternions[0])
    world = case.motion_positions[0] + case.mesh_vertices @ r0.T
    _write_stl(d / "bucket.stl", world[case.mesh_faces])
    pin0 = case.pin_world(0)
    script = _script_setup(case, pin0) + _script_motion(case)
    (d / "in.shovel").write_text("\n".join(script) + "\n")
    meta = {
        "t0_s": float(case.motion_times[0]),
        "dt_s": case.dt,
        "sample_every_steps": case.sample_every,
        "total_steps": case.total_steps,
        "n_particles": case.n_particles,
        "segments": len(case._segments),
        "reference_point_world_t0_m": pin0.tolist(),
    }
    (d / "case.json").write_text(json.dumps(meta, indent=1) + "\n")
    return d / "in.shovel"


# ============================================================================ running
def run_case(
    directory: str | os.PathLike[str],
    ranks: int = 2,
    liggghts: str = "liggghts",
    timeout: float | None = None,
    *,
    check: bool = True,
) -> subprocess.CompletedProcess[str]:
    """Run ``in.shovel`` in ``directory``: ``mpirun --allow-run-as-root -np ranks liggghts
    -in in.shovel -log log.liggghts`` (``ranks = 1``: ``liggghts`` alone). ``timeout`` [s].

    Raises :class:`~wheelloader.errors.InputError` if ``liggghts`` (or ``mpirun``) is not on
    the PATH (install: ``apt-get install -y liggghts openmpi-bin``), and
    :class:`~wheelloader.errors.SimulationError` with the end of the output if LIGGGHTS fails
    and ``check`` is true. Returns the completed process (stdout and stderr as text).
    """
    d = Path(directory)
    if not (d / "in.shovel").is_file():
        raise InputError(field="directory", value=str(d), allowed="must hold in.shovel (see write_case)")
    if int(ranks) < 1:
        raise InputError(field="ranks", value=ranks, allowed="must be >= 1")
    exe = shutil.which(liggghts)
    if exe is None:
        raise InputError(
            field="liggghts",
            value=liggghts,
            allowed=f"must be an executable on the PATH; install it with `{INSTALL_HINT}`",
        )
    cmd = [exe, "-in", "in.shovel", "-log", "log.liggghts"]
    if int(ranks) > 1:
        mpirun = shutil.which("mpirun")
        if mpirun is None:
            raise InputError(
                field="mpirun",
                value="mpirun",
                allowed=f"must be on the PATH for ranks > 1; install it with `{INSTALL_HINT}`",
            )
        cmd = [mpirun, "--allow-run-as-root", "-np", str(int(ranks)), *cmd]
    res = subprocess.run(cmd, cwd=d, capture_output=True, text=True, timeout=timeout)
    if check and (res.returncode != 0 or "ERROR" in res.stdout):
        tail = "\n".join((res.stdout + res.stderr).strip().splitlines()[-15:])
        raise SimulationError(f"LIGGGHTS failed in {d} (exit code {res.returncode}):\n{tail}")
    return res


# ============================================================================ reading
def _read_loop_times(log: Path) -> tuple[float, int, int]:
    """Sum of "Loop time of T on P procs for S steps with N atoms" over all runs: total
    loop time [s], particle-steps (sum of S N), last atom count."""
    loop, psteps, atoms = 0.0, 0, 0
    for line in log.read_text().splitlines():
        if line.startswith("Loop time of"):
            w = line.split()
            loop += float(w[3])
            steps = int(w[w.index("steps") - 1])
            k = next(i for i, x in enumerate(w) if x.startswith("atoms"))
            atoms = int(w[k - 1])
            psteps += steps * atoms
    return loop, psteps, atoms


def read_force(directory: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a finished run: the bucket load and LIGGGHTS' timing. SI units.

    Returns ``time_s (k,)`` (end of each sample interval), ``force_N (k, 3)`` (mean force of
    the particles ON the mesh over the interval, world frame), ``torque_Nm (k, 3)`` (mean
    torque about the moving pin), ``loop_time_s`` (sum of LIGGGHTS' "Loop time" over all
    runs), ``atoms`` (atom count of the last run), ``particle_steps`` (sum of steps x atoms)
    and ``particle_steps_per_s``.
    """
    d = Path(directory)
    meta = json.loads((d / "case.json").read_text())
    text = (d / "force.txt").read_text().splitlines()
    rows = [ln.split() for ln in text if ln.strip() and not ln.startswith("#")]
    data = np.array(rows, dtype=np.float64).reshape(-1, 7)
    loop, psteps, atoms = _read_loop_times(d / "log.liggghts")
    return {
        "time_s": meta["t0_s"] + data[:, 0] * meta["dt_s"],
        "force_N": data[:, 1:4].copy(),
        "torque_Nm": data[:, 4:7].copy(),
        "loop_time_s": loop,
        "atoms": atoms,
        "particle_steps": psteps,
        "particle_steps_per_s": psteps / loop if loop > 0.0 else math.nan,
    }
