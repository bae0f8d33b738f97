"""The fundamental earthmoving equation: the draft of a wide blade cutting soil (SI units).

Reece (1964), "The fundamental equation of earth-moving mechanics", Proc. Inst. Mech. Eng.
179 (3F) 16-22; McKyes & Ali (1977), "The cutting of soil by narrow blades", J. Terramech.
14 (2) 43-58 (the 2-D wedge it extends); McKyes (1985), *Soil Cutting and Tillage*, ch. 4.
The form used here is that of ``REFERENCES.md``, section "Earthmoving".

A wide blade (no side effects: plane strain) of width ``w`` at rake angle ``alpha`` from the
horizontal cuts soil to depth ``d``. The soil ahead fails along a plane rising from the blade's
lower edge at angle ``beta`` from the horizontal; the wedge between blade and plane is in
limiting equilibrium. The force of the soil on the blade, inclined at the soil-tool friction
angle ``delta`` from the blade normal, is::

    F = (rho g d^2 N_g + c d N_c + c_a d N_a + q d N_q) w
    D = cos(alpha + delta) + sin(alpha + delta) cot(beta + phi)
    N_g = (cot alpha + cot beta) / (2 D)        N_c = (1 + cot beta cot(beta + phi)) / D
    N_a = (1 - cot alpha cot(beta + phi)) / D   N_q = (cot alpha + cot beta) / D

and the failure plane is the one of least resistance: ``beta*`` minimises ``F`` over the
range where ``D > 0`` (``0 < beta < 180 deg - alpha - delta - phi``). The horizontal draft is
``H = F sin(alpha + delta)`` and the vertical force ``V = F cos(alpha + delta)`` (positive:
the soil pushes the blade down).

Symbols and parameters of :func:`fundamental_earthmoving`:

======  ==============================  ================================
symbol  meaning                         parameter [unit]
======  ==============================  ================================
rho     bulk density of the soil        ``bulk_density`` [kg/m^3]
g       gravity                         :data:`wheelloader.constants.GRAVITY` [m/s^2]
d       cutting depth                   ``depth`` [m]
w       blade width                     ``width`` [m]
alpha   rake angle from the horizontal  ``rake_angle_deg`` [deg]
delta   soil-tool friction angle        ``wall_friction_angle_deg`` [deg]
phi     soil internal friction angle    ``friction_angle_deg`` [deg]
beta    failure-plane angle             result ``failure_angle_deg`` [deg]
c       soil cohesion                   ``cohesion`` [Pa]
c_a     soil-tool adhesion              ``adhesion`` [Pa]
q       surcharge on the surface        ``surcharge`` [Pa]
======  ==============================  ================================

Limits: a 2-D equation, it ignores side failure and so under-predicts narrow tools; it is
quasi-static (no inertia of the moving soil).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from ..constants import GRAVITY
from ..errors import InputError
from ..results import Result

__all__ = ["EarthmovingResult", "fundamental_earthmoving", "earthmoving_factors"]


@dataclass(frozen=True)
class EarthmovingResult(Result):
    """The blade force of the fundamental earthmoving equation (SI units, angles in degrees).

    ``failure_angle_deg``: beta*, the failure plane's angle from the horizontal that minimises
    the force; ``N_gamma``, ``N_c``, ``N_a``, ``N_q`` [1]: the dimensionless factors at beta*;
    ``force_N``: F, the soil's force on the blade [N] (at angle delta from the blade normal);
    ``horizontal_N``: H = F sin(alpha + delta), the draft [N]; ``vertical_N``: V = F cos(alpha +
    delta) [N], positive downwards on the blade.
    """

    failure_angle_deg: float
    N_gamma: float
    N_c: float
    N_a: float
    N_q: float
    force_N: float
    horizontal_N: float
    vertical_N: float


def earthmoving_factors(
    beta_deg: float, rake_angle_deg: float, friction_angle_deg: float, wall_friction_angle_deg: float
) -> tuple[float, float, float, float]:
    """The factors (N_gamma, N_c, N_a, N_q) at failure-plane angle ``beta_deg`` (degrees in,
    dimensionless out); infinite where D <= 0 (no wedge in equilibrium)."""
    a, b = math.radians(rake_angle_deg), math.radians(beta_deg)
    phi, dl = math.radians(friction_angle_deg), math.radians(wall_friction_angle_deg)
    cot_a, cot_b, cot_bp = 1.0 / math.tan(a), 1.0 / math.tan(b), 1.0 / math.tan(b + phi)
    D = math.cos(a + dl) + math.sin(a + dl) * cot_bp
    if not D > 0.0:
        return (math.inf,) * 4
    return (
        (cot_a + cot_b) / (2.0 * D),
        (1.0 + cot_b * cot_bp) / D,
        (1.0 - cot_a * cot_bp) / D,
        (cot_a + cot_b) / D,
    )


def _check(field: str, value: float, ok: bool, allowed: str) -> float:
    if not (isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)):
        raise InputError(field=field, value=value, allowed=allowed)
    value = float(value)
    if not (math.isfinite(value) and ok):
        raise InputError(field=field, value=value, allowed=allowed)
    return value


def _num(value: object) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return math.nan


def fundamental_earthmoving(
    depth: float,
    width: float,
    rake_angle_deg: float,
    friction_angle_deg: float,
    wall_friction_angle_deg: float,
    bulk_density: float,
    cohesion: float = 0.0,
    adhesion: float = 0.0,
    surcharge: float = 0.0,
) -> EarthmovingResult:
    """Force on a wide blade by the fundamental earthmoving equation (see the module doc).

    ``depth`` d [m] > 0, ``width`` w [m] > 0, ``rake_angle_deg`` alpha in (0, 90] deg from the
    horizontal (90: a vertical blade), ``friction_angle_deg`` phi in (0, 90), ``wall_friction_angle_deg``
    delta in [0, 90), ``bulk_density`` rho [kg/m^3] > 0, ``cohesion`` c, ``adhesion`` c_a and
    ``surcharge`` q [Pa] >= 0; alpha + delta + phi < 180 deg (else no failure wedge has D > 0).
    beta* is found by bounded minimisation (:func:`scipy.optimize.minimize_scalar`) over the
    range where D > 0. Raises :class:`~wheelloader.errors.InputError` for non-physical input.
    """
    d = _check("depth", depth, _num(depth) > 0, "a cutting depth > 0 m")
    w = _check("width", width, _num(width) > 0, "a blade width > 0 m")
    alpha = _check(
        "rake_angle_deg",
        rake_angle_deg,
        0 < _num(rake_angle_deg) <= 90,
        "a rake angle in (0, 90] deg from the horizontal",
    )
    phi = _check(
        "friction_angle_deg",
        friction_angle_deg,
        0 < _num(friction_angle_deg) < 90,
        "a soil friction angle in (0, 90) deg",
    )
    delta = _check(
        "wall_friction_angle_deg",
        wall_friction_angle_deg,
        0 <= _num(wall_friction_angle_deg) < 90,
        "a soil-tool friction angle in [0, 90) deg",
    )
    rho = _check("bulk_density", bulk_density, _num(bulk_density) > 0, "a bulk density > 0 kg/m^3")
    c = _check("cohesion", cohesion, _num(cohesion) >= 0, "a cohesion >= 0 Pa")
    ca = _check("adhesion", adhesion, _num(adhesion) >= 0, "an adhesion >= 0 Pa")
    q = _check("surcharge", surcharge, _num(surcharge) >= 0, "a surcharge >= 0 Pa")
    beta_max = 180.0 - alpha - delta - phi
    if beta_max <= 0.0:
        raise InputError(
            field="rake_angle_deg + wall_friction_angle_deg + friction_angle_deg",
            value=alpha + delta + phi,
            allowed="a sum below 180 deg (else no failure plane gives D > 0)",
        )

    def force_per_width(beta_deg: float) -> float:
        ng, nc, na, nq = earthmoving_factors(beta_deg, alpha, phi, delta)
        return rho * GRAVITY * d * d * ng + c * d * nc + ca * d * na + q * d * nq

    # F -> infinity at both ends of (0, beta_max): a coarse scan brackets the minimum, the
    # bounded Brent search refines it
    eps = 1e-9 * beta_max
    grid = np.linspace(eps, beta_max - eps, 361)
    values = np.array([force_per_width(b) for b in grid])
    k = int(np.argmin(values))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    res = minimize_scalar(
        force_per_width, bounds=(lo, hi), method="bounded", options={"xatol": 1e-10 * beta_max}
    )
    beta = float(res.x) if res.fun <= values[k] else float(grid[k])
    ng, nc, na, nq = earthmoving_factors(beta, alpha, phi, delta)
    F = force_per_width(beta) * w
    ad = math.radians(alpha + delta)
    return EarthmovingResult(
        failure_angle_deg=beta,
        N_gamma=ng,
        N_c=nc,
        N_a=na,
        N_q=nq,
        force_N=F,
        horizontal_N=F * math.sin(ad),
        vertical_N=F * math.cos(ad),
    )
