"""Empirical shovel-force model of the paper (its Eq. 1-3).

Symbols of the paper and the names used here:

==========  ==========================  ==============================
paper       code                        meaning
==========  ==========================  ==============================
F           shovel force                peak insertion resistance [N]
K           ``K``                       K1 K2 K3 K4, dimensionless
K1..K4      (folded into K)             block size, material, pile height, bucket shape
L           ``insertion_depth``         insertion depth into the pile [m]
L1          ``bucket_depth``            bucket depth [m]
k           ``k``                       bucket-depth coefficient, L = k L1
B           ``bucket_width``            bucket width [m]
==========  ==========================  ==============================

Eq. (1), F = 9.8 K L^1.25 B, gives kN when L and B are in metres (the paper's
convention); :func:`shovel_force` returns newtons, i.e. 1000 times that. The
Chinese textbook writes the same law in cm and kgf; its coefficient is the
paper's K divided by 100^1.25 * 100 * 9.8e-3 / 9.8 = 31.62 (see
:func:`shovel_force_textbook`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..errors import InputError
from ..results import Result
from ..validation import check_range

__all__ = [
    "G_FACTOR",
    "DEPTH_EXPONENT",
    "TEXTBOOK_K_SCALE",
    "Measurement",
    "EmpiricalModel",
    "CalibrationRow",
    "CalibrationResult",
    "shovel_force",
    "shovel_force_textbook",
    "calibrate",
]

G_FACTOR = 9.8
"""The constant 9.8 of Eq. (1) (kgf -> N conversion folded into the formula)."""
DEPTH_EXPONENT = 1.25
"""Exponent of the insertion depth in Eq. (1)."""
TEXTBOOK_K_SCALE = 100.0**DEPTH_EXPONENT * 100.0 * 9.8e-3 / G_FACTOR
"""K (metres, kN) = TEXTBOOK_K_SCALE * K (cm, kgf); equals 31.62."""


#: plausible upper bounds of the formula's inputs (SI): K of real materials is of order 1-10
#: (the paper's 5 t fit 4.73), k about 1, loader buckets below 20 m wide and 10 m deep, shovel
#: forces below 100 MN; anything beyond is a typing error, not a material
_UPPER = {"K": 1e3, "K_textbook": 1e3 / TEXTBOOK_K_SCALE, "k": 10.0, "insertion_depth": 10.0,
          "bucket_width": 20.0, "bucket_depth": 10.0, "shovel_force": 1e8,
          "insertion_depth_cm": 1e3, "bucket_width_cm": 2e3}

#: plausible lower bounds (else > 0): an insertion depth below 0.1 % of the bucket depth is no
#: pass, and its L^1.25 underflows the fit
_LOWER = {"k": 1e-3}


def _positive(name: str, value: float, unit: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = value  # check_range names it
    low = _LOWER.get(name)
    return check_range(name, number, gt=None if low else 0.0, ge=low, le=_UPPER.get(name), unit=unit)


def shovel_force(K: float, insertion_depth: float, bucket_width: float) -> float:
    """Shovel force F [N] of Eq. (1): F = 9.8 K L^1.25 B kN, returned in newtons.

    ``K`` is the dimensionless product K1 K2 K3 K4, ``insertion_depth`` L [m],
    ``bucket_width`` B [m].
    """
    K = _positive("K", K, "")
    L = _positive("insertion_depth", insertion_depth, "m")
    B = _positive("bucket_width", bucket_width, "m")
    return 1000.0 * G_FACTOR * K * L**DEPTH_EXPONENT * B


def shovel_force_textbook(K_textbook: float, insertion_depth_cm: float, bucket_width_cm: float) -> float:
    """The textbook form of Eq. (1): F [kgf] = K' L^1.25 B with L, B in centimetres.

    Kept for checking worksheets written in that convention; K = 31.62 K'.
    Returns kilogram-force (the textbook's unit), not newtons.
    """
    K_textbook = _positive("K_textbook", K_textbook, "")
    L = _positive("insertion_depth_cm", insertion_depth_cm, "cm")
    B = _positive("bucket_width_cm", bucket_width_cm, "cm")
    return K_textbook * L**DEPTH_EXPONENT * B


@dataclass(frozen=True)
class Measurement:
    """One measured loader: peak shovel force [N], bucket width B [m], bucket depth L1 [m],
    and, when it was measured, the insertion depth L [m]."""

    loader: str
    shovel_force: float
    bucket_width: float
    bucket_depth: float
    insertion_depth: float | None = None

    def __post_init__(self) -> None:
        _positive("shovel_force", self.shovel_force, "N")
        _positive("bucket_width", self.bucket_width, "m")
        _positive("bucket_depth", self.bucket_depth, "m")
        if self.insertion_depth is not None and not (
            isinstance(self.insertion_depth, float) and math.isnan(self.insertion_depth)
        ):
            _positive("insertion_depth", self.insertion_depth, "m")

    @property
    def has_insertion_depth(self) -> bool:
        """True if the insertion depth L [m] was measured (given and finite)."""
        return self.insertion_depth is not None and math.isfinite(self.insertion_depth)


@dataclass(frozen=True)
class EmpiricalModel:
    """Eq. (1)-(3) with fitted coefficients: L = k L1, F = 9.8 K L^1.25 B.

    ``k`` bucket-depth coefficient [-], ``K`` = K1 K2 K3 K4 [-].
    """

    k: float
    K: float

    def __post_init__(self) -> None:
        _positive("k", self.k, "")
        _positive("K", self.K, "")

    def insertion_depth(self, bucket_depth: float) -> float:
        """Insertion depth L = k L1 [m] for a bucket depth L1 [m] (Eq. 2)."""
        return self.k * _positive("bucket_depth", bucket_depth, "m")

    def predict(self, bucket_width: float, bucket_depth: float) -> float:
        """Shovel force [N] of a bucket of width B [m] and depth L1 [m]."""
        return shovel_force(self.K, self.insertion_depth(bucket_depth), bucket_width)

    def force_along_insertion(self, bucket_width: float, insertion: np.ndarray) -> np.ndarray:
        """Force [N] versus insertion distance [m] (Eq. 1 with L the current insertion)."""
        insertion = np.clip(np.asarray(insertion, dtype=float), 0.0, None)
        B = _positive("bucket_width", bucket_width, "m")
        return 1000.0 * G_FACTOR * self.K * insertion**DEPTH_EXPONENT * B


@dataclass(frozen=True)
class CalibrationRow:
    """Measured and calculated shovel force [N] of one loader and the error [%]."""

    loader: str
    measured: float
    calculated: float
    insertion_depth: float

    @property
    def error_pct(self) -> float:
        """Relative error of the calculated force [%]."""
        return 100.0 * (self.calculated - self.measured) / self.measured


@dataclass(frozen=True)
class CalibrationResult(Result):
    """Output of :func:`calibrate`: the fitted model and the per-loader comparison (forces [N])."""

    model: EmpiricalModel
    rows: tuple[CalibrationRow, ...] = ()
    k_source: str = "fitted"

    @property
    def max_abs_error_pct(self) -> float:
        """Largest relative error of the calculated forces [%]."""
        return max(abs(r.error_pct) for r in self.rows)

    def to_dict(self) -> dict:
        """The result as a plain, JSON-ready dict; forces in kN (report edge), depths in m."""
        return {
            "k": self.model.k,
            "K": self.model.K,
            "k_source": self.k_source,
            "max_abs_error_pct": self.max_abs_error_pct,
            "rows": [
                {
                    "loader": r.loader,
                    "measured_kN": r.measured / 1000.0,
                    "calculated_kN": r.calculated / 1000.0,
                    "error_pct": r.error_pct,
                    "insertion_depth_m": r.insertion_depth,
                }
                for r in self.rows
            ],
        }


def _as_measurements(measurements: Iterable[Measurement | Mapping]) -> list[Measurement]:
    out = []
    for m in measurements:
        out.append(m if isinstance(m, Measurement) else Measurement(**m))
    if not out:
        raise InputError("calibrate needs at least one measurement")
    return out


def calibrate(
    measurements: Sequence[Measurement | Mapping],
    *,
    k: float | None = None,
    k_decimals: int | None = None,
    weighting: Literal["relative", "absolute"] = "relative",
) -> CalibrationResult:
    """Fit k and K of Eq. (1)-(3) (both dimensionless [-]) to measured loaders (forces [N],
    lengths [m]) by least squares.

    * k: from the rows with a measured insertion depth, least squares of
      L_i = k L1_i, i.e. k = sum(L_i L1_i) / sum(L1_i^2). If no row has one, ``k``
      must be given (k and K are not separately identifiable from forces alone,
      only K k^1.25 is). A given ``k`` overrides the fit.
    * ``k_decimals`` rounds k before K is fitted, as the paper does (it rounds
      k to 1.013 and so gets K = 4.7318 instead of the unrounded 4.7294).
    * K: linear least squares of F_i = K g_i with g_i = 9.8 (k L1_i)^1.25 B_i,
      minimising relative errors (default, every class counts alike) or
      absolute errors (large loaders dominate).
    """
    rows = _as_measurements(measurements)
    if weighting not in ("relative", "absolute"):
        raise InputError(field="weighting", value=weighting, allowed="'relative' or 'absolute'")
    with_depth = [m for m in rows if m.has_insertion_depth]
    if k is not None:
        k_value, k_source = _positive("k", k, ""), "given"
    elif with_depth:
        L1 = np.array([m.bucket_depth for m in with_depth])
        L = np.array([m.insertion_depth for m in with_depth], dtype=float)
        k_value, k_source = float(L1 @ L / (L1 @ L1)), "fitted"
    else:
        raise InputError(
            "no measurement has an insertion depth, so k cannot be fitted; give k "
            "(bucket-depth coefficient, > 0)"
        )
    if k_decimals is not None:
        check_range("k_decimals", k_decimals, ge=0, le=12)
        k_value = round(k_value, int(k_decimals))
        if k_value <= 0:
            raise InputError(field="k_decimals", value=k_decimals,
                             allowed=f"enough decimals to keep k > 0 (k = {k_value:g} after rounding)")
    force = np.array([m.shovel_force for m in rows])
    g = np.array([1000.0 * G_FACTOR * (k_value * m.bucket_depth) ** DEPTH_EXPONENT * m.bucket_width
                  for m in rows])
    weight = 1.0 / force if weighting == "relative" else np.ones_like(force)
    gw, fw = g * weight, force * weight
    K_value = float(gw @ fw / (gw @ gw))
    model = EmpiricalModel(k=k_value, K=K_value)
    table = tuple(
        CalibrationRow(
            loader=m.loader,
            measured=m.shovel_force,
            calculated=model.predict(m.bucket_width, m.bucket_depth),
            insertion_depth=model.insertion_depth(m.bucket_depth),
        )
        for m in rows
    )
    return CalibrationResult(model=model, rows=table, k_source=k_source)
