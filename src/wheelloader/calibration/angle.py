"""Angle of repose measured from the final free surface of a pile (a point cloud).

Method (what :func:`measure_repose_angle` does, step by step)
------------------------------------------------------------
1. **Axis and floor.** The pile axis is the vertical line through ``center``
   (default: the horizontal centroid of the points, which is the axis of a
   symmetric pile); the floor is ``floor_z`` (default: the lowest point).
2. **Polar coordinates.** Each point gets its horizontal distance ``r`` from the
   axis, its azimuth ``phi`` and its height ``h = z - floor_z`` [m].
3. **Free surface.** The floor plan is divided into square columns of width
   ``bin_width`` [m] (default: the mean particle diameter); the highest point
   of every column is a surface point, with its own ``(r, h)``. Columns of
   equal area matter: the top particle of a column lies on average the same
   depth below the true surface everywhere, so the flank slope is unbiased
   (rings of equal width would hold more particles far from the axis and put
   the surface there systematically higher, flattening the angle).
   Each surface point is assigned to one of ``n_sectors`` equal azimuthal
   sectors.
4. **Flank only.** The plateau at the top (a lifted cylinder often leaves one)
   and the toe at the floor (a thin spread layer) are not part of the slope:
   only surface points with ``max(lower_fraction * H, toe_height) < h <
   upper_fraction * H`` locate the flank, ``H`` being the pile height (the
   highest surface point above the floor). Defaults 0.15, 0.85 and two column
   widths (two particle diameters: the layer that spreads over the plate).
   Because cutting by height truncates the scatter of ``h`` and so flattens a
   fitted slope, the flank is then re-selected by *radius*: the radii where
   the first fitted line crosses those two heights (twice, step 5).
5. **Robust fit per sector.** ``h = a - s r`` is fitted with the Theil-Sen
   estimator (median of pairwise slopes, breakdown point 29 %), so a few
   particles sitting on the flank or missing from it do not tilt the line. The
   sector angle is ``atan(s)``. A sector with fewer than ``min_points`` flank
   points gives no angle (reported as NaN and left out of the mean).
6. **Result.** ``angle_deg`` = mean of the sector angles, ``spread_deg`` =
   their sample standard deviation (ddof = 1): the azimuthal asymmetry of the
   pile, the figure to quote next to the mean.

Sphere centres or sphere tops may be used: on a straight flank both lie on
parallel lines, so the slope (the angle) is the same. The check in
``tests/calibration/test_angle.py`` measures synthetic cones of 25, 35 and 45
degrees (with noise, a plateau, a toe and an azimuthal variation of the angle)
to within 0.3 degree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import theilslopes

from ..errors import InputError
from ..results import Result

__all__ = [
    "ReposeAngleMeasurement",
    "RidgeAngleMeasurement",
    "measure_repose_angle",
    "measure_ridge_angle",
    "probe_surface",
    "surface_points",
]


@dataclass(frozen=True)
class ReposeAngleMeasurement(Result):
    """Angle of repose of one pile.

    ``angle_deg`` mean over sectors [deg]; ``spread_deg`` standard deviation over
    sectors [deg]; ``sector_angles_deg`` one value per sector (NaN where the
    flank had too few points); ``height_m`` pile height above the floor [m];
    ``center_m`` the axis (x, y) [m]; ``surface_points`` number of surface
    points used in the fits.
    """

    angle_deg: float
    spread_deg: float
    sector_angles_deg: np.ndarray = field(repr=False)
    height_m: float
    center_m: tuple[float, float]
    surface_points: int



def _flank_band_and_bin_width(pts, radii, bin_width, lower_fraction, upper_fraction) -> float:
    """Check the flank band fractions; the column width [m]: ``bin_width`` or one mean diameter."""
    if not (0.0 <= lower_fraction < upper_fraction <= 1.0):
        raise InputError(field="lower_fraction/upper_fraction", value=(lower_fraction, upper_fraction),
                         allowed="0 <= lower_fraction < upper_fraction <= 1")
    if bin_width is None:
        if radii is None:
            raise InputError(field="bin_width", value=None, allowed="give bin_width [m] or the radii")
        rad = np.broadcast_to(np.asarray(radii, dtype=float), (pts.shape[0],))
        if not np.all(rad > 0):
            raise InputError(field="radii", value=float(rad.min()), allowed="all radii must be > 0 m")
        bin_width = 2.0 * float(rad.mean())
    return bin_width


def _check_points(points: np.ndarray) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise InputError(field="points", value=f"shape {pts.shape}", allowed="must be an (n, 3) array [m]")
    if pts.shape[0] < 10:
        raise InputError(field="points", value=f"{pts.shape[0]} points",
                         allowed="a pile needs at least 10 points")
    if not np.all(np.isfinite(pts)):
        raise InputError(field="points", value="non-finite entries", allowed="all coordinates finite")
    return pts


def surface_points(
    points: np.ndarray,
    *,
    bin_width: float,
    n_sectors: int = 8,
    center: tuple[float, float] | None = None,
    floor_z: float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[float, float], float]:
    """Free-surface points of a pile: the highest point of every square column.

    Returns ``(sector, r, h, center, floor_z)``: the sector index, radial
    distance [m] and height above the floor [m] of each surface point, the axis
    used and the floor height [m]. Steps 1-3 of the module's method.
    """
    pts = _check_points(points)
    if not (bin_width > 0 and math.isfinite(bin_width)):
        raise InputError(field="bin_width", value=bin_width, allowed="must be > 0 m")
    if center is None:
        center = (float(pts[:, 0].mean()), float(pts[:, 1].mean()))
    if floor_z is None:
        floor_z = float(pts[:, 2].min())
    dx = pts[:, 0] - center[0]
    dy = pts[:, 1] - center[1]
    r = np.hypot(dx, dy)
    phi = np.mod(np.arctan2(dy, dx), 2.0 * np.pi)
    h = pts[:, 2] - floor_z
    sector = np.minimum((phi / (2.0 * np.pi) * n_sectors).astype(np.int64), n_sectors - 1)
    ix = np.floor((pts[:, 0] - pts[:, 0].min()) / bin_width).astype(np.int64)
    iy = np.floor((pts[:, 1] - pts[:, 1].min()) / bin_width).astype(np.int64)
    cell = ix * (int(iy.max()) + 1) + iy
    # highest point per column: sort by (column, -h) and take the first of each column
    order = np.lexsort((-h, cell))
    first = np.ones(order.size, dtype=bool)
    first[1:] = cell[order][1:] != cell[order][:-1]
    top = order[first]
    return sector[top], r[top], h[top], (float(center[0]), float(center[1])), float(floor_z)


def measure_repose_angle(
    points: np.ndarray,
    radii: np.ndarray | float | None = None,
    *,
    n_sectors: int = 8,
    bin_width: float | None = None,
    center: tuple[float, float] | None = None,
    floor_z: float | None = None,
    lower_fraction: float = 0.15,
    upper_fraction: float = 0.85,
    toe_height: float | None = None,
    min_points: int = 4,
) -> ReposeAngleMeasurement:
    """Measure the angle of repose of a pile from its particle positions.

    ``points`` (n, 3) sphere centres [m] (z up); ``radii`` (n,) or a scalar [m],
    used only to set the default column width (mean diameter); ``bin_width`` the
    column width [m] (required when ``radii`` is None; not smaller than a particle
    diameter, or a column can miss its top particle and report a deep one); ``toe_height`` [m]
    the layer above the floor never counted as flank (default 2 ``bin_width``); ``n_sectors`` azimuthal
    sectors (>= 3); ``lower_fraction``/``upper_fraction`` the band of pile
    height that counts as flank (toe and plateau excluded). The method is in
    the module docstring. Raises InputError for bad arguments or when no sector
    has enough flank points.
    """
    pts = _check_points(points)
    if int(n_sectors) != n_sectors or n_sectors < 3:
        raise InputError(field="n_sectors", value=n_sectors, allowed="an integer >= 3")
    bin_width = _flank_band_and_bin_width(pts, radii, bin_width, lower_fraction, upper_fraction)
    sector, r, h, center_used, _ = surface_points(
        pts, bin_width=bin_width, n_sectors=int(n_sectors), center=center, floor_z=floor_z
    )
    height = float(h.max())
    if height <= 0:
        raise InputError(field="points", value="flat cloud", allowed="a pile with positive height")
    toe = 2.0 * bin_width if toe_height is None else float(toe_height)
    angles = np.full(int(n_sectors), np.nan)
    used = 0
    lo_h = max(lower_fraction * height, toe)
    hi_h = upper_fraction * height
    for s in range(int(n_sectors)):
        in_sector = sector == s
        angle, n_used = _theil_sen_flank(r[in_sector], h[in_sector], lo_h, hi_h, min_points)
        if angle is not None:
            angles[s] = angle
            used += n_used
    valid = angles[np.isfinite(angles)]
    if valid.size == 0:
        raise InputError(field="points", value=f"{pts.shape[0]} points", allowed=(
            f"a pile large enough to measure: no sector has {min_points} points on its flank "
            "(too few particles, or they spread flat); give more particles (--count, or "
            "repose_test.count in the material file)"))
    spread = float(np.std(valid, ddof=1)) if valid.size > 1 else 0.0
    return ReposeAngleMeasurement(
        angle_deg=float(valid.mean()),
        spread_deg=spread,
        sector_angles_deg=angles,
        height_m=height,
        center_m=center_used,
        surface_points=used,
    )


# ----------------------------------------------------------------------------- ridge (slice) geometry
@dataclass(frozen=True)
class RidgeAngleMeasurement(Result):
    """Angle of repose of a long ridge heap in a periodic slice (ridge axis along y).

    ``angle_deg`` mean over all (y-segment, flank) fits [deg]; ``spread_deg`` their sample
    standard deviation [deg]; ``sem_deg`` = spread / sqrt(fits) [deg] (a lower bound of the
    standard error: neighbouring segments are not fully independent);
    ``flank_angles_deg`` (2, n_segments) one value per flank (row 0: x < axis, row 1:
    x > axis) and segment, NaN where too few flank points; ``left_deg``/``right_deg`` the
    mean per flank [deg]; ``height_m`` ridge height above the base [m] (median over
    segments of the highest surface point); ``axis_x_m`` the ridge axis [m];
    ``surface_points`` surface points used in the fits; with a fixed base of half-width b
    (``base_half_width``): ``cross_section_m2`` the area A [m^2] under the y-averaged
    surface over the base and ``fixed_base_angle_deg`` = atan(A / b^2) [deg], the angle of
    the triangular ridge of the same cross-section on the same base (NaN without a base).
    """

    angle_deg: float
    spread_deg: float
    sem_deg: float
    flank_angles_deg: np.ndarray = field(repr=False)
    left_deg: float
    right_deg: float
    height_m: float
    axis_x_m: float
    surface_points: int
    fixed_base_angle_deg: float = math.nan
    cross_section_m2: float = math.nan

    @property
    def fits(self) -> int:
        """Number of (segment, flank) fits that gave an angle."""
        return int(np.count_nonzero(np.isfinite(self.flank_angles_deg)))



def probe_surface(
    points: np.ndarray,
    radii: np.ndarray,
    *,
    probe_radius: float,
    spacing: float,
    period_y: tuple[float, float],
    x_range: tuple[float, float],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Free surface of a sphere packing sampled by a falling probe sphere (periodic in y).

    On a square grid of ``spacing`` [m] over ``x_range`` x ``period_y`` [m], a probe of
    ``probe_radius`` [m] is lowered until it touches a sphere: its centre height there is
    ``max_i z_i + sqrt((r_i + r_p)^2 - rho_i^2)`` over the spheres at horizontal distance
    ``rho_i < r_i + r_p``. Unlike the top sphere of a column, this surface is defined
    everywhere and sampled finely, so its roughness is the packing's, not the sampling's.
    Returns ``(x, y, h)`` [m] of the grid points that touch a sphere.
    """
    from scipy.spatial import cKDTree

    y_lo, y_hi = period_y
    period = y_hi - y_lo
    x0, x1 = x_range
    gx = np.arange(x0 + 0.5 * spacing, x1, spacing)
    ny = max(int(round(period / spacing)), 1)
    gy = y_lo + (np.arange(ny) + 0.5) * period / ny
    gxx, gyy = np.meshgrid(gx, gy, indexing="ij")
    grid = np.column_stack([gxx.ravel(), gyy.ravel()])
    # cKDTree's periodic box needs coordinates in [0, boxsize): x is shifted and given a box wide
    # enough never to wrap
    shift_x = min(float(points[:, 0].min()), x0) - 1.0
    span_x = max(float(points[:, 0].max()), x1) - shift_x + 2.0
    xy = np.column_stack([points[:, 0] - shift_x, np.mod(points[:, 1] - y_lo, period)])
    q = np.column_stack([grid[:, 0] - shift_x, np.mod(grid[:, 1] - y_lo, period)])
    tree = cKDTree(xy, boxsize=[2.0 * span_x, period])
    reach = float(radii.max()) + probe_radius
    h = np.full(len(grid), -np.inf)
    for k, nb in enumerate(tree.query_ball_point(q, reach)):
        if not nb:
            continue
        nb = np.asarray(nb)
        dx = xy[nb, 0] - q[k, 0]
        dy = xy[nb, 1] - q[k, 1]
        dy -= period * np.round(dy / period)
        contact = (radii[nb] + probe_radius) ** 2 - dx * dx - dy * dy
        ok = contact > 0
        if np.any(ok):
            h[k] = float(np.max(points[nb[ok], 2] + np.sqrt(contact[ok])))
    hit = np.isfinite(h)
    return grid[hit, 0], grid[hit, 1], h[hit]


def _theil_sen_flank(dist: np.ndarray, h: np.ndarray, lo_h: float, hi_h: float, min_points: int):
    """Slope angle [deg] of h = a - s dist by Theil-Sen, flank located by height then re-selected
    by distance (step 5 of the module method); None when too few points."""
    sel = (h > lo_h) & (h < hi_h)
    if np.count_nonzero(sel) < min_points or np.ptp(dist[sel]) <= 0:
        return None, 0
    slope, intercept = theilslopes(h[sel], dist[sel])[:2]
    # the height cut truncates the scatter of h and flattens the slope: re-select by distance
    for _ in range(2):
        if slope >= 0:
            break
        d_top = (intercept - hi_h) / -slope
        d_toe = (intercept - lo_h) / -slope
        by_d = (dist > d_top) & (dist < d_toe)
        if np.count_nonzero(by_d) < min_points or np.ptp(dist[by_d]) <= 0:
            break
        sel = by_d
        slope, intercept = theilslopes(h[sel], dist[sel])[:2]
    return math.degrees(math.atan(max(-slope, 0.0))), int(np.count_nonzero(sel))


def _ridge_surface(pts, radii, bin_width, period_y, n_segments, axis, base, surface):
    """Free-surface points of a ridge: (distance x - axis [m], height above the base [m],
    y-segment index), by the probe sphere or the column tops (:func:`measure_ridge_angle`)."""
    y_lo, y_hi = period_y
    period = y_hi - y_lo
    y = y_lo + np.mod(pts[:, 1] - y_lo, period)
    if surface == "probe":
        rad = (
            np.full(pts.shape[0], 0.5 * bin_width)
            if radii is None
            else np.broadcast_to(np.asarray(radii, dtype=float), (pts.shape[0],)).copy()
        )
        r_probe = float(rad.mean())
        sx, sy, sh = probe_surface(
            pts, rad, probe_radius=r_probe, spacing=0.25 * bin_width, period_y=(y_lo, y_hi),
            x_range=(float(pts[:, 0].min()), float(pts[:, 0].max())),
        )
        # the probe centre rides r_probe above the surface, the sphere centres one radius below:
        # shift so a sphere centre and the surface above it differ by no more than on the flat
        xs, hs = sx - axis, sh - r_probe - rad.mean() - base
        seg = np.minimum(((sy - y_lo) / period * n_segments).astype(np.int64), n_segments - 1)
    else:
        h = pts[:, 2] - base
        n_cols_y = max(int(round(period / bin_width)), 1)  # columns tile the period exactly
        iy = np.minimum(((y - y_lo) / period * n_cols_y).astype(np.int64), n_cols_y - 1)
        ix = np.floor((pts[:, 0] - axis) / bin_width).astype(np.int64)
        ix -= ix.min()
        cell = ix * n_cols_y + iy
        order = np.lexsort((-h, cell))
        first = np.ones(order.size, dtype=bool)
        first[1:] = cell[order][1:] != cell[order][:-1]
        top = order[first]
        xs, hs = pts[top, 0] - axis, h[top]
        seg = np.minimum(iy[top] * n_segments // n_cols_y, n_segments - 1)
    return xs, hs, seg


def _fixed_base_section(xs, hs, b, bin_width, radii) -> tuple[float, float]:
    """Cross-section A [m^2] of the y-averaged sphere-top profile over the base [-b, b] and the
    fixed-base angle atan(A / b^2) [deg] (:func:`measure_ridge_angle`)."""
    strip = 0.25 * bin_width
    edges = np.arange(-b, b + 0.5 * strip, strip)
    which = np.digitize(xs, edges) - 1
    inside = (which >= 0) & (which < edges.size - 1)
    # the material's surface is the sphere tops, one mean radius above the centre-level heights
    r_top = 0.5 * bin_width if radii is None else float(np.mean(radii))
    tops = np.clip(hs[inside] + r_top, 0.0, None)
    sums = np.bincount(which[inside], weights=tops, minlength=edges.size - 1)
    counts = np.bincount(which[inside], minlength=edges.size - 1)
    # a strip with no surface point (nothing on the base there) holds no material
    mean_h = np.divide(sums, counts, out=np.zeros_like(sums), where=counts > 0)
    area = float(np.sum(mean_h * np.diff(edges)))
    fixed_angle = math.degrees(math.atan(area / b**2))
    return area, fixed_angle


def _check_ridge_options(
    pts: np.ndarray,
    radii: np.ndarray | float | None,
    period_y: tuple[float, float],
    n_segments: int,
    bin_width: float | None,
    lower_fraction: float,
    upper_fraction: float,
    base_half_width: float | None,
    surface: str,
) -> tuple[float, float, float]:
    """The checked period (y_lo, y_hi) [m] and column width [m] of :func:`measure_ridge_angle`;
    InputError for a bad segment count, period, width, fixed base half-width or ``surface``."""
    if int(n_segments) != n_segments or n_segments < 1:
        raise InputError(field="n_segments", value=n_segments, allowed="an integer >= 1")
    y_lo, y_hi = (float(v) for v in period_y)
    if not (math.isfinite(y_lo) and math.isfinite(y_hi) and y_hi > y_lo):
        raise InputError(field="period_y", value=period_y, allowed="(y_lo, y_hi) with y_hi > y_lo [m]")
    bin_width = _flank_band_and_bin_width(pts, radii, bin_width, lower_fraction, upper_fraction)
    if not (bin_width > 0 and math.isfinite(bin_width)):
        raise InputError(field="bin_width", value=bin_width, allowed="must be > 0 m")
    if base_half_width is not None and not (math.isfinite(base_half_width) and base_half_width > 0):
        raise InputError(field="base_half_width", value=base_half_width, allowed="must be > 0 m")
    if surface not in ("probe", "columns"):
        raise InputError(field="surface", value=surface, allowed="'probe' or 'columns'")
    period = y_hi - y_lo
    if period < n_segments * bin_width:
        raise InputError(field="n_segments", value=n_segments,
                         allowed=f"at most period / bin_width = {period / bin_width:.3g} segments")
    return y_lo, y_hi, bin_width


def _ridge_flank_fits(xs, hs, seg, n_segments: int, lo_h: float, hi_h: float, min_points: int):
    """Theil-Sen flank angles [deg] (2, n_segments) (row 0: x < axis, row 1: x > axis; NaN where
    no fit) of the surface points in the height band [lo_h, hi_h] [m], and how many were used."""
    angles = np.full((2, n_segments), np.nan)
    used = 0
    for s in range(n_segments):
        for side, on_side in enumerate((xs < 0, xs > 0)):
            sel = (seg == s) & on_side
            angle, n_used = _theil_sen_flank(np.abs(xs[sel]), hs[sel], lo_h, hi_h, min_points)
            if angle is not None:
                angles[side, s] = angle
                used += n_used
    return angles, used


def measure_ridge_angle(
    points: np.ndarray,
    radii: np.ndarray | float | None = None,
    *,
    period_y: tuple[float, float],
    n_segments: int = 8,
    bin_width: float | None = None,
    axis_x: float | None = None,
    floor_z: float | None = None,
    lower_fraction: float = 0.15,
    upper_fraction: float = 0.85,
    toe_height: float | None = None,
    min_points: int = 4,
    surface: str = "probe",
    base_half_width: float | None = None,
) -> RidgeAngleMeasurement:
    """Measure the repose angle of a ridge heap (ridge along y) in a slice periodic in y.

    ``points`` (n, 3) sphere centres [m], z up; ``period_y`` (y_lo, y_hi) the periodic
    interval [m] (points are wrapped into it); ``n_segments`` equal y-segments (>= 1);
    ``radii`` [m] set the default column width (mean diameter); ``bin_width`` the column
    width [m]; ``axis_x`` the ridge axis [m] (default: the centroid x); ``floor_z`` the
    base [m] (default: the lowest point); ``toe_height`` [m] the layer above the base never
    counted as flank (default one column width); ``lower_fraction``/``upper_fraction`` the
    flank band as shares of the ridge height (toe and plateau excluded); ``surface``
    ``"probe"`` (default) or ``"columns"``; ``base_half_width`` b [m] of a fixed base
    centred on the axis, for the fixed-base angle.

    Method: the same steps as :func:`measure_repose_angle` with the distance ``|x - axis|``
    in place of the radius. Free surface: ``"columns"`` the highest point of every square
    column of width ``bin_width`` (y columns counted from ``y_lo``, so they tile the period);
    ``"probe"`` the :func:`probe_surface` of a probe sphere of the mean particle radius on a
    grid of ``bin_width / 4`` (a finer, smoother sample of the same surface: the column tops
    scatter by about 0.45 diameters about the flank, the probe surface by less, and every
    part of the flank is sampled). The surface points are split into ``n_segments``
    y-segments and two flanks (x below/above the axis); per segment and flank a Theil-Sen
    line h = a - s |x - axis| through the surface points between
    ``max(lower_fraction H, toe)`` and ``upper_fraction H`` (H the ridge height), then
    re-selected by distance; angle = atan(s). Reported: mean and sample standard deviation
    over all fits. Fixed base (``base_half_width`` b given): the surface heights are
    averaged along y in strips of width ``bin_width / 4`` across the base, the area A
    under that mean profile of the sphere tops (the material's surface, one mean radius
    above the centres; negative heights counted as 0) gives the fixed-base angle
    atan(A / b^2) - an integral over the whole ridge, so it scatters far less between
    realizations than the flank fits (docs/validation-calibration.md, section 5).
    Raises InputError for bad arguments or when no fit is possible (with a fixed base: the
    flank statistics are then NaN and only the fixed-base angle is reported).
    """
    pts = _check_points(points)
    y_lo, y_hi, bin_width = _check_ridge_options(
        pts, radii, period_y, n_segments, bin_width, lower_fraction, upper_fraction, base_half_width, surface
    )
    axis = float(pts[:, 0].mean()) if axis_x is None else float(axis_x)
    base = float(pts[:, 2].min()) if floor_z is None else float(floor_z)
    xs, hs, seg = _ridge_surface(pts, radii, bin_width, (y_lo, y_hi), int(n_segments), axis, base, surface)
    seg_tops = [hs[seg == s].max() for s in range(int(n_segments)) if np.any(seg == s)]
    height = float(np.median(seg_tops))
    if height <= 0:
        raise InputError(field="points", value="flat cloud", allowed="a ridge with positive height")
    toe = bin_width if toe_height is None else float(toe_height)
    lo_h = max(lower_fraction * height, toe)
    hi_h = upper_fraction * height
    angles, used = _ridge_flank_fits(xs, hs, seg, int(n_segments), lo_h, hi_h, min_points)
    valid = angles[np.isfinite(angles)]
    if valid.size == 0 and base_half_width is None:
        raise InputError(field="points", value=f"{pts.shape[0]} points",
                         allowed=f"no segment flank has {min_points} flank points; is this a ridge?")
    # on a fixed base a ridge too low for a flank fit still has a cross-section (flank angle NaN)
    spread = float(np.std(valid, ddof=1)) if valid.size > 1 else (0.0 if valid.size else math.nan)
    side_mean = [float(np.nanmean(row)) if np.any(np.isfinite(row)) else math.nan for row in angles]
    area = fixed_angle = math.nan
    if base_half_width is not None:
        area, fixed_angle = _fixed_base_section(xs, hs, float(base_half_width), bin_width, radii)
    return RidgeAngleMeasurement(
        angle_deg=float(valid.mean()) if valid.size else math.nan,
        spread_deg=spread,
        sem_deg=spread / math.sqrt(valid.size) if valid.size else math.nan,
        flank_angles_deg=angles,
        left_deg=side_mean[0],
        right_deg=side_mean[1],
        height_m=height,
        axis_x_m=axis,
        surface_points=used,
        fixed_base_angle_deg=fixed_angle,
        cross_section_m2=area,
    )
