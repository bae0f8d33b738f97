"""An analytic model of the force on a loader bucket driven into a pile (SI units).

The paper ("Research on Shovel-Force Prediction and Power-Matching Optimization of a
Large-Tonnage Electric Wheel Loader", Applied Sciences 2024, section 4) splits the shovel force
into F1 the insertion force (cutting edge and lip penetrating), F2 the force on the bucket floor,
F3 the weight of the material in the bucket, F4 the friction of the material on the bucket's
inner wall and F5 the sliding on the failure (slip) surface, but gives no formula for them. This
module builds them on the fundamental earthmoving equation (Reece 1964; McKyes & Ali 1977;
McKyes 1985, *Soil Cutting and Tillage*, ch. 4), coded in
:func:`wheelloader.shovel.earthmoving.fundamental_earthmoving` and reused here, so that one
evaluation takes a fraction of a millisecond and can stand beside the DEM
(:func:`wheelloader.shovel.simulate`) and the empirical Eq. 1 (:mod:`wheelloader.empirical`).

Set-up (the S1 pass of PAPER section 2): the bucket floor level on the ground, driven
horizontally (the paper's travel angle to the horizontal is 0) with its cutting edge at
``insertion_depth`` L beyond the toe of a pile whose face rises at ``face_angle_deg`` theta to a
level top at ``pile_height`` H_p (None: a face without a top). World x from the toe along the
travel, z up from the ground; the inner floor line and the cutting-edge tip lie on the ground
(the plate thickness under them is neglected). The undisturbed surface is
``s(x) = min(x tan theta, H_p)`` for x >= 0.

Formulas (w = ``machine.bucket_width`` the inner width B, g = :data:`~wheelloader.constants.GRAVITY`,
mu_w = tan delta):

* cutting depth, the height of material above the edge (the paper's H): ``d = s(L) =
  min(L tan theta, H_p)``;
* the wedge ahead of the lip: the earthmoving equation with depth d, width w, the bucket as a
  blade at rake alpha (default: the angle of its strike plane, from the cutting edge to the top
  edge of the back, to the horizontal floor: the bucket and its load present that face to the
  pile), soil-tool friction delta, c = c_a = q = 0::

      F = rho g d^2 N_g(beta*) w,   H = F sin(alpha + delta),   V = F cos(alpha + delta)

  The wedge is in equilibrium under its weight, the blade force and the reaction of the ground
  below the failure plane (rising at beta* from the edge), whose normal part N and friction part
  T = N tan phi carry H: ``H = N sin beta* + T cos beta*``. Hence

      F5 = T cos beta* = H sin phi cos beta* / sin(beta* + phi)      (sliding on the failure plane)
      F1 = N sin beta* + F1_edges,  N sin beta* = H cos phi sin beta* / sin(beta* + phi)

  (the passive thrust the advancing lip raises in the wedge), plus the front edges of the two
  side plates (thickness t = ``plate_thickness``) pushing through the pile against Rankine's
  passive pressure: ``F1_edges = 2 K_p rho g t integral_edge (s(x) - z)+ dl`` with
  ``K_p = (1 + sin phi) / (1 - sin phi)`` (Rankine 1857);
* ``F2 = mu_w max(V, 0)``: the floor carries the wedge's downward thrust V on the bucket's face
  to the material beneath it and slides on it;
* ``F3 = mu_w W_p``, ``W_p = rho g V_p``, ``V_p = min(w integral_0^L s(x) dx, V_heaped)``: the
  material the bucket has swept (the pile section behind the edge), at most the ISO 7546 heaped
  capacity ``machine.bucket.capacity.heaped_m3``, slides in over the floor under its own weight.
  The field ``payload_weight_N`` is this horizontal share (the friction of the payload on the
  floor), not the weight; the weight W_p enters ``vertical_force_N``;
* ``F4 = 2 x 2 x mu_w K0 rho g integral_plate (s(x) - z)+ dA``: both faces of both side plates
  (the profile between the inner surface and the strike line) carry Jaky's at-rest lateral stress
  ``K0 rho g (s - z)`` with ``K0 = 1 - sin phi`` (Jaky 1944), which mobilises wall friction
  against the travel (the earth-pressure rule of :func:`wheelloader.shovel.measure.side_plate_load`,
  at a level floor and horizontal travel);
* shovel force (resistance opposing travel) ``F1 + F2 + F3 + F4 + F5``; vertical force
  (positive down on the bucket) ``V + W_p``.

Symbols and parameters:

======  ==========================================  ===========================================
symbol  meaning                                     parameter [unit]
======  ==========================================  ===========================================
L       insertion depth of the edge past the toe    ``insertion_depth`` [m]
theta   pile face angle from the horizontal         ``face_angle_deg`` [deg]
H_p     pile height (level top)                     ``pile_height`` [m] (None: unbounded)
rho     bulk density of the pile                    ``bulk_density`` [kg/m^3]
phi     internal friction angle of the material     ``friction_angle_deg`` [deg]
delta   material-steel (bucket) friction angle      ``wall_friction_angle_deg`` [deg]
alpha   rake of the bucket as a blade               ``rake_angle_deg`` [deg] (None: strike plane)
w       bucket inner width                          ``machine.bucket_width`` [m]
L1      floor length (bucket depth)                 ``machine.bucket_depth`` [m] (in the profile)
t       plate (side-plate edge) thickness           ``machine.config.bucket.plate_thickness`` [m]
d       cutting depth (the paper's H)               ``inputs["cutting_depth"]`` [m]
beta*   failure-plane angle                         ``inputs["failure_angle_deg"]`` [deg]
======  ==========================================  ===========================================

(The paper's own alpha and beta, the travel and cutting-edge angles to the horizontal, are both
0 here: horizontal travel, level floor. At L = 0 every force is 0.)

The friction angle phi: the DEM's measure is the peak friction angle atan(max tau / sigma) of
the plane-strain direct-shear test of ``tests/shovel/test_blade_draft.py`` (``_direct_shear``:
a 0.45 m block of the settled bed, lower half-box fixed, upper frame moved at 0.05 m/s, normal
stress about 5 kPa); ``docs/validation-shovel.md`` records 42.8 deg for the example ore at
coarse-graining s = 4. Without one, :func:`material_parameters` takes the angle of repose
(assumption: for a cohesionless granular material phi is about the angle of repose, the friction
angle of the loose, poured state; a denser packing's peak angle is higher, so the fallback is
low), as :func:`~wheelloader.shovel.measure.side_plate_load` does.

Assumptions and limits: quasi-static (no inertia or velocity term: the moved material's
rho v^2 d w is neglected against its weight term rho g d^2 w); cohesionless, no surcharge; plane
strain times the bucket width, plus the side plates' earth-pressure share; the surface ahead of
the edge is taken level at the height d, as the earthmoving equation has it, while the real face
keeps rising ahead and makes the real wedge larger (the model reads low); the lateral stress on
the side plates uses the undisturbed surface; the lip's own bevel (height t, t << d) is
neglected; material swept once the back wall has entered the pile (L > L1) counts as payload up
to the heaped capacity; each part is counted once and the parts are added (the paper's
decomposition). The 2-D equation ignores side failure and under-predicts narrow tools (McKyes &
Ali 1977); Coetzee & Els (J. Terramech. 46 (2009) 217-227) found DEM excavator-bucket drag 20 %
low at the end of filling.

References: Reece, A. R. (1964) "The fundamental equation of earth-moving mechanics", Proc. Inst.
Mech. Eng. 179 (3F) 16-22; McKyes, E. & Ali, O. S. (1977) "The cutting of soil by narrow
blades", J. Terramech. 14 (2) 43-58; McKyes, E. (1985) *Soil Cutting and Tillage*, Elsevier,
ch. 4; Jaky, J. (1944) "The coefficient of earth pressure at rest", J. Soc. Hungarian Architects
and Engineers 78 (22) 355-358; Rankine, W. J. M. (1857) "On the stability of loose earth", Phil.
Trans. R. Soc. 147, 9-27; ISO 7546 (heaped capacity).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from scipy.optimize import brentq

from ..constants import GRAVITY
from ..errors import InputError
from ..results import Result
from ..validation import check_range
from .earthmoving import fundamental_earthmoving

__all__ = [
    "BucketForceBreakdown",
    "bucket_force",
    "force_along_insertion",
    "material_parameters",
    "SHARE_KEYS",
    "DEFAULT_SOLID_FRACTION",
]

#: keys of :attr:`BucketForceBreakdown.shares` (the paper's F1-F5, section 4)
SHARE_KEYS = ("F1_insertion", "F2_floor", "F3_payload_weight", "F4_wall_friction", "F5_failure_surface")

#: solid fraction [1] of a settled pile, for a bulk density from the particle density when no pile
#: or calibrated bulk density is at hand: between random loose (0.555, Onoda & Liniger, Phys. Rev.
#: Lett. 64 (1990) 2727) and random close packing (0.64, Scott & Kilgour, J. Phys. D 2 (1969)
#: 863) of spheres; an assumption for clumps
DEFAULT_SOLID_FRACTION = 0.6

_FORCE_KEYS = (
    "insertion_N",
    "floor_N",
    "payload_weight_N",
    "wall_friction_N",
    "failure_surface_N",
)


@dataclass(frozen=True)
class BucketForceBreakdown(Result):
    """The analytic shovel force at one insertion depth, split as in PAPER section 4 (SI units).

    ``insertion_depth`` [m]: L, the cutting edge past the toe of the pile. The horizontal
    resistances opposing travel [N]: ``insertion_N`` F1 (the lip's passive thrust in the wedge
    plus the side plates' front edges), ``floor_N`` F2 (the floor's friction under the wedge's
    downward thrust), ``payload_weight_N`` F3 (the horizontal share of the payload's weight: its
    friction on the floor, mu_w W_p; the weight W_p itself is in ``vertical_force_N``),
    ``wall_friction_N`` F4 (the side plates' earth-pressure friction), ``failure_surface_N`` F5
    (the friction on the failure plane); ``shovel_force_N`` [N] their sum; ``vertical_force_N``
    [N] the wedge's vertical thrust plus the payload weight, positive down on the bucket;
    ``shares`` each F_i over the sum (keys :data:`SHARE_KEYS`; all 0 when the sum is 0);
    ``inputs`` the parameters used (SI, angles in deg as named), those taken from the machine
    (``rake_angle_deg``, ``bucket_width``, ``floor_length``, ``plate_thickness``,
    ``heaped_capacity`` [m^3]) and the model's intermediate figures (``cutting_depth`` [m],
    ``failure_angle_deg``, ``payload_volume`` [m^3], ``payload_weight_total_N`` [N], ``K0`` and
    ``Kp`` [1]); switches as 1.0 / 0.0.
    """

    insertion_depth: float
    insertion_N: float
    floor_N: float
    payload_weight_N: float
    wall_friction_N: float
    failure_surface_N: float
    shovel_force_N: float
    vertical_force_N: float
    shares: dict[str, float]
    inputs: dict[str, float]


# ------------------------------------------------------------------------------ geometry
@dataclass(frozen=True)
class _Geometry:
    """What the model takes from a bucket (SI): profile relative to the cutting-edge tip."""

    width: float
    floor_length: float
    thickness: float
    heaped: float
    rake_deg: float
    plate: np.ndarray  # (k, 2) side-plate outline (x, z), tip at the origin, counter-clockwise
    edge: np.ndarray  # (e, 2) side-plate front edge from the tip to the top edge


_GEOMETRY: weakref.WeakKeyDictionary[Any, _Geometry] = weakref.WeakKeyDictionary()


def _geometry(machine: Any) -> _Geometry:
    bucket = getattr(machine, "bucket", None)
    design = getattr(getattr(machine, "config", None), "bucket", None)
    if bucket is None or design is None or not hasattr(bucket, "inner_profile"):
        raise InputError(
            field="machine",
            value=type(machine).__name__,
            allowed="a wheelloader.bucket.Machine (e.g. wheelloader.bucket.load_class('5t'))",
        )
    cached = _GEOMETRY.get(bucket)
    if cached is not None:
        return cached
    tip, top = bucket.cutting_edge, bucket.top_edge
    inner = bucket.inner_profile  # tip -> heel -> back wall -> spill guard top
    n_edge = 16 if design.side_plate_cutback > 0 else 1
    edge = bucket.strike_line(n_edge)  # tip -> top edge
    outline = np.vstack([inner, edge[::-1][1:-1]]) - tip
    x, z = outline[:, 0], outline[:, 1]
    if 0.5 * float(np.sum(x * np.roll(z, -1) - np.roll(x, -1) * z)) < 0.0:
        outline = outline[::-1].copy()
    geom = _Geometry(
        width=float(machine.bucket_width),
        floor_length=float(machine.bucket_depth),
        thickness=float(design.plate_thickness),
        heaped=float(bucket.capacity.heaped_m3),
        rake_deg=math.degrees(math.atan2(top[1] - tip[1], tip[0] - top[0])),
        plate=outline,
        edge=edge - tip,
    )
    _GEOMETRY[bucket] = geom
    return geom


def _clip(x: np.ndarray, z: np.ndarray, a: float, b: float, c: float) -> tuple[np.ndarray, np.ndarray]:
    """The parts of the polygons (rows of ``x``, ``z`` (m, k) [m]) where a x + b z <= c
    (Sutherland-Hodgman against one half-plane, all rows at once). Rows come back with 2k
    vertices: unused slots repeat the previous vertex (zero-length edges); empty rows are 0."""
    f = a * x + b * z - c
    inside = f <= 0.0
    xn, zn, fn = np.roll(x, -1, axis=1), np.roll(z, -1, axis=1), np.roll(f, -1, axis=1)
    crossing = inside != np.roll(inside, -1, axis=1)
    t = np.where(crossing, f / np.where(crossing, f - fn, 1.0), 0.0)
    m, k = x.shape
    ox, oz = np.empty((m, 2 * k)), np.empty((m, 2 * k))
    ox[:, 0::2], ox[:, 1::2] = x, x + t * (xn - x)
    oz[:, 0::2], oz[:, 1::2] = z, z + t * (zn - z)
    valid = np.empty((m, 2 * k), dtype=bool)
    valid[:, 0::2], valid[:, 1::2] = inside, crossing
    last = np.maximum.accumulate(np.where(valid, np.arange(2 * k), -1), axis=1)
    last = np.where(last < 0, last[:, -1:], last)  # slots before the first vertex: the cycle's last
    empty = last[:, -1] < 0
    last = np.maximum(last, 0)
    ox, oz = np.take_along_axis(ox, last, axis=1), np.take_along_axis(oz, last, axis=1)
    ox[empty] = 0.0
    oz[empty] = 0.0
    return ox, oz


def _linear_integral(x: np.ndarray, z: np.ndarray, ax: float, az: float, c: float) -> np.ndarray:
    """Integral of ax x + az z + c over each (counter-clockwise) polygon row [m^2 x the unit of
    the integrand]: area and first moments by the shoelace formula."""
    xn, zn = np.roll(x, -1, axis=1), np.roll(z, -1, axis=1)
    cross = x * zn - xn * z
    area = 0.5 * cross.sum(axis=1)
    mx = ((x + xn) * cross).sum(axis=1) / 6.0
    mz = ((z + zn) * cross).sum(axis=1) / 6.0
    return ax * mx + az * mz + c * area


def _plate_integral(geom: _Geometry, L: np.ndarray, tan_t: float, height: float) -> np.ndarray:
    """integral over one side-plate face of (s(x) - z)+ dA [m^3] at each insertion depth."""
    x = geom.plate[None, :, 0] + L[:, None]
    z = np.broadcast_to(geom.plate[None, :, 1], x.shape)
    if math.isinf(height):
        qx, qz = _clip(x, z, -tan_t, 1.0, 0.0)  # below the face line z <= x tan(theta)
        return _linear_integral(qx, qz, tan_t, -1.0, 0.0)
    crest = height / tan_t
    qx, qz = _clip(*_clip(x, z, -tan_t, 1.0, 0.0), 1.0, 0.0, crest)  # face part, x <= crest
    on_face = _linear_integral(qx, qz, tan_t, -1.0, 0.0)
    qx, qz = _clip(*_clip(x, z, 0.0, 1.0, height), -1.0, 0.0, -crest)  # top part, x >= crest
    return on_face + _linear_integral(qx, qz, 0.0, -1.0, height)


def _edge_integral(geom: _Geometry, L: np.ndarray, tan_t: float, height: float) -> np.ndarray:
    """integral along one side plate's front edge of (s(x) - z)+ dl [m^2] at each depth (the
    integrand is piecewise linear along each segment: trapezoids between its kinks, exact)."""
    p0, p1 = geom.edge[:-1], geom.edge[1:]
    dx, dz = p1[:, 0] - p0[:, 0], p1[:, 1] - p0[:, 1]
    length = np.hypot(dx, dz)
    x0 = p0[None, :, 0] + L[:, None]
    z0 = np.broadcast_to(p0[None, :, 1], x0.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        kinks = np.stack(
            [
                np.zeros_like(x0),
                np.ones_like(x0),
                (x0 * tan_t - z0) / (dz - dx * tan_t),  # s = x tan(theta) meets the edge
                (height / tan_t - x0) / dx,  # the crest
                (height - z0) / dz,  # the level top meets the edge
            ],
            axis=-1,
        )
    ts = np.sort(np.clip(np.nan_to_num(kinks, nan=0.0, posinf=1.0, neginf=0.0), 0.0, 1.0), axis=-1)
    xs = x0[..., None] + ts * dx[None, :, None]
    zs = z0[..., None] + ts * dz[None, :, None]
    g = np.maximum(np.minimum(xs * tan_t, height) - zs, 0.0)
    seg = 0.5 * ((g[..., 1:] + g[..., :-1]) * np.diff(ts, axis=-1)).sum(axis=-1)
    return (seg * length[None, :]).sum(axis=1)


# ------------------------------------------------------------------------------ model
@lru_cache(maxsize=4096)
def _wedge(rake_deg: float, phi_deg: float, delta_deg: float) -> tuple[float, float]:
    """(N_gamma, beta* [deg]) of the earthmoving equation at these angles (c = q = 0: both are
    independent of depth, width and density, so one solution serves every depth).

    N_gamma is :func:`fundamental_earthmoving`'s. Its bounded search leaves beta* within about
    1e-8 rad, harmless for the force (N_gamma is flat there) but first order in the F1/F5 split,
    so beta* is refined to the root of dN_gamma/dbeta = 0, i.e. of
    ``G = -D csc^2(beta) + (cot alpha + cot beta) sin(alpha + delta) csc^2(beta + phi)``,
    bracketed within 1e-3 deg of the search's result.
    """
    res = fundamental_earthmoving(1.0, 1.0, rake_deg, phi_deg, delta_deg, 1.0)
    a, f, ad = math.radians(rake_deg), math.radians(phi_deg), math.radians(rake_deg + delta_deg)

    def slope(beta: float) -> float:
        D = math.cos(ad) + math.sin(ad) / math.tan(beta + f)
        return (
            -D / math.sin(beta) ** 2
            + (1.0 / math.tan(a) + 1.0 / math.tan(beta)) * math.sin(ad) / math.sin(beta + f) ** 2
        )

    b0 = math.radians(res.failure_angle_deg)
    lo = max(b0 - math.radians(1e-3), 0.5 * b0)
    hi = min(b0 + math.radians(1e-3), 0.5 * (b0 + math.pi - ad - f))
    beta = b0
    if slope(lo) < 0.0 < slope(hi):
        beta = brentq(slope, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    return res.N_gamma, math.degrees(beta)


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(field=name, value=value, allowed="True or False")
    return bool(value)


def _parameters(
    machine: Any,
    bulk_density: float,
    friction_angle_deg: float,
    wall_friction_angle_deg: float,
    face_angle_deg: float,
    pile_height: float | None,
    rake_angle_deg: float | None,
    payload: bool,
    floor: bool,
    side_plates: bool,
) -> tuple[_Geometry, dict[str, float]]:
    geom = _geometry(machine)
    p = {
        "bulk_density": float(check_range("bulk_density", bulk_density, gt=0, unit="kg/m^3")),
        "friction_angle_deg": float(
            check_range("friction_angle_deg", friction_angle_deg, gt=0, lt=90, unit="deg")
        ),
        "wall_friction_angle_deg": float(
            check_range("wall_friction_angle_deg", wall_friction_angle_deg, ge=0, lt=90, unit="deg")
        ),
        "face_angle_deg": float(check_range("face_angle_deg", face_angle_deg, gt=0, lt=90, unit="deg")),
        "pile_height": math.inf
        if pile_height is None
        else float(check_range("pile_height", pile_height, gt=0, unit="m")),
        "rake_angle_deg": geom.rake_deg
        if rake_angle_deg is None
        else float(check_range("rake_angle_deg", rake_angle_deg, gt=0, le=90, unit="deg")),
        "payload": float(_flag("payload", payload)),
        "floor": float(_flag("floor", floor)),
        "side_plates": float(_flag("side_plates", side_plates)),
        "bucket_width": geom.width,
        "floor_length": geom.floor_length,
        "plate_thickness": geom.thickness,
        "heaped_capacity": geom.heaped,
    }
    return geom, p


def _forces(geom: _Geometry, L: np.ndarray, p: dict[str, float]) -> dict[str, np.ndarray]:
    """Every force of the model at the insertion depths ``L`` (1-D array [m]); see the module doc."""
    rho, height = p["bulk_density"], p["pile_height"]
    phi, delta, rake = p["friction_angle_deg"], p["wall_friction_angle_deg"], p["rake_angle_deg"]
    ng, beta = _wedge(rake, phi, delta)  # InputError when alpha + delta + phi leaves no wedge
    tan_t = math.tan(math.radians(p["face_angle_deg"]))
    mu_w = math.tan(math.radians(delta))
    w = geom.width
    # the wedge ahead of the lip: fundamental_earthmoving's F at depth d (same operations)
    d = np.minimum(L * tan_t, height)
    F = rho * GRAVITY * d * d * ng * w
    ad = math.radians(rake + delta)
    H = F * math.sin(ad)
    V = F * math.cos(ad)
    b, f = math.radians(beta), math.radians(phi)
    sin_bf = math.sin(b + f)
    sliding = H * (math.sin(f) * math.cos(b) / sin_bf)
    thrust = H * (math.cos(f) * math.sin(b) / sin_bf)
    # swept pile section behind the edge, at most the heaped capacity
    if math.isinf(height):
        swept = 0.5 * L * L * tan_t
    else:
        swept = np.where(L * tan_t <= height, 0.5 * L * L * tan_t, height * L - 0.5 * height * height / tan_t)
    volume = np.minimum(swept * w, geom.heaped) if p["payload"] else np.zeros_like(L)
    weight = rho * GRAVITY * volume
    sphi = math.sin(f)
    k0, kp = 1.0 - sphi, (1.0 + sphi) / (1.0 - sphi)
    if p["side_plates"]:
        edges = 2.0 * kp * rho * GRAVITY * geom.thickness * _edge_integral(geom, L, tan_t, height)
        walls = 4.0 * mu_w * k0 * rho * GRAVITY * _plate_integral(geom, L, tan_t, height)
    else:
        edges = walls = np.zeros_like(L)
    out = {
        "insertion_depth": L,
        "insertion_N": thrust + edges,
        "floor_N": mu_w * np.maximum(V, 0.0) if p["floor"] else np.zeros_like(L),
        "payload_weight_N": mu_w * weight,
        "wall_friction_N": walls,
        "failure_surface_N": sliding,
    }
    out["shovel_force_N"] = (
        out["insertion_N"] + out["floor_N"] + out["payload_weight_N"] + out["wall_friction_N"] + sliding
    )
    out["vertical_force_N"] = V + weight
    out["cutting_depth"] = d
    out["payload_volume"] = volume
    out["payload_weight_total_N"] = weight
    out["_beta"] = np.full_like(L, beta)
    out["_k"] = np.array([k0, kp])
    return out


def bucket_force(
    machine: Any,
    insertion_depth: float,
    *,
    bulk_density: float,
    friction_angle_deg: float,
    wall_friction_angle_deg: float,
    face_angle_deg: float,
    pile_height: float | None = None,
    rake_angle_deg: float | None = None,
    payload: bool = True,
    floor: bool = True,
    side_plates: bool = True,
) -> BucketForceBreakdown:
    """The analytic shovel force F1-F5 [N] of ``machine``'s bucket at one insertion depth (module doc).

    ``machine``: a :class:`wheelloader.bucket.Machine` (its bucket's width, profile, strike plane,
    plate thickness and heaped capacity are used); ``insertion_depth`` L [m] >= 0, the cutting
    edge past the toe; ``bulk_density`` rho [kg/m^3] > 0; ``friction_angle_deg`` phi in (0, 90)
    deg; ``wall_friction_angle_deg`` delta in [0, 90) deg (material on the bucket's steel);
    ``face_angle_deg`` theta in (0, 90) deg; ``pile_height`` H_p [m] > 0 (None: no level top);
    ``rake_angle_deg`` alpha in (0, 90] deg (None: the strike plane's angle); ``payload``,
    ``floor``, ``side_plates``: keep F3 (and the payload weight), F2, and F4 with the side
    plates' edges (all False: the plain blade of the earthmoving equation). Raises
    :class:`~wheelloader.errors.InputError` for non-physical input, including alpha + delta +
    phi >= 180 deg (no failure plane). Returns a :class:`BucketForceBreakdown`.
    """
    L = float(check_range("insertion_depth", insertion_depth, ge=0, unit="m"))
    geom, p = _parameters(
        machine,
        bulk_density,
        friction_angle_deg,
        wall_friction_angle_deg,
        face_angle_deg,
        pile_height,
        rake_angle_deg,
        payload,
        floor,
        side_plates,
    )
    out = _forces(geom, np.array([L]), p)
    forces = {k: float(out[k][0]) for k in (*_FORCE_KEYS, "shovel_force_N", "vertical_force_N")}
    total = forces["shovel_force_N"]
    shares = {
        key: (forces[name] / total if total > 0.0 else 0.0)
        for key, name in zip(SHARE_KEYS, _FORCE_KEYS, strict=True)
    }
    inputs = {
        "insertion_depth": L,
        **p,
        "cutting_depth": float(out["cutting_depth"][0]),
        "failure_angle_deg": float(out["_beta"][0]),
        "payload_volume": float(out["payload_volume"][0]),
        "payload_weight_total_N": float(out["payload_weight_total_N"][0]),
        "K0": float(out["_k"][0]),
        "Kp": float(out["_k"][1]),
    }
    return BucketForceBreakdown(insertion_depth=L, **forces, shares=shares, inputs=inputs)


def force_along_insertion(
    machine: Any,
    insertion: np.ndarray,
    *,
    bulk_density: float,
    friction_angle_deg: float,
    wall_friction_angle_deg: float,
    face_angle_deg: float,
    pile_height: float | None = None,
    rake_angle_deg: float | None = None,
    payload: bool = True,
    floor: bool = True,
    side_plates: bool = True,
) -> dict[str, np.ndarray]:
    """:func:`bucket_force` over an array of insertion depths [m] (>= 0), all depths at once.

    Keywords as :func:`bucket_force`. Returns arrays of the shape of ``insertion``:
    ``insertion_depth`` [m], ``insertion_N``, ``floor_N``, ``payload_weight_N``,
    ``wall_friction_N``, ``failure_surface_N``, ``shovel_force_N``, ``vertical_force_N`` [N]
    (the fields of :class:`BucketForceBreakdown`), ``cutting_depth`` [m] and ``payload_volume``
    [m^3].
    """
    L = np.asarray(insertion, dtype=float)
    shape = L.shape
    flat = L.ravel()
    if flat.size and not (np.all(np.isfinite(flat)) and float(flat.min()) >= 0.0):
        bad = flat[~(np.isfinite(flat) & (flat >= 0.0))][0]
        raise InputError(field="insertion", value=float(bad), allowed="insertion depths >= 0 m")
    geom, p = _parameters(
        machine,
        bulk_density,
        friction_angle_deg,
        wall_friction_angle_deg,
        face_angle_deg,
        pile_height,
        rake_angle_deg,
        payload,
        floor,
        side_plates,
    )
    out = _forces(geom, flat, p)
    keys = (
        "insertion_depth",
        *_FORCE_KEYS,
        "shovel_force_N",
        "vertical_force_N",
        "cutting_depth",
        "payload_volume",
    )
    return {k: np.array(out[k]).reshape(shape) for k in keys}


def material_parameters(
    material: Any, pile: Any = None, *, friction_angle_deg: float | None = None
) -> dict[str, float]:
    """The material keywords of :func:`bucket_force` from a bulk material and, if given, its pile.

    ``material``: a :class:`wheelloader.calibration.material.BulkMaterial`; ``pile``: a
    :class:`wheelloader.shovel.pile.Pile` of it. Returns (SI, angles in deg):

    * ``wall_friction_angle_deg`` = atan(mu), mu the static friction of the material's
      ``bucket`` section if it has one, else of its ``wall`` (the bucket is steel);
    * ``bulk_density`` [kg/m^3]: the pile's measured interior density; else the calibrated
      record's ``bulk_density_kg_m3`` target; else :data:`DEFAULT_SOLID_FRACTION` times the
      particle density;
    * ``face_angle_deg``: the pile's settled face; else the face a heap of the material stands
      at (:func:`~wheelloader.shovel.default_pile_spec`: the calibrated repose angle, else the
      :class:`~wheelloader.shovel.PileSpec` default);
    * ``friction_angle_deg`` phi: the argument (the DEM measure is the peak angle of a
      plane-strain direct shear test, see the module doc); else the angle of repose (assumption
      phi ~ repose for a cohesionless material): a heap pile's settled face, else the calibrated
      ``repose_angle_deg`` target, else the PileSpec default face angle;
    * ``pile_height`` [m] when a pile is given.
    """
    from .pile import PileSpec, _face_angle_target

    for name in ("wall", "material"):
        if not hasattr(material, name):
            raise InputError(
                field="material",
                value=type(material).__name__,
                allowed="a wheelloader.calibration.material.BulkMaterial",
            )
    bucket = getattr(material, "bucket", None)
    mu = float(bucket.static_friction if bucket is not None else material.wall.static_friction)
    targets = dict(getattr(getattr(material, "calibrated", None), "targets", None) or {})
    repose = targets.get("repose_angle_deg")
    heap_face = _face_angle_target(PileSpec(), material)[0]
    out: dict[str, float] = {"wall_friction_angle_deg": math.degrees(math.atan(mu))}
    if pile is not None:
        out["bulk_density"] = float(pile.bulk_density)
        out["face_angle_deg"] = float(pile.face_angle_deg)
        out["pile_height"] = float(pile.height)
    else:
        rho = targets.get("bulk_density_kg_m3")
        out["bulk_density"] = (
            float(rho) if rho is not None else DEFAULT_SOLID_FRACTION * float(material.material.density_kg_m3)
        )
        out["face_angle_deg"] = float(heap_face)
    if friction_angle_deg is not None:
        phi = float(check_range("friction_angle_deg", friction_angle_deg, gt=0, lt=90, unit="deg"))
    elif pile is not None and getattr(getattr(pile, "spec", None), "shape", None) == "heap":
        phi = float(pile.face_angle_deg)
    elif repose is not None:
        phi = float(repose)
    else:
        phi = float(PileSpec().face_angle_deg)
    out["friction_angle_deg"] = phi
    return out
