"""The bucket on a loader's path: trajectories (measured or the standard pass), the bucket
mesh for the DEM (slice or full width) and its pose in the pile's world frame.

World frame as in :mod:`wheelloader.shovel.pile`: ``x`` forward, ``y`` left, ``z`` up, ground
at ``z = 0``, the pile's toe at ``x = 0``. The machine frame of
:mod:`wheelloader.bucket.machine` stands on the ground and travels along ``x``: the bucket's
hinge pin is at ``(start_x + travel + hinge_x, 0, hinge_z + z_shift)`` where ``start_x`` puts
the cutting edge ``gap`` in front of the toe at the start and ``z_shift`` puts the cutting
edge ``edge_height`` above the ground in the first pose (the plate below the edge then lies
under the ground plane, as a real bucket's edge rides on the ground) (a rigid front frame on level
ground: no tyre deflection or pitch).

Standard pass (S1, the paper's "straight insertion then crowd"): boom lowest, bucket floor
level on the ground; drive in at ``speed`` until the cutting edge is ``insertion_depth`` into
the pile (the empirical model's L = k L1, PAPER Eq. 2); stop; crowd (tilt back) at the tilt
cylinder's speed to its full stroke while lifting at the lift cylinder's speed; hold.
Speed changes are ramped over ``ramp_time`` so the pose is smooth (no velocity jumps that a
cubic pose spline would ring on). Units: SI throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..results import Result

__all__ = [
    "Trajectory",
    "PassSpec",
    "standard_pass",
    "read_trajectory",
    "BucketPath",
    "bucket_path",
    "slice_mesh",
    "full_mesh",
    "payload_polygon",
    "plate_section",
]


@dataclass(frozen=True)
class Trajectory(Result):
    """Vehicle travel and cylinder strokes over time: ``time`` [s], ``travel`` [m] (vehicle
    along x from its start), ``lift_stroke`` and ``tilt_stroke`` [m]; ``source`` names where
    it came from (a CSV path or ``standard pass``)."""

    time: np.ndarray
    travel: np.ndarray
    lift_stroke: np.ndarray
    tilt_stroke: np.ndarray
    source: str = "standard pass"

    _dict_exclude = ("time", "travel", "lift_stroke", "tilt_stroke")

    @property
    def duration(self) -> float:
        """Length of the trajectory [s]."""
        return float(self.time[-1] - self.time[0])

    def at(self, t: Any) -> dict[str, np.ndarray]:
        """Travel and strokes [m] linearly interpolated at times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        return {
            k: np.interp(t, self.time, getattr(self, k)) for k in ("travel", "lift_stroke", "tilt_stroke")
        }


@dataclass(frozen=True)
class PassSpec:
    """Settings of the standard S1 pass (SI units).

    ``speed`` [m/s] vehicle speed while driving in (loaders enter the pile at 2-4 km/h);
    ``insertion_depth`` [m] of the cutting edge into the pile (None: k L1 with the empirical
    model's k = 1.013, the paper's 5 t calibration); ``rack_back_time`` [s] and
    ``raise_time`` [s]: full tilt and lift strokes at the cylinders' rated speeds (designed
    values typical of 3-35 t loaders: the machine files carry no rated speeds);
    ``lift_during_crowd`` [s] how long the boom lifts while the bucket crowds;
    ``hold_time`` [s] at the end; ``gap`` [m] between cutting edge and toe at the start;
    ``edge_height`` [m] of the cutting edge above the ground (None: 0.3 x the smallest sphere
    radius); ``ramp_time`` [s] of every speed change.
    """

    speed: float = 0.6
    insertion_depth: float | None = None
    rack_back_time: float = 2.0
    raise_time: float = 6.0
    lift_during_crowd: float = 1.5
    hold_time: float = 0.3
    gap: float = 0.05
    edge_height: float | None = None
    ramp_time: float = 0.1
    k_insertion: float = 1.013

    def depth(self, machine: Any) -> float:
        """The insertion depth [m]: ``insertion_depth``, or k L1 of ``machine`` without one."""
        if self.insertion_depth is not None:
            return self.insertion_depth
        return self.k_insertion * machine.bucket_depth

    def drive_time(self, machine: Any) -> float:
        """Time [s] of the drive-in over ``gap`` + :meth:`depth` (a trapezoid of speed with
        ramps r covers v (T - r))."""
        return (self.gap + self.depth(machine)) / self.speed + self.ramp_time

    def __post_init__(self) -> None:
        for name in ("speed", "rack_back_time", "raise_time", "ramp_time"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InputError(field=f"pass.{name}", value=v, allowed="must be finite and > 0")
        for name in ("lift_during_crowd", "hold_time", "gap"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise InputError(field=f"pass.{name}", value=v, allowed="must be finite and >= 0")
        if self.insertion_depth is not None and not (
            math.isfinite(self.insertion_depth) and self.insertion_depth > 0
        ):
            raise InputError(
                field="pass.insertion_depth", value=self.insertion_depth, allowed="must be finite and > 0 m"
            )
        if self.speed > 3.0:
            raise InputError(
                field="pass.speed",
                value=self.speed,
                allowed="at most 3 m/s (a loader drives into a pile at 0.3-1.2 m/s)",
            )


def _ramped_profile(t: np.ndarray, segments: list[tuple[float, float, float]], ramp: float) -> np.ndarray:
    """Position from a speed that is ``v`` on each ``(t0, t1, v)`` segment (0 elsewhere),
    each switch ramped linearly over ``ramp`` [s]; integrated by the trapezoidal rule."""
    v = np.zeros_like(t)
    for t0, t1, speed in segments:
        up = np.clip((t - t0) / ramp, 0.0, 1.0)
        down = np.clip((t1 - t) / ramp, 0.0, 1.0)
        v += speed * np.minimum(up, down)
    return np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])


def standard_pass(machine: Any, spec: PassSpec | None = None, *, sample_rate: float = 200.0) -> Trajectory:
    """The S1 pass of ``machine`` (see the module doc), sampled at ``sample_rate`` [Hz].

    The travel covers ``gap + insertion_depth`` (the cutting edge starts ``gap`` in front of
    the toe); the ramps are compensated so the distance is exact.
    """
    spec = spec or PassSpec()
    lift0, tilt0 = machine.dig_strokes
    lift_max, tilt_max = machine.linkage.stroke_limits
    r = spec.ramp_time
    t_drive = spec.drive_time(machine)
    tilt_speed = tilt_max / spec.rack_back_time
    lift_speed = lift_max / spec.raise_time
    t_crowd = (tilt_max - tilt0) / tilt_speed + r
    t_lift = min(spec.lift_during_crowd, t_crowd) if spec.lift_during_crowd > 0 else 0.0
    total = t_drive + t_crowd + spec.hold_time
    n = int(math.ceil(total * sample_rate)) + 1
    t = np.linspace(0.0, total, n)
    travel = _ramped_profile(t, [(0.0, t_drive, spec.speed)], r)
    tilt = tilt0 + _ramped_profile(t, [(t_drive, t_drive + t_crowd, tilt_speed)], r)
    lift = lift0 + (
        _ramped_profile(t, [(t_drive, t_drive + t_lift + r, lift_speed)], r)
        if t_lift > 0
        else np.zeros_like(t)
    )
    tilt = np.minimum(tilt, tilt_max)
    lift = np.minimum(lift, lift_max)
    return Trajectory(t, travel, lift, tilt, source="standard pass")


def read_trajectory(path: str | Path, machine: Any) -> Trajectory:
    """A measured trajectory from a strokes CSV (``time_s, lift_stroke_m, tilt_stroke_m`` and
    ``travel_m`` or ``speed_mps``; see :mod:`wheelloader.bucket.trajectory`). Rows with a
    stroke outside the cylinder's range are refused, naming the row, value and range."""
    from ..bucket.trajectory import read_strokes

    d = read_strokes(path)
    lim = machine.linkage.stroke_limits
    for key, name, smax in (("lift", "lift_stroke_m", lim[0]), ("tilt", "tilt_stroke_m", lim[1])):
        bad = np.nonzero((d[key] < 0) | (d[key] > smax))[0]
        if bad.size:
            i = int(bad[0])
            raise InputError(
                field=name,
                value=float(d[key][i]),
                source=str(path),
                row=i + 1,
                allowed=f"within the {machine.name} cylinder's stroke [0, {smax:.4g}] m",
            )
    if d["time"].size < 2:
        raise InputError(field="time_s", value=d["time"].size, source=str(path), allowed="at least 2 rows")
    return Trajectory(
        d["time"] - d["time"][0], d["travel"] - d["travel"][0], d["lift"], d["tilt"], source=str(path)
    )


# ============================================================================ meshes
def _section(bucket: Any, max_edge: float) -> tuple[np.ndarray, np.ndarray]:
    from ..bucket.geometry import _refine_pair

    sec = bucket._section
    return _refine_pair(sec["inner"], sec["outer"], max_edge)


def slice_mesh(
    bucket: Any, y_lo: float, y_hi: float, max_edge: float = 0.08
) -> tuple[np.ndarray, np.ndarray]:
    """The bucket's plate section (inner and outer surfaces, lip bevel, top rim) extruded from
    ``y_lo`` to ``y_hi`` [m] without side plates: the bucket of a periodic slice.

    Returns vertices (n,3) [m] in the body frame and faces (m,3). The extrusion should reach
    beyond the periodic width by a particle length on each side so a clump sphere that sticks
    out of the period still meets a flat surface, not an edge.
    """
    inner, outer = _section(bucket, max_edge)
    ny = max(1, int(math.ceil((y_hi - y_lo) / max_edge)))
    ys = np.linspace(y_lo, y_hi, ny + 1)
    verts: list[tuple[float, float, float]] = []
    faces: list[tuple[int, int, int]] = []

    def sheet(chain: np.ndarray) -> None:
        base = len(verts)
        m = len(chain)
        for y in ys:
            verts.extend((float(p[0]), float(y), float(p[1])) for p in chain)
        for k in range(ny):
            for i in range(m - 1):
                a, b = base + k * m + i, base + k * m + i + 1
                c, d = a + m, b + m
                faces.append((a, b, d))
                faces.append((a, d, c))

    sheet(inner)
    sheet(outer)
    sheet(np.array([inner[0], outer[0]]))  # lip bevel
    sheet(np.array([inner[-1], outer[-1]]))  # top rim of the back
    return np.asarray(verts, dtype=float), np.asarray(faces, dtype=np.int64)


def full_mesh(bucket: Any) -> tuple[np.ndarray, np.ndarray]:
    """The whole bucket shell (side plates included) as vertices (n,3) [m] and faces (m,3),
    body frame (:meth:`wheelloader.bucket.Bucket.mesh`, fine resolution)."""
    mesh = bucket.mesh("fine")
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)


def plate_section(bucket: Any) -> np.ndarray:
    """Body-frame x-z outline [m] of the bucket's plate section: the inner profile from the
    cutting edge to the top of the back, then the outer profile back to the edge."""
    sec = bucket._section
    return np.vstack([sec["inner"], sec["outer"][::-1]])


def payload_polygon(bucket: Any) -> np.ndarray:
    """Body-frame x-z outline [m] of what the bucket holds: the inner profile closed by the
    strike line and the ISO 7546 2:1 heap above it (the heaped-capacity region)."""
    inner = bucket.inner_profile
    tip, top = bucket.cutting_edge, bucket.top_edge
    b = float(np.linalg.norm(top - tip))
    along = (top - tip) / b
    normal_up = np.array([along[1], -along[0]])
    if normal_up[1] < 0:
        normal_up = -normal_up
    apex = tip + 0.5 * b * along + 0.25 * b * normal_up  # 2:1 heap: height b/4 at mid-strike
    return np.vstack([inner, apex[None, :]])


# ============================================================================ pose
@dataclass(frozen=True)
class BucketPath(Result):
    """The bucket's rigid motion in the world: ``time`` (T,) [s], ``position`` (T,3) [m] of the
    hinge pin, ``quaternion`` (T,4) w-x-y-z body to world, ``bucket_angle`` (T,) [rad],
    ``tip`` (T,2) world x-z [m] of the cutting edge, ``insertion`` (T,) [m] of the cutting edge
    beyond the toe (0 before it), ``start_x`` and ``z_shift`` [m] of the placement."""

    time: np.ndarray
    position: np.ndarray
    quaternion: np.ndarray
    bucket_angle: np.ndarray
    tip: np.ndarray
    insertion: np.ndarray
    start_x: float
    z_shift: float

    _dict_exclude = ("time", "position", "quaternion", "bucket_angle", "tip", "insertion")

    def motion(self) -> Any:
        """The path as a :class:`wheelloader.dem.PrescribedMotion`."""
        from ..dem import PrescribedMotion

        return PrescribedMotion(self.time, self.position, self.quaternion)


def bucket_path(
    machine: Any, trajectory: Trajectory, *, toe_x: float = 0.0, gap: float = 0.05, edge_height: float = 0.0
) -> BucketPath:
    """Place ``trajectory`` in the world (see the module doc): the cutting edge ``gap`` [m] in
    front of the toe and ``edge_height`` [m] above the ground at the start."""
    from ..bucket import bucket_motion

    poses0 = machine.linkage.solve(float(trajectory.lift_stroke[0]), float(trajectory.tilt_stroke[0]))
    tip_body = machine.bucket.cutting_edge
    tip0 = poses0.bucket_point(tip_body)
    start_x = toe_x - gap - float(trajectory.travel[0]) - float(tip0[0])
    z_shift = edge_height - float(tip0[1])
    m = bucket_motion(
        machine,
        trajectory.time,
        trajectory.lift_stroke,
        trajectory.tilt_stroke,
        trajectory.travel,
        start_x=start_x,
        source=trajectory.source,
    )
    pos = m["position"].copy()
    pos[:, 2] += z_shift
    theta = m["bucket_angle"]
    c, s = np.cos(theta), np.sin(theta)
    # body x-z -> world: rotation by the bucket angle (counter-clockwise in the x-z view)
    tip = np.column_stack(
        [pos[:, 0] + c * tip_body[0] - s * tip_body[1], pos[:, 2] + s * tip_body[0] + c * tip_body[1]]
    )
    return BucketPath(
        trajectory.time.copy(),
        pos,
        m["quaternion"],
        theta,
        tip,
        np.clip(tip[:, 0] - toe_x, 0.0, None),
        start_x,
        z_shift,
    )
