"""Repose-angle measurement on synthetic piles of known angle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelloader.calibration.angle import measure_repose_angle, measure_ridge_angle
from wheelloader.errors import InputError


def synthetic_pile(
    angle_deg: float,
    *,
    diameter: float = 0.01,
    base_radius: float = 0.35,
    plateau_fraction: float = 0.8,
    toe_layers: int = 2,
    azimuthal_amplitude_deg: float = 0.0,
    noise: float = 0.5,
    seed: int = 0,
) -> np.ndarray:
    """Jittered lattice of particle centres filling a cone of known angle.

    The cone surface is h(r, phi) = tan(theta(phi)) (R - r), cut at a plateau of
    ``plateau_fraction`` of the apex height, standing on a toe of ``toe_layers``
    particle layers that extends 5 diameters past the base; theta(phi) =
    angle + amplitude cos(2 phi), so the true sector spread is known too.
    """
    rng = np.random.default_rng(seed)
    d = diameter
    extent = base_radius + 6 * d
    g = np.arange(-extent, extent + d, d)
    apex = math.tan(math.radians(angle_deg + abs(azimuthal_amplitude_deg))) * base_radius
    zs = np.arange(0.5 * d, apex + d, d)
    x, y, z = np.meshgrid(g, g, zs, indexing="ij")
    pts = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    pts += rng.uniform(-0.5, 0.5, pts.shape) * d * noise
    r = np.hypot(pts[:, 0], pts[:, 1])
    phi = np.arctan2(pts[:, 1], pts[:, 0])
    theta = np.radians(angle_deg + azimuthal_amplitude_deg * np.cos(2 * phi))
    surface = np.tan(theta) * (base_radius - r)
    surface = np.minimum(surface, plateau_fraction * math.tan(math.radians(angle_deg)) * base_radius)
    toe = (r < base_radius + 5 * d) * toe_layers * d
    keep = pts[:, 2] <= np.maximum(surface, toe)
    return pts[keep]


@pytest.mark.parametrize("angle", [25.0, 35.0, 45.0])
def test_cone_angle_within_0p3_deg(angle: float) -> None:
    pts = synthetic_pile(angle, seed=int(angle))
    m = measure_repose_angle(pts, radii=0.005)
    assert abs(m.angle_deg - angle) < 0.3
    # an axisymmetric cone has no azimuthal spread beyond the lattice noise
    assert m.spread_deg < 0.5
    assert m.height_m == pytest.approx(0.8 * math.tan(math.radians(angle)) * 0.35, rel=0.1)


def test_sector_spread_is_measured() -> None:
    amplitude = 3.0
    pts = synthetic_pile(35.0, azimuthal_amplitude_deg=amplitude, seed=3)
    m = measure_repose_angle(pts, radii=0.005, n_sectors=8)
    # the mean of cos(2 phi) over 8 equal sectors is 0: the mean angle is the nominal one
    assert abs(m.angle_deg - 35.0) < 0.3
    # sample std of A cos(2 phi_k) at the 8 sector centres = A sqrt(4/7) (sectors average cos over
    # 45 deg, which shrinks the amplitude by sinc: sin(pi/4)/(pi/4) = 0.900)
    expected = amplitude * 0.9003 * math.sqrt(4.0 / 7.0)
    assert m.spread_deg == pytest.approx(expected, abs=0.35)


def test_rejects_bad_input() -> None:
    with pytest.raises(InputError, match="points"):
        measure_repose_angle(np.zeros((5, 3)), radii=0.01)
    with pytest.raises(InputError, match="bin_width"):
        measure_repose_angle(np.random.default_rng(0).random((50, 3)))
    with pytest.raises(InputError, match="n_sectors"):
        measure_repose_angle(np.random.default_rng(0).random((50, 3)), radii=0.01, n_sectors=2)
    flat = np.random.default_rng(0).random((200, 3)) * [1, 1, 0]
    with pytest.raises(InputError, match="flat"):
        measure_repose_angle(flat, radii=0.01)


def synthetic_ridge(
    angle_deg: float,
    *,
    diameter: float = 0.01,
    half_base: float = 0.3,
    period: float = 0.16,
    plateau_fraction: float = 0.8,
    toe_layers: int = 1,
    noise: float = 0.5,
    seed: int = 0,
) -> np.ndarray:
    """Jittered lattice filling a ridge of known angle, periodic in y over [0, period].

    A lattice surface is a staircase: a flank of 15 diameters (half_base 0.15 m) gave errors
    of up to 1.9 deg per ridge, so the check uses 30 diameters (errors below 0.3 deg).

    Surface h(x) = tan(angle) (half_base - |x|) cut at a plateau of ``plateau_fraction`` of
    the apex height, on a toe of ``toe_layers`` layers reaching 3 diameters past the base
    (a fixed base has no run-out, but the measurement must ignore one).
    """
    rng = np.random.default_rng(seed)
    d = diameter
    gx = np.arange(-half_base - 4 * d, half_base + 4 * d, d)
    gy = np.arange(0.5 * d, period, d)
    apex = math.tan(math.radians(angle_deg)) * half_base
    zs = np.arange(0.5 * d, apex + d, d)
    x, y, z = np.meshgrid(gx, gy, zs, indexing="ij")
    pts = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    pts += rng.uniform(-0.5, 0.5, pts.shape) * d * noise
    flank = math.tan(math.radians(angle_deg)) * (half_base - np.abs(pts[:, 0]))
    surface = np.minimum(flank, plateau_fraction * apex)
    toe = (np.abs(pts[:, 0]) < half_base + 3 * d) * toe_layers * d
    keep = pts[:, 2] <= np.maximum(surface, toe)
    return pts[keep]


@pytest.mark.parametrize("angle", [25.0, 35.0, 45.0])
def test_ridge_angle_within_0p3_deg(angle: float) -> None:
    pts = synthetic_ridge(angle, seed=int(angle))
    m = measure_ridge_angle(pts, radii=0.005, period_y=(0.0, 0.16), n_segments=8, axis_x=0.0)
    assert abs(m.angle_deg - angle) < 0.3, m
    assert abs(m.left_deg - angle) < 0.5 and abs(m.right_deg - angle) < 0.5
    assert m.fits == 16
    assert m.height_m == pytest.approx(0.8 * math.tan(math.radians(angle)) * 0.3, rel=0.1)


def test_ridge_across_the_periodic_seam() -> None:
    """A ridge shifted in y (so particles straddle the seam) and given outside the period
    measures the same: points are wrapped into the period before the columns are built."""
    pts = synthetic_ridge(35.0, seed=5)
    ref = measure_ridge_angle(pts, radii=0.005, period_y=(0.0, 0.16), axis_x=0.0)
    shifted = pts + [0.0, 0.07, 0.0]
    m = measure_ridge_angle(shifted, radii=0.005, period_y=(0.0, 0.16), axis_x=0.0)
    assert abs(m.angle_deg - 35.0) < 0.3
    assert abs(m.angle_deg - ref.angle_deg) < 0.3


def test_ridge_rejects_bad_input() -> None:
    pts = synthetic_ridge(35.0)
    with pytest.raises(InputError, match="period_y"):
        measure_ridge_angle(pts, radii=0.005, period_y=(0.1, 0.1))
    with pytest.raises(InputError, match="n_segments"):
        measure_ridge_angle(pts, radii=0.005, period_y=(0.0, 0.16), n_segments=0)
    with pytest.raises(InputError, match="n_segments"):
        measure_ridge_angle(pts, radii=0.005, period_y=(0.0, 0.16), n_segments=40)
    with pytest.raises(InputError, match="bin_width"):
        measure_ridge_angle(pts, period_y=(0.0, 0.16))
    flat = np.random.default_rng(0).random((200, 3)) * [1, 1, 0]
    with pytest.raises(InputError, match="flat"):
        measure_ridge_angle(flat, radii=0.01, period_y=(0.0, 1.0))


@pytest.mark.parametrize("angle", [25.0, 35.0, 45.0])
def test_fixed_base_angle_of_a_triangular_ridge(angle: float) -> None:
    """The fixed-base angle atan(A / b^2) of a triangular ridge on a base of half-width b is its
    flank angle. The ridge is one layer of touching 1 mm spheres whose tops lie on its
    surface (the probe dips up to 0.3 mm between them)."""
    b, period, step = 0.15, 0.004, 0.001
    x, y = np.meshgrid(np.arange(-b, b, step) + 0.5 * step, np.arange(0, period, step) + 0.5 * step)
    h = math.tan(math.radians(angle)) * (b - np.abs(x))
    pts = np.column_stack([x.ravel(), y.ravel(), h.ravel() - 0.5 * step])
    m = measure_ridge_angle(
        pts, radii=0.5 * step, bin_width=2 * step, period_y=(0.0, period), n_segments=1,
        axis_x=0.0, floor_z=0.0, base_half_width=b,
    )
    assert abs(m.fixed_base_angle_deg - angle) < 0.3, m.fixed_base_angle_deg
    assert abs(m.angle_deg - angle) < 0.3, m.angle_deg


def test_too_small_a_pile_says_so_and_how_to_fix_it():
    # a 27-sphere mound: 3 stacked in the middle, rings of 8 and 16 around; each of the 8 sectors
    # holds 3 flank points, fewer than the 4 a slope fit needs
    a8, a16 = np.arange(8) * np.pi / 4 + 0.1, np.arange(16) * np.pi / 8 + 0.05
    pts = np.vstack([[[0, 0, 0.005], [0, 0, 0.015], [0, 0, 0.025]],
                     np.column_stack([0.01 * np.cos(a8), 0.01 * np.sin(a8), np.full(8, 0.012)]),
                     np.column_stack([0.02 * np.cos(a16), 0.02 * np.sin(a16), np.full(16, 0.005)])])
    with pytest.raises(InputError, match="give more particles .--count"):
        measure_repose_angle(pts, 0.005)
