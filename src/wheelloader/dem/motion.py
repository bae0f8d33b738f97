"""Prescribed rigid-body motion of mesh walls (the bucket path).

A :class:`PrescribedMotion` gives the pose of a body frame in the world frame as a function
of time ``t`` [s]: the position ``x(t)`` [m] of the body-frame origin and the unit quaternion
``q(t)`` (w-x-y-z, scalar first) of the rotation that takes body-frame vectors to world-frame
vectors, so a body point ``b`` sits at ``x(t) + R(q(t)) b`` in the world.

Two sources:

* a table ``(times, positions, quaternions)``, interpolated smoothly: a cubic spline
  (``scipy.interpolate.CubicSpline``, not-a-knot ends) for the position and a rotation spline
  (``scipy.spatial.transform.RotationSpline``, continuous angular rate and acceleration) for
  the orientation. Outside ``[times[0], times[-1]]`` the pose is held at the end value and
  the velocity is zero. Velocities come from the analytic spline derivatives. A table can be
  saved in a checkpoint (:meth:`PrescribedMotion.to_arrays`).
* a Python callable ``func(t) -> (position (3,), quaternion (4,))``
  (:meth:`PrescribedMotion.from_callable`). Velocities come from central differences, or
  from a user function giving them. A callable cannot be saved; it must be re-attached after
  a restart.

Velocities are the linear velocity of the body-frame origin [m/s] and the angular velocity
[rad/s], both in the world frame; the velocity of a body point at world position ``y`` is
``v + omega x (y - x(t))``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numba import njit
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

from wheelloader.errors import InputError

__all__ = [
    "PrescribedMotion",
    "quaternion_to_matrix",
    "normalize_quaternions",
    "IDENTITY_QUATERNION",
    "MotionTables",
    "evaluate_motion",
]

#: The identity rotation as a w-x-y-z quaternion.
IDENTITY_QUATERNION = np.array([1.0, 0.0, 0.0, 0.0])

PoseFunction = Callable[[float], tuple[Any, Any]]
VelocityFunction = Callable[[float], tuple[Any, Any]]


def normalize_quaternions(quaternions: Any, *, field: str = "quaternions") -> np.ndarray:
    """Return the w-x-y-z quaternions ``(..., 4)`` scaled to unit norm.

    Raises :class:`InputError` for non-finite entries or a (near) zero norm.
    """
    q = np.asarray(quaternions, dtype=np.float64)
    if q.shape[-1:] != (4,):
        raise InputError(field=field, value=q.shape, allowed="must have shape (..., 4) (w, x, y, z)")
    if not np.all(np.isfinite(q)):
        raise InputError(field=field, value="non-finite entries", allowed="must be finite numbers")
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm < 1e-12):
        raise InputError(field=field, value="zero quaternion", allowed="must have a non-zero norm")
    return q / norm


def quaternion_to_matrix(quaternion: Any) -> np.ndarray:
    """Rotation matrix ``(3, 3)`` (body -> world) of a unit w-x-y-z quaternion ``(4,)``.

    The quaternion is normalised first, so any non-zero multiple gives the same matrix.
    """
    w, x, y, z = normalize_quaternions(quaternion, field="quaternion")
    return np.array(
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ]
    )


def _rotation_from_wxyz(q: np.ndarray) -> Rotation:
    return Rotation.from_quat(q, scalar_first=True)


def _wxyz_from_rotation(r: Rotation) -> np.ndarray:
    return np.asarray(r.as_quat(scalar_first=True), dtype=np.float64)


class MotionTables(NamedTuple):
    """Piecewise-polynomial form of a tabulated motion, for compiled code (:func:`evaluate_motion`).

    ``knots (n,)`` [s]; ``pos_coef (4, n-1, 3)`` cubic coefficients of the position per segment
    (highest power first, in ``t - knots[i]``); ``rot_coef (4, n-1, 3)`` the same for the
    rotation vector relative to ``seg_quat[i]``; ``seg_quat (n-1, 4)`` segment start
    orientations; ``knot_quat (n, 4)`` the table quaternions (sign reference). All w-x-y-z.
    """

    knots: np.ndarray
    pos_coef: np.ndarray
    rot_coef: np.ndarray
    seg_quat: np.ndarray
    knot_quat: np.ndarray


@njit(cache=True)
def evaluate_motion(t, knots, pos_coef, rot_coef, seg_quat, knot_quat, out):
    """Pose and velocity of a tabulated motion at time ``t`` [s], allocation-free.

    Arguments are the fields of :class:`MotionTables`. Writes ``out (13,)``: position (3) [m],
    unit quaternion w-x-y-z (4), velocity of the body origin (3) [m/s], angular velocity (3)
    [rad/s], world frame. Same values as ``PrescribedMotion.pose/velocity`` (held pose and zero
    velocity outside the table).
    """
    n = knots.size
    inside = t >= knots[0] and t <= knots[n - 1]
    tc = min(max(t, knots[0]), knots[n - 1])
    # segment: last knot <= tc, at most n - 2 (as scipy PPoly)
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if knots[mid] <= tc:
            lo = mid
        else:
            hi = mid
    i = lo
    dt = tc - knots[i]
    for d in range(3):
        c0 = pos_coef[0, i, d]
        c1 = pos_coef[1, i, d]
        c2 = pos_coef[2, i, d]
        c3 = pos_coef[3, i, d]
        out[d] = ((c0 * dt + c1) * dt + c2) * dt + c3
        out[7 + d] = ((3.0 * c0 * dt + 2.0 * c1) * dt + c2) if inside else 0.0
    r = rot_coef
    rv = (
        ((r[0, i, 0] * dt + r[1, i, 0]) * dt + r[2, i, 0]) * dt + r[3, i, 0],
        ((r[0, i, 1] * dt + r[1, i, 1]) * dt + r[2, i, 1]) * dt + r[3, i, 1],
        ((r[0, i, 2] * dt + r[1, i, 2]) * dt + r[2, i, 2]) * dt + r[3, i, 2],
    )
    rd = (
        (3.0 * r[0, i, 0] * dt + 2.0 * r[1, i, 0]) * dt + r[2, i, 0],
        (3.0 * r[0, i, 1] * dt + 2.0 * r[1, i, 1]) * dt + r[2, i, 1],
        (3.0 * r[0, i, 2] * dt + 2.0 * r[1, i, 2]) * dt + r[2, i, 2],
    )
    th = math.sqrt(rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2])
    # quaternion of the rotation vector
    if th > 1e-8:
        s = math.sin(0.5 * th) / th
    else:
        s = 0.5 - th * th / 48.0
    ew = math.cos(0.5 * th)
    ex = s * rv[0]
    ey = s * rv[1]
    ez = s * rv[2]
    aw = seg_quat[i, 0]
    ax = seg_quat[i, 1]
    ay = seg_quat[i, 2]
    az = seg_quat[i, 3]
    qw = aw * ew - ax * ex - ay * ey - az * ez
    qx = aw * ex + ax * ew + ay * ez - az * ey
    qy = aw * ey - ax * ez + ay * ew + az * ex
    qz = aw * ez + ax * ey - ay * ex + az * ew
    qn = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw /= qn
    qx /= qn
    qy /= qn
    qz /= qn
    # same hemisphere as the table quaternion that starts the segment (as PrescribedMotion.poses)
    j = i
    if tc >= knots[n - 1]:
        j = n - 1
    if qw * knot_quat[j, 0] + qx * knot_quat[j, 1] + qy * knot_quat[j, 2] + qz * knot_quat[j, 3] < 0.0:
        qw = -qw
        qx = -qx
        qy = -qy
        qz = -qz
    out[3] = qw
    out[4] = qx
    out[5] = qy
    out[6] = qz
    if not inside:
        out[10] = 0.0
        out[11] = 0.0
        out[12] = 0.0
        return
    # body-frame rate = (I - k1 [r]x + k2 [r]x^2) r_dot  (derivative of exp map), then to world
    if th > 1e-4:
        k1 = (1.0 - math.cos(th)) / (th * th)
        k2 = (th - math.sin(th)) / (th * th * th)
    else:
        k1 = 0.5 - th * th / 24.0
        k2 = 1.0 / 6.0 - th * th / 120.0
    cx = rv[1] * rd[2] - rv[2] * rd[1]
    cy = rv[2] * rd[0] - rv[0] * rd[2]
    cz = rv[0] * rd[1] - rv[1] * rd[0]
    ccx = rv[1] * cz - rv[2] * cy
    ccy = rv[2] * cx - rv[0] * cz
    ccz = rv[0] * cy - rv[1] * cx
    bx = rd[0] - k1 * cx + k2 * ccx
    by = rd[1] - k1 * cy + k2 * ccy
    bz = rd[2] - k1 * cz + k2 * ccz
    # world = R(q) b
    tx = 2.0 * (qy * bz - qz * by)
    ty = 2.0 * (qz * bx - qx * bz)
    tz = 2.0 * (qx * by - qy * bx)
    out[10] = bx + qw * tx + (qy * tz - qz * ty)
    out[11] = by + qw * ty + (qz * tx - qx * tz)
    out[12] = bz + qw * tz + (qx * ty - qy * tx)


def _spline_tables(
    t: np.ndarray, x: np.ndarray, q: np.ndarray
) -> tuple[tuple[CubicSpline | None, Any, RotationSpline | None], MotionTables]:
    """The (position, velocity, rotation) splines through the samples ``t`` [s], ``x`` [m],
    ``q`` (w-x-y-z, normalised) and the same splines as plain coefficient arrays for the
    compiled evaluator; one sample: no splines, a constant pose over a unit knot interval."""
    if t.size >= 2:
        position = CubicSpline(t, x, axis=0, bc_type="not-a-knot")
        rotation = RotationSpline(t, _rotation_from_wxyz(q))
        tables = MotionTables(
            knots=t.copy(),
            pos_coef=np.ascontiguousarray(position.c, dtype=np.float64),
            rot_coef=np.ascontiguousarray(rotation.interpolator.c, dtype=np.float64),
            seg_quat=np.ascontiguousarray(_wxyz_from_rotation(rotation.rotations[:-1])),
            knot_quat=q.copy(),
        )
        return (position, position.derivative(1), rotation), tables
    pos_coef = np.zeros((4, 1, 3))
    pos_coef[3, 0] = x[0]
    tables = MotionTables(
        knots=np.array([t[0], t[0] + 1.0]),
        pos_coef=pos_coef,
        rot_coef=np.zeros((4, 1, 3)),
        seg_quat=q[:1].copy(),
        knot_quat=np.repeat(q[:1], 2, axis=0),
    )
    return (None, None, None), tables


class PrescribedMotion:
    """Rigid-body pose and velocity as a function of time (see the module docstring).

    Parameters
    ----------
    times:
        ``(n,)`` strictly increasing sample times [s], ``n >= 1`` (one sample: a fixed pose).
    positions:
        ``(n, 3)`` world position of the body-frame origin at each time [m].
    quaternions:
        ``(n, 4)`` orientation at each time, w-x-y-z (scalar first), body -> world; they are
        normalised, and ``q`` and ``-q`` mean the same rotation.

    The interpolant passes through every sample exactly. Outside the table the pose is held
    at the first/last sample and :meth:`velocity` is zero; at the end points the one-sided
    spline derivative is returned.
    """

    def __init__(self, times: Any, positions: Any, quaternions: Any) -> None:
        t = np.asarray(times, dtype=np.float64)
        if t.ndim != 1 or t.size < 1:
            raise InputError(field="times", value=t.shape, allowed="must be a 1-D array with >= 1 entry [s]")
        if not np.all(np.isfinite(t)):
            raise InputError(field="times", value="non-finite entries", allowed="must be finite [s]")
        if t.size > 1 and np.any(np.diff(t) <= 0.0):
            i = int(np.argmax(np.diff(t) <= 0.0)) + 1
            raise InputError(
                field=f"times[{i}]", value=float(t[i]), allowed=f"must be > times[{i - 1}] = {t[i - 1]!r} s"
            )
        x = np.asarray(positions, dtype=np.float64)
        if x.shape != (t.size, 3):
            raise InputError(field="positions", value=x.shape, allowed=f"must have shape ({t.size}, 3) [m]")
        if not np.all(np.isfinite(x)):
            raise InputError(field="positions", value="non-finite entries", allowed="must be finite [m]")
        q = np.asarray(quaternions, dtype=np.float64)
        if q.shape != (t.size, 4):
            raise InputError(
                field="quaternions", value=q.shape, allowed=f"must have shape ({t.size}, 4) (w, x, y, z)"
            )
        q = normalize_quaternions(q)
        self._set_state(t.copy(), x.copy(), q.copy(), *_spline_tables(t, x, q))

    def _set_state(
        self,
        times: np.ndarray,
        positions: np.ndarray,
        quaternions: np.ndarray,
        splines: tuple[CubicSpline | None, Any, RotationSpline | None] = (None, None, None),
        tables: MotionTables | None = None,
        func: PoseFunction | None = None,
        velocity_func: VelocityFunction | None = None,
        fd_step: float = 0.0,
    ) -> None:
        """Every attribute of a motion: the table (empty for a callable) with its position,
        velocity and rotation splines and their compiled ``tables``, or the callable."""
        self._times, self._positions, self._quaternions = times, positions, quaternions
        self._position_spline, self._velocity_spline, self._rotation_spline = splines
        self._tables = tables
        self._func, self._velocity_func, self._fd_step = func, velocity_func, fd_step
        self._scratch = np.empty(13)  # the compiled evaluator's output row

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_callable(
        cls,
        func: PoseFunction,
        *,
        velocity_func: VelocityFunction | None = None,
        fd_step: float = 1e-6,
    ) -> PrescribedMotion:
        """A motion given by ``func(t) -> (position (3,) [m], quaternion (4,) w-x-y-z)``.

        ``velocity_func(t) -> (v (3,) [m/s], omega (3,) [rad/s], world frame)``, if given,
        supplies exact velocities; otherwise they are central differences of ``func`` with
        time step ``fd_step`` [s] (error O(fd_step^2) plus round-off ~1e-16 |x| / fd_step).
        """
        if not callable(func):
            raise InputError(
                field="func", value=func, allowed="must be callable: t -> (position, quaternion)"
            )
        if velocity_func is not None and not callable(velocity_func):
            raise InputError(field="velocity_func", value=velocity_func, allowed="must be callable or None")
        h = float(fd_step)
        if not np.isfinite(h) or h <= 0.0:
            raise InputError(field="fd_step", value=fd_step, allowed="must be finite and > 0 s")
        obj = cls.__new__(cls)
        obj._set_state(
            np.empty(0), np.empty((0, 3)), np.empty((0, 4)), func=func, velocity_func=velocity_func, fd_step=h
        )
        return obj

    def tabulate(self, t_start: float, t_end: float, samples: int) -> PrescribedMotion:
        """A tabulated copy sampled at ``samples`` evenly spaced times in ``[t_start, t_end]`` [s].

        Use it to turn a callable into a table that can be checkpointed and evaluated in
        compiled code; the spline interpolation error falls as (spacing)^4 for smooth motions.
        """
        if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 2:
            raise InputError(field="samples", value=samples, allowed="must be an integer >= 2")
        if not (np.isfinite(t_start) and np.isfinite(t_end)) or t_end <= t_start:
            raise InputError(
                field="t_end", value=t_end, allowed=f"must be finite and > t_start = {t_start!r} s"
            )
        times = np.linspace(float(t_start), float(t_end), int(samples))
        pos, quat = self.poses(times)
        return PrescribedMotion(times, pos, quat)

    @property
    def tables(self) -> MotionTables | None:
        """Coefficient arrays for :func:`evaluate_motion` (compiled code); None for a callable."""
        return self._tables

    @classmethod
    def from_arrays(cls, d: dict[str, Any]) -> PrescribedMotion:
        """Rebuild a tabulated motion from :meth:`to_arrays` output (e.g. read from a checkpoint)."""
        try:
            return cls(d["times"], d["positions"], d["quaternions"])
        except KeyError as exc:
            raise InputError(
                field=f"motion.{exc.args[0]}", value=None, allowed="needs keys times, positions, quaternions"
            ) from None

    def to_arrays(self) -> dict[str, np.ndarray] | None:
        """The table as ``{"times", "positions", "quaternions"}`` copies; ``None`` for a callable."""
        if self._func is not None:
            return None
        return {
            "times": self._times.copy(),
            "positions": self._positions.copy(),
            "quaternions": self._quaternions.copy(),
        }

    @property
    def is_tabulated(self) -> bool:
        """True for a table (saved in checkpoints), False for a callable (must be re-attached)."""
        return self._func is None

    @property
    def time_range(self) -> tuple[float, float]:
        """``(first, last)`` table time [s]; ``(-inf, inf)`` for a callable."""
        if self._func is not None:
            return (-np.inf, np.inf)
        return (float(self._times[0]), float(self._times[-1]))

    # ------------------------------------------------------------------ evaluation
    def _call_func(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        assert self._func is not None
        out = self._func(float(t))
        try:
            pos, quat = out
        except (TypeError, ValueError):
            raise InputError(
                field="motion func(t)", value=type(out).__name__, allowed="must return (position, quaternion)"
            ) from None
        pos = np.asarray(pos, dtype=np.float64)
        if pos.shape != (3,) or not np.all(np.isfinite(pos)):
            raise InputError(
                field=f"motion func({t!r}) position", value=pos, allowed="must be 3 finite numbers [m]"
            )
        quat = normalize_quaternions(
            np.asarray(quat, dtype=np.float64), field=f"motion func({t!r}) quaternion"
        )
        if quat.shape != (4,):
            raise InputError(field=f"motion func({t!r}) quaternion", value=quat, allowed="must be 4 numbers")
        return pos, quat

    def _call_func_many(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_call_func` at each of ``times`` ``(k,)`` [s]: the callable once per time, then
        one vectorised check and normalisation (same values and errors as one call at a time)."""
        assert self._func is not None
        k = times.size
        func = self._func
        outs = [func(t) for t in times.tolist()]
        try:
            ps, qs = zip(*outs, strict=True) if k else ((), ())
            # (k, 3) and (k, 4) only if every value has shape (3,) and (4,)
            pos = np.array(ps, dtype=np.float64) if k else np.empty((0, 3))
            quat = np.array(qs, dtype=np.float64) if k else np.empty((0, 4))
            ok = pos.shape == (k, 3) and quat.shape == (k, 4)
        except (TypeError, ValueError):
            ok = False
        if not ok:
            for t in times.tolist():
                self._call_func(t)  # raises the error of the first bad time
            raise InputError(
                field="motion func(t)", value=type(outs[0]).__name__,
                allowed="must return (position (3,), quaternion (4,)), the same on every call",
            )
        bad = ~np.isfinite(pos).all(axis=1) | ~np.isfinite(quat).all(axis=1)
        norm = np.linalg.norm(quat, axis=-1, keepdims=True)
        bad |= norm[:, 0] < 1e-12
        if np.any(bad):
            self._call_func(float(times[np.argmax(bad)]))  # raises the error of the first bad time
        return pos, quat / norm

    def poses(self, times: Any) -> tuple[np.ndarray, np.ndarray]:
        """Poses at ``times`` ``(k,)`` [s]: positions ``(k, 3)`` [m], unit quaternions ``(k, 4)`` w-x-y-z.

        For a table the returned quaternions lie in the same hemisphere as the table
        quaternion that starts the segment, so at the knots they equal the input (normalised).
        """
        tq = np.atleast_1d(np.asarray(times, dtype=np.float64))
        if tq.ndim != 1 or not np.all(np.isfinite(tq)):
            raise InputError(field="times", value=times, allowed="must be finite times [s] (scalar or 1-D)")
        if self._func is not None:
            return self._call_func_many(tq)
        if self._position_spline is None:
            return (
                np.repeat(self._positions, tq.size, axis=0),
                np.repeat(self._quaternions, tq.size, axis=0),
            )
        tc = np.clip(tq, self._times[0], self._times[-1])
        pos = np.asarray(self._position_spline(tc), dtype=np.float64).reshape(tq.size, 3)
        assert self._rotation_spline is not None
        quat = _wxyz_from_rotation(self._rotation_spline(tc)).reshape(tq.size, 4)
        seg = np.clip(np.searchsorted(self._times, tc, side="right") - 1, 0, self._times.size - 1)
        flip = np.einsum("ij,ij->i", quat, self._quaternions[seg]) < 0.0
        quat[flip] *= -1.0
        return pos, quat

    def velocities(self, times: Any) -> tuple[np.ndarray, np.ndarray]:
        """Velocities at ``times`` ``(k,)`` [s]: ``v (k, 3)`` [m/s] of the body-frame origin and
        ``omega (k, 3)`` [rad/s], both in the world frame (zero outside a table's time range)."""
        tq = np.atleast_1d(np.asarray(times, dtype=np.float64))
        if tq.ndim != 1 or not np.all(np.isfinite(tq)):
            raise InputError(field="times", value=times, allowed="must be finite times [s] (scalar or 1-D)")
        v = np.zeros((tq.size, 3))
        w = np.zeros((tq.size, 3))
        if self._func is not None:
            if self._velocity_func is not None:
                for i, ti in enumerate(tq):
                    vi, wi = self._velocity_func(float(ti))
                    v[i] = np.asarray(vi, dtype=np.float64)
                    w[i] = np.asarray(wi, dtype=np.float64)
                return v, w
            h = self._fd_step
            xp, qp = self._call_func_many(tq + h)
            xm, qm = self._call_func_many(tq - h)
            v[:] = (xp - xm) / (2.0 * h)
            # world-frame rate: R(t+h) R(t-h)^T = exp(2 h [omega]) + O(h^3); scipy's batched
            # rotations give the same bits as one rotation at a time
            rel = _rotation_from_wxyz(qp) * _rotation_from_wxyz(qm).inv()
            w[:] = np.asarray(rel.as_rotvec(), dtype=np.float64).reshape(tq.size, 3) / (2.0 * h)
            return v, w
        if self._position_spline is None:
            return v, w
        inside = (tq >= self._times[0]) & (tq <= self._times[-1])
        if np.any(inside):
            ti = tq[inside]
            v[inside] = np.asarray(self._velocity_spline(ti), dtype=np.float64).reshape(ti.size, 3)
            assert self._rotation_spline is not None
            # RotationSpline's rate is in the body frame; rotate it to the world frame
            body_rate = np.asarray(self._rotation_spline(ti, 1), dtype=np.float64).reshape(ti.size, 3)
            w[inside] = self._rotation_spline(ti).apply(body_rate)
        return v, w

    def _evaluate(self, t: float) -> np.ndarray:
        tf = float(t)
        if not np.isfinite(tf):
            raise InputError(field="t", value=t, allowed="must be a finite time [s]")
        assert self._tables is not None
        evaluate_motion(tf, *self._tables, self._scratch)
        return self._scratch

    def pose(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Pose at time ``t`` [s]: position ``(3,)`` [m] and unit quaternion ``(4,)`` w-x-y-z."""
        if self._tables is None:
            return self._call_func(t)
        out = self._evaluate(t)
        return out[0:3].copy(), out[3:7].copy()

    def velocity(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Linear velocity of the body-frame origin ``(3,)`` [m/s] and angular velocity ``(3,)``
        [rad/s], world frame, at time ``t`` [s]."""
        if self._tables is None:
            v, w = self.velocities(np.array([t], dtype=np.float64))
            return v[0], w[0]
        out = self._evaluate(t)
        return out[7:10].copy(), out[10:13].copy()

    def __repr__(self) -> str:
        if self._func is not None:
            return f"PrescribedMotion.from_callable({getattr(self._func, '__name__', self._func)!r})"
        return (
            f"PrescribedMotion({self._times.size} samples, t = {self._times[0]:g} .. {self._times[-1]:g} s)"
        )
