"""Tyre on loose ground: longitudinal traction curve mu(slip), rolling resistance, slip definition.

Traction curve models (``TractionCurve.model``):

``brixius``
    mu(s) = mu_max (1 - exp(-c s)), the slip shape of the Brixius (1987) / ASABE D497
    gross-traction equation GTR = 0.88 (1 - e^(-0.1 Bn)) (1 - e^(-7.5 s)) + 0.04, with
    c = 7.5 (D497) and the level mu_max taken from measured traction coefficients of the
    ground (Noon 1994) instead of the cone-index term. Monotone: the traction limit is
    approached asymptotically (mu(1) = 0.9994 mu_max for c = 7.5).
``burckhardt``
    mu(s) = c1 (1 - exp(-c2 s)) - c3 s (Burckhardt 1993), which has a peak and falls
    beyond it.
``table``
    piecewise-linear through (slip, mu) points; slip strictly increasing from 0 with
    mu(0) = 0 (anything else is not a function of slip and is rejected).

All curves are odd in slip: braking slip gives negative traction.

Slip definition (regularised, no division by zero at standstill): with the wheel's
circumferential speed u = omega r and the ground speed v,
    s = (u - v) / sqrt(max(|u|, |v|)^2 + v_reg^2)
i.e. the SAE/ISO 8855 driving/braking slip (denominator max(|u|, |v|), s in [-1, 1])
with a speed floor v_reg [m/s]. Below v_reg the tyre behaves like a stiff viscous
element (F ~ mu'(0) N (u - v) / v_reg), which is how a locked standstill is held;
above ~3 v_reg the floor changes s by < 6 %.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import model_validator
from scipy.optimize import brentq

from ..config import ConfigModel, quantity

__all__ = ["TractionCurve", "Ground", "Tyre", "regularised_slip"]


def regularised_slip(wheel_speed: np.ndarray | float, ground_speed: np.ndarray | float,
                     v_reg: float) -> np.ndarray:
    """Longitudinal slip [-] from circumferential speed omega r [m/s] and ground speed v [m/s].

    s = (u - v) / sqrt(max(|u|, |v|)^2 + v_reg^2); continuous and differentiable where
    u = v (the only place the max switches branch with a non-zero numerator is excluded).
    """
    u = np.asarray(wheel_speed, dtype=float)
    v = np.asarray(ground_speed, dtype=float)
    big = np.maximum(np.abs(u), np.abs(v))
    return (u - v) / np.sqrt(big * big + v_reg * v_reg)


class TractionCurve(ConfigModel):
    """Longitudinal traction coefficient mu [-] as a function of slip s [-] (see module doc)."""

    model: Literal["brixius", "burckhardt", "table"] = "brixius"
    mu_max: float | None = quantity(None, unit="1", gt=0, le=1.5, description="brixius: traction limit")
    shape: float = quantity(7.5, unit="1", gt=0, le=200, description="brixius: slip constant c")
    c1: float | None = quantity(None, unit="1", gt=0, le=2, description="burckhardt c1")
    c2: float | None = quantity(None, unit="1", gt=0, le=1000, description="burckhardt c2")
    c3: float | None = quantity(None, unit="1", ge=0, le=2, description="burckhardt c3")
    slip_points: list[float] | None = None
    mu_points: list[float] | None = None

    @model_validator(mode="after")
    def _check(self) -> TractionCurve:
        if self.model == "brixius" and self.mu_max is None:
            raise ValueError("model 'brixius' needs mu_max")
        if self.model == "burckhardt" and None in (self.c1, self.c2, self.c3):
            raise ValueError("model 'burckhardt' needs c1, c2 and c3")
        if self.model == "table":
            s, m = self.slip_points, self.mu_points
            if s is None or m is None or len(s) != len(m) or len(s) < 2:
                raise ValueError("model 'table' needs slip_points and mu_points of equal length >= 2")
            sa, ma = np.asarray(s, float), np.asarray(m, float)
            if not (np.all(np.isfinite(sa)) and np.all(np.isfinite(ma))):
                raise ValueError("slip_points and mu_points must be finite")
            if np.any(np.diff(sa) <= 0):
                i = int(np.nonzero(np.diff(sa) <= 0)[0][0]) + 1
                raise ValueError(
                    f"slip_points must be strictly increasing (point {i} = {sa[i]:g} after {sa[i - 1]:g}): "
                    "a traction curve must be a function of slip"
                )
            if sa[0] != 0.0 or ma[0] != 0.0:
                raise ValueError("a tabulated traction curve must start at slip 0 with mu 0")
            if sa[-1] > 1.0 or np.any(ma < 0) or np.any(ma > 1.5):
                raise ValueError("slip_points must lie in [0, 1] and mu_points in [0, 1.5]")
        if self.model == "burckhardt" and self.mu(1e-3) <= 0:
            raise ValueError("burckhardt parameters give no traction at small slip")
        return self

    def _positive_branch(self, s: np.ndarray) -> np.ndarray:
        if self.model == "brixius":
            return self.mu_max * -np.expm1(-self.shape * s)
        if self.model == "burckhardt":
            return self.c1 * -np.expm1(-self.c2 * s) - self.c3 * s
        return np.interp(s, self.slip_points, self.mu_points)

    def mu(self, slip: np.ndarray | float) -> np.ndarray | float:
        """Traction coefficient [-] at slip [-] (odd function; |s| clipped to 1)."""
        s = np.asarray(slip, dtype=float)
        a = np.minimum(np.abs(s), 1.0)
        out = np.sign(s) * self._positive_branch(a)
        return float(out) if out.ndim == 0 else out

    def mu_function(self):
        """A fast vectorised mu(s) for the integrator (same values as :meth:`mu`, arrays only)."""
        if self.model == "brixius":
            mu_max, c = float(self.mu_max), float(self.shape)

            def brixius(s: np.ndarray) -> np.ndarray:
                return np.sign(s) * (-mu_max) * np.expm1(-c * np.minimum(np.abs(s), 1.0))

            return brixius
        return lambda s: np.asarray(self.mu(s), dtype=float)

    def slope_at_zero(self) -> float:
        """d mu / d s at s = 0 [-] (the longitudinal slip stiffness per unit load)."""
        if self.model == "brixius":
            return self.mu_max * self.shape
        if self.model == "burckhardt":
            return self.c1 * self.c2 - self.c3
        return self.mu_points[1] / self.slip_points[1]

    def peak(self) -> tuple[float, float]:
        """(slip at the maximum of mu on [0, 1], mu there)."""
        s = np.linspace(0.0, 1.0, 4001)
        m = np.asarray(self._positive_branch(s))
        i = int(np.argmax(m))
        return float(s[i]), float(m[i])

    @property
    def mu_peak(self) -> float:
        """Largest traction coefficient on slip in [0, 1] [-] (the traction limit)."""
        return self.peak()[1]

    def slip_for_mu(self, mu: float) -> float:
        """Smallest slip s >= 0 [-] with mu(s) = ``mu``; ``math.inf`` above the traction limit."""
        if mu <= 0:
            return 0.0
        s_pk, m_pk = self.peak()
        if mu > m_pk:
            return math.inf
        if self.model == "brixius":
            return float(-math.log1p(-mu / self.mu_max) / self.shape)
        return float(brentq(lambda s: float(self._positive_branch(np.asarray(s))) - mu, 0.0, s_pk,
                            xtol=1e-14, rtol=1e-12))


class Ground(ConfigModel):
    """A ground type: traction curve mu(s), rolling-resistance coefficient f = R / N [-], and
    where the numbers come from."""

    description: str = ""
    source: str
    traction: TractionCurve
    rolling_resistance: float = quantity(..., unit="1", ge=0, le=0.3,
                                         description="rolling-resistance coefficient R/W")


class Tyre(ConfigModel):
    """Wheel and tyre: rolling radius [m], wheel inertia about the axle [kg m^2] (rim + tyre + hub,
    without the motor rotor), and the slip regularisation speed [m/s]."""

    rolling_radius: float = quantity(..., unit="m", gt=0, le=5, description="rolling radius")
    wheel_inertia: float = quantity(..., unit="kg m^2", gt=0, le=1e6, description="wheel + tyre inertia")
    slip_regularisation_speed: float = quantity(0.05, unit="m/s", gt=0, le=1,
                                                description="v_reg of the slip definition")
