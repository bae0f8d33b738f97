"""What a shoveling run measures, as small pure functions on its time series (SI units).

* shovel force: the resistance opposing travel, ``-F_x`` of the material's force on the
  bucket, smoothed by a centred moving average (:func:`smooth`); the window is reported;
* payload: mass of the particles whose centre lies in the bucket's heaped region
  (:func:`payload_mass`), and the fill factor against the ISO 7546 heaped capacity;
* the side plates' share of a periodic slice (:func:`side_plate_load`), from earth pressure:
  each side plate of a bucket inside the pile carries on both faces the lateral stress
  sigma_h = K0 rho_b g h (Jaky 1944: K0 = 1 - sin phi; h the depth below the undisturbed
  surface), which mobilises wall friction mu_w sigma_h against the plate's motion, and its
  front edge of thickness t pushes through the material against the passive pressure
  K_p rho_b g h (Rankine: K_p = (1 + sin phi) / (1 - sin phi)). Summed over both plates:

      F_side = - sum_plates [ 2 mu_w K0 + t/ds K_p (edge cells) ] rho_b g h dA v_hat

  with v_hat the direction of each plate point's velocity. phi is the bulk friction angle,
  taken as the pile's angle of repose (cohesionless material).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..constants import GRAVITY

__all__ = [
    "smooth",
    "payload_mass",
    "side_plate_load",
    "plate_points",
    "peak",
    "spheres_in_plate",
    "to_body_xz",
    "to_world_xz",
]


def smooth(values: np.ndarray, window_samples: int) -> np.ndarray:
    """Centred moving average over ``window_samples`` samples (shrinking at the ends)."""
    values = np.asarray(values, dtype=float)
    w = max(1, int(window_samples))
    if w == 1 or values.size == 0:
        return values.copy()
    kernel = np.ones(w)
    num = np.convolve(values, kernel, mode="same")
    den = np.convolve(np.ones_like(values), kernel, mode="same")
    return num / den


def peak(values: np.ndarray) -> tuple[float, int]:
    """Largest value and its index."""
    i = int(np.argmax(values))
    return float(values[i]), i


def to_body_xz(points: np.ndarray, hinge: np.ndarray, bucket_angle: float) -> np.ndarray:
    """Body-frame x-z [m] (k,2) of world points (k,3) [m] at the bucket pose: hinge pin
    ``hinge`` (3,) [m], bucket angle [rad] (counter-clockwise in the x-z view)."""
    d = points - hinge[None, :]
    c, s = math.cos(bucket_angle), math.sin(bucket_angle)
    # world -> body: inverse of the rotation by the bucket angle in the x-z plane
    return np.column_stack([c * d[:, 0] + s * d[:, 2], -s * d[:, 0] + c * d[:, 2]])


def to_world_xz(points: np.ndarray, hinge_x: float, hinge_z: float, bucket_angle: float) -> np.ndarray:
    """World x-z [m] (k,2) of body-frame x-z points (k,2) [m] at the bucket pose."""
    c, s = math.cos(bucket_angle), math.sin(bucket_angle)
    return np.column_stack(
        [hinge_x + c * points[:, 0] - s * points[:, 1], hinge_z + s * points[:, 0] + c * points[:, 1]]
    )


def payload_mass(
    positions: np.ndarray,
    masses: np.ndarray,
    hinge: np.ndarray,
    bucket_angle: float,
    polygon: Any,
    half_width: float | None = None,
) -> float:
    """Mass [kg] of the particles whose centre lies inside the bucket's x-z ``polygon``
    (a matplotlib Path in the body frame) at the bucket pose (``hinge`` (3,) [m], angle [rad]);
    ``half_width`` [m] limits |y| for a full-width bucket (None: a periodic slice)."""
    inside = polygon.contains_points(to_body_xz(positions, hinge, bucket_angle))
    if half_width is not None:
        inside &= np.abs(positions[:, 1] - hinge[1]) < half_width
    return float(masses[inside].sum())


def plate_points(outline: np.ndarray, spacing: float) -> tuple[np.ndarray, float]:
    """Grid points (k,2) [m] inside a body-frame x-z ``outline`` and the area of each [m^2]."""
    from matplotlib.path import Path as MplPath

    lo, hi = outline.min(axis=0), outline.max(axis=0)
    xs = np.arange(lo[0] + 0.5 * spacing, hi[0], spacing)
    zs = np.arange(lo[1] + 0.5 * spacing, hi[1], spacing)
    gx, gz = np.meshgrid(xs, zs)
    pts = np.column_stack([gx.ravel(), gz.ravel()])
    return pts[MplPath(outline).contains_points(pts)], spacing * spacing


def side_plate_load(
    points: np.ndarray,
    area: float,
    edge: np.ndarray,
    edge_ds: float,
    thickness: float,
    hinge_x: np.ndarray,
    hinge_z: np.ndarray,
    angle: np.ndarray,
    surface: Any,
    bulk_density: float,
    friction_angle_deg: float,
    wall_friction: float,
    dt: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Load of the two side plates (see the module doc) over time.

    ``points`` (k,2) body-frame plate cells of ``area`` [m^2]; ``edge`` (e,2) body-frame points
    of the plate's front edge spaced ``edge_ds`` [m], ``thickness`` [m]; the pose over time:
    ``hinge_x``, ``hinge_z`` (T,) [m], ``angle`` (T,) [rad]; ``surface(x)`` the undisturbed pile
    height [m]; ``bulk_density`` [kg/m^3], ``friction_angle_deg`` phi, ``wall_friction`` mu_w;
    ``dt`` [s] between poses (for the point velocities). Returns the force (T,2) [N] (world x,
    z) of the material on both plates, and its moment (T,) [N m] about the hinge pin in the x-z
    view (counter-clockwise positive, i.e. -M_y).
    """
    sphi = math.sin(math.radians(friction_angle_deg))
    k0 = 1.0 - sphi
    kp = (1.0 + sphi) / (1.0 - sphi)
    T = hinge_x.size
    force = np.zeros((T, 2))
    moment = np.zeros(T)

    def world(pts: np.ndarray, i: int) -> np.ndarray:
        return to_world_xz(pts, hinge_x[i], hinge_z[i], angle[i])

    for i in range(T):
        j0, j1 = max(i - 1, 0), min(i + 1, T - 1)
        if j1 == j0:
            break
        for pts, weight in (
            (points, 2.0 * 2.0 * wall_friction * k0 * area),  # 2 plates x 2 faces
            (edge, 2.0 * kp * thickness * edge_ds),
        ):  # 2 front edges
            p = world(pts, i)
            vel = (world(pts, j1) - world(pts, j0)) / ((j1 - j0) * dt)
            depth = np.clip(surface(p[:, 0]) - p[:, 1], 0.0, None)
            speed = np.linalg.norm(vel, axis=1)
            moving = speed > 1e-9
            f = np.zeros_like(p)
            f[moving] = (
                -(weight * bulk_density * GRAVITY * depth[moving] / speed[moving])[:, None] * vel[moving]
            )
            force[i] += f.sum(axis=0)
            r = p - np.array([hinge_x[i], hinge_z[i]])
            moment[i] += float(np.sum(r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]))
    return force, moment


def spheres_in_plate(positions: np.ndarray, bucket: Any, hinge: np.ndarray, bucket_angle: float) -> int:
    """Number of sphere centres inside the bucket's plate section (between its inner and outer
    surfaces) at the pose (``hinge`` (3,) [m], angle [rad]): spheres that tunnelled into the
    plate, where both surfaces squeeze them with forces far above the bulk's."""
    from matplotlib.path import Path as MplPath

    from .path import plate_section

    plate = MplPath(plate_section(bucket))
    return int(np.count_nonzero(plate.contains_points(to_body_xz(positions, hinge, bucket_angle))))
