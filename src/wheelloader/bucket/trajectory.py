"""Drive the bucket from measured strokes, and turn bucket wrenches into cylinder forces.

World frame for the DEM: right-handed, ``x`` forward (travel direction), ``y`` left
(bucket width / hinge-pin axis), ``z`` up, origin on the ground where the machine frame
origin (below the front-axle centre) is at travel 0 (plus ``start_x``). The front frame
is taken rigid on level ground (no tyre deflection, pitch or articulation).

CSV formats (``#`` comment lines allowed, header required, SI units):

* strokes: ``time_s, lift_stroke_m, tilt_stroke_m`` and ``travel_m`` (vehicle travel
  along x) or ``speed_mps`` (integrated by the trapezoidal rule from 0);
* motion (output): ``time_s, x_m, y_m, z_m, qw, qx, qy, qz``: position of the bucket
  body-frame origin (hinge pin, mid-width) and its orientation quaternion (w-x-y-z,
  body to world), exactly what the DEM's ``PrescribedMotion`` replays on the mesh;
* wrenches: ``time_s, lift_stroke_m, tilt_stroke_m, fx_N, fy_N, fz_N, mx_Nm, my_Nm,
  mz_Nm``: resultant force the material applies to the bucket and its moment about the
  hinge pin, world axes (out-of-plane parts fy, mx, mz are ignored by the planar
  linkage); output adds ``lift_force_N, tilt_force_N, lift_pressure_Pa,
  tilt_pressure_Pa``.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..tables import Column, read_csv
from .machine import Machine

__all__ = ["bucket_motion", "read_strokes", "write_motion", "cylinder_history", "read_wrenches",
           "write_forces", "bucket_quaternion", "MOTION_COLUMNS", "FORCE_COLUMNS", "motion_from_csv",
           "forces_from_csv"]

MOTION_COLUMNS = ("time_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz")


def bucket_quaternion(bucket_angle: float | np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) of the body frame for bucket angle(s) [rad].

    The bucket angle is counter-clockwise in the x-z view (tip up), i.e. a rotation by
    -angle about the world y axis: q = (cos(a/2), 0, -sin(a/2), 0).
    """
    a = np.asarray(bucket_angle, dtype=float)
    return np.stack([np.cos(a / 2), np.zeros_like(a), -np.sin(a / 2), np.zeros_like(a)], axis=-1)


def read_strokes(path: str | Path) -> dict[str, np.ndarray]:
    """Read a strokes CSV (see module doc); returns time, lift, tilt, travel arrays (SI)."""
    cols = [Column("time_s", "s", ge=0), Column("lift_stroke_m", "m", ge=0),
            Column("tilt_stroke_m", "m", ge=0), Column("travel_m", "m", required=False),
            Column("speed_mps", "m/s", required=False, ge=-20, le=20)]
    data = read_csv(path, cols, increasing="time_s", exclusive=[("travel_m", "speed_mps")])
    t = np.asarray(data["time_s"])
    travel, speed = np.asarray(data["travel_m"]), np.asarray(data["speed_mps"])
    if not np.all(np.isfinite(travel)):
        if not np.all(np.isfinite(speed)):
            both = np.nonzero(~np.isfinite(travel) & ~np.isfinite(speed))[0]
            row = int(both[0] if both.size else np.nonzero(~np.isfinite(travel))[0][0]) + 1
            raise InputError(field="travel_m/speed_mps", value="", source=str(path), row=row,
                             allowed="every row needs travel_m, or every row needs speed_mps")
        # vehicle travel from the speed by the trapezoidal rule, starting at 0
        travel = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])
    return {"time": t, "lift": np.asarray(data["lift_stroke_m"]), "tilt": np.asarray(data["tilt_stroke_m"]),
            "travel": travel}


def _solve_rows(machine: Machine, lift: np.ndarray, tilt: np.ndarray, source: str | None):
    poses = []
    for i, (s1, s2) in enumerate(zip(lift, tilt, strict=True)):
        try:
            poses.append(machine.linkage.solve(float(s1), float(s2)))
        except InputError as exc:
            raise InputError(f"{source + ', ' if source else ''}row {i + 1}: {exc}") from None
    return poses


def bucket_motion(machine: Machine, time: np.ndarray, lift_stroke: np.ndarray, tilt_stroke: np.ndarray,
                  travel: np.ndarray | None = None, *, start_x: float = 0.0,
                  source: str | None = None) -> dict[str, np.ndarray]:
    """Rigid motion of the bucket body frame in the world from strokes [m] and travel [m].

    Returns ``time`` (N,) [s], ``position`` (N, 3) [m] of the hinge pin (mid-width) and
    ``quaternion`` (N, 4) w-x-y-z (body to world), plus ``bucket_angle`` (N,) [rad].
    A stroke pair outside the limits or not closing the linkage raises InputError naming
    the row (1-based).
    """
    time = np.asarray(time, dtype=float)
    lift_stroke, tilt_stroke = np.asarray(lift_stroke, float), np.asarray(tilt_stroke, float)
    travel = np.zeros_like(time) if travel is None else np.asarray(travel, float)
    if not (time.shape == lift_stroke.shape == tilt_stroke.shape == travel.shape) or time.ndim != 1:
        raise InputError(field="time/strokes/travel", value=[a.shape for a in (time, lift_stroke)],
                         allowed="equal-length 1-D arrays")
    poses = _solve_rows(machine, lift_stroke, tilt_stroke, source)
    hinge = np.array([p.hinge for p in poses]).reshape(-1, 2)
    theta = np.array([p.bucket_angle for p in poses])
    position = np.column_stack([start_x + travel + hinge[:, 0], np.zeros(len(time)), hinge[:, 1]])
    return {"time": time, "position": position, "quaternion": bucket_quaternion(theta),
            "bucket_angle": theta}


def write_motion(path: str | Path, motion: dict[str, np.ndarray]) -> Path:
    """Write a motion dict (from :func:`bucket_motion`) as the motion CSV."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(MOTION_COLUMNS)
        for t, p, q in zip(motion["time"], motion["position"], motion["quaternion"], strict=True):
            w.writerow([f"{t:.9g}", *(f"{v:.12g}" for v in p), *(f"{v:.12g}" for v in q)])
    return path


FORCE_COLUMNS = ("time_s", "lift_force_N", "tilt_force_N", "lift_pressure_Pa", "tilt_pressure_Pa")


def write_forces(path: str | Path, history: dict[str, np.ndarray]) -> Path:
    """Write a cylinder history (from :func:`cylinder_history`) as CSV: time [s], forces [N],
    pressures [Pa]."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(FORCE_COLUMNS)
        for row in zip(*(history[k] for k in FORCE_COLUMNS), strict=True):
            w.writerow([f"{v:.9g}" for v in row])
    return path


def read_wrenches(path: str | Path) -> dict[str, np.ndarray]:
    """Read a wrenches CSV (see module doc) into arrays (SI)."""
    cols = [Column("time_s", "s", ge=0), Column("lift_stroke_m", "m", ge=0),
            Column("tilt_stroke_m", "m", ge=0)]
    cols += [Column(n, u, required=n in ("fx_N", "fz_N", "my_Nm"))
             for n, u in (("fx_N", "N"), ("fy_N", "N"), ("fz_N", "N"), ("mx_Nm", "N m"), ("my_Nm", "N m"),
                          ("mz_Nm", "N m"))]
    d = read_csv(path, cols, increasing="time_s")
    return {k: np.nan_to_num(np.asarray(v)) for k, v in d.items()}


def cylinder_history(machine: Machine, time: np.ndarray, lift_stroke: np.ndarray, tilt_stroke: np.ndarray,
                     force: np.ndarray, torque: np.ndarray, *, payload_mass: float = 0.0,
                     source: str | None = None) -> dict[str, np.ndarray]:
    """Cylinder circuit forces [N] and pressures [Pa] from a time series of bucket wrenches.

    ``force`` (N, 3) [N] and ``torque`` (N, 3) [N m] are world-axis resultants on the bucket
    about the hinge pin (the DEM's output); the planar moment is -M_y. Quasi-static (no
    inertia), member weights included.
    """
    force, torque = np.atleast_2d(np.asarray(force, float)), np.atleast_2d(np.asarray(torque, float))
    poses = _solve_rows(machine, np.asarray(lift_stroke, float), np.asarray(tilt_stroke, float), source)
    out = {k: np.empty(len(poses)) for k in ("lift_force_N", "tilt_force_N", "lift_pressure_Pa",
                                              "tilt_pressure_Pa")}
    lk = machine.linkage
    payload_point = machine.bucket.load_centroid
    for i, pose in enumerate(poses):
        # the hinge is the body origin; a world moment about it is the planar -M_y
        r = lk._forces(pose, np.array([force[i, 0], force[i, 2]]), -float(torque[i, 1]), np.zeros(2),
                       payload_mass, payload_point, True)
        for k in out:
            out[k][i] = r[k]
    out["time_s"] = np.asarray(time, float)
    return out


def motion_from_csv(machine: Machine, strokes_csv: str | Path, out: str | Path, *,
                    start_x: float = 0.0) -> dict:
    """Strokes CSV -> motion CSV (:func:`read_strokes`, :func:`bucket_motion`, :func:`write_motion`).

    ``start_x`` [m] is the world x of the machine origin at travel 0. Returns the class, the
    number of poses, the output path, the duration [s] and the bucket-angle range [deg].
    """
    data = read_strokes(strokes_csv)
    motion = bucket_motion(machine, data["time"], data["lift"], data["tilt"], data["travel"],
                           start_x=start_x, source=str(strokes_csv))
    write_motion(out, motion)
    return {"class": machine.name, "rows": len(motion["time"]), "out": str(out),
            "duration_s": float(motion["time"][-1] - motion["time"][0]),
            "bucket_angle_range_deg": [math.degrees(float(motion["bucket_angle"].min())),
                                       math.degrees(float(motion["bucket_angle"].max()))]}


def forces_from_csv(machine: Machine, wrenches_csv: str | Path, out: str | Path) -> dict:
    """Wrenches CSV -> cylinder-force CSV (:func:`read_wrenches`, :func:`cylinder_history`,
    :func:`write_forces`). Returns the class, the number of rows, the output path and the peak
    magnitude of every force [N] and pressure [Pa] column (``peak_<column>``)."""
    d = read_wrenches(wrenches_csv)
    res = cylinder_history(machine, d["time_s"], d["lift_stroke_m"], d["tilt_stroke_m"],
                           np.column_stack([d["fx_N"], d["fy_N"], d["fz_N"]]),
                           np.column_stack([d["mx_Nm"], d["my_Nm"], d["mz_Nm"]]), source=str(wrenches_csv))
    write_forces(out, res)
    return {"class": machine.name, "rows": len(res["time_s"]), "out": str(out),
            **{f"peak_{k}": float(np.max(np.abs(res[k]))) for k in FORCE_COLUMNS[1:]}}
