"""Designs of experiments for bulk-material calibration, and the screening analysis.

* :data:`SCREENING_FACTORS` - the six factors of a static DEM calibration: Poisson's
  ratio (A), particle density (B), shear modulus (C), restitution (D), static friction
  (E), rolling friction (F), each with its unit and physical range.
* :func:`screening_design` - two levels (0.5x and 1.5x a baseline, clipped to the
  physical range) in a fractional factorial of resolution >= V (main effects and all
  two-factor interactions estimable, unaliased: 2^(6-1) = 32 runs, generator F = ABCDE)
  plus centre points at the baseline; or a Plackett-Burman design (main effects only).
* :func:`analyse_screening` - main effects, two-factor interactions (least squares on the
  coded design; for a two-level orthogonal design effect = mean(y at +1) - mean(y at -1)),
  Lenth's pseudo standard error to tell active effects from noise (Lenth, Technometrics
  31 (1989) 469), curvature from the centre points, the ranking, and whether friction
  dominates, as the paper found.
* :func:`full_factorial` - every combination of given levels (the paper's 4 x 4 x 4 grid).
* :func:`latin_hypercube` - a space-filling start for sequential (Bayesian) calibration.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import stats

from ..errors import InputError
from ..results import Result, to_jsonable

__all__ = [
    "Factor",
    "SCREENING_FACTORS",
    "CALIBRATION_FACTORS",
    "BUCKET_FACTORS",
    "check_factor",
    "Design",
    "screening_design",
    "ScreeningResult",
    "analyse_screening",
    "full_factorial",
    "latin_hypercube",
]


@dataclass(frozen=True)
class Factor:
    """A material factor: ``name``, paper ``symbol``, SI ``unit`` and its physical range.

    ``lower``/``upper`` are the limits a value may take (inclusive unless the matching
    ``*_open`` flag is set); levels of a design are clipped into
    ``[clip_lower, clip_upper]``, slightly inside an open limit.
    """

    name: str
    symbol: str
    unit: str
    lower: float
    upper: float
    lower_open: bool = False
    upper_open: bool = False
    clip_lower: float | None = None
    clip_upper: float | None = None
    description: str = ""

    def allowed(self) -> str:
        lo = "(" if self.lower_open else "["
        hi = ")" if self.upper_open else "]"
        return f"{self.name} must lie in {lo}{self.lower:g}, {self.upper:g}{hi} {self.unit}".rstrip()

    def check(self, value: float, source: str | None = None) -> float:
        """Return ``value`` as float or raise InputError if it is outside the physical range."""
        v = float(value)
        ok = math.isfinite(v)
        ok = ok and (v > self.lower if self.lower_open else v >= self.lower)
        ok = ok and (v < self.upper if self.upper_open else v <= self.upper)
        if not ok:
            raise InputError(field=self.name, value=value, allowed=self.allowed(), source=source)
        return v

    def clip(self, value: float) -> float:
        """``value`` clipped into the range used for design levels."""
        lo = self.clip_lower if self.clip_lower is not None else self.lower
        hi = self.clip_upper if self.clip_upper is not None else self.upper
        return float(min(max(value, lo), hi))


SCREENING_FACTORS: dict[str, Factor] = {
    f.name: f
    for f in (
        Factor("poisson_ratio", "A", "1", -1.0, 0.5, True, True, 0.01, 0.49, "Poisson's ratio"),
        Factor(
            "particle_density",
            "B",
            "kg/m^3",
            0.0,
            25000.0,
            True,
            False,
            None,
            None,
            "particle (solid) density",
        ),
        Factor("shear_modulus", "C", "Pa", 0.0, 1e12, True, False, None, None, "shear modulus"),
        Factor(
            "restitution",
            "D",
            "1",
            0.0,
            0.95,
            True,
            False,
            0.05,
            0.95,
            "coefficient of restitution, particle-particle",
        ),
        Factor(
            "static_friction",
            "E",
            "1",
            0.0,
            2.0,
            False,
            False,
            None,
            None,
            "coefficient of static (sliding) friction, particle-particle",
        ),
        Factor(
            "rolling_friction",
            "F",
            "1",
            0.0,
            1.0,
            False,
            False,
            None,
            None,
            "coefficient of rolling friction, particle-particle",
        ),
    )
}

#: the three factors the paper calibrates (D, E, F)
CALIBRATION_FACTORS = ("restitution", "static_friction", "rolling_friction")

#: the particle-bucket factors of the mechanical calibration (PAPER section 5, steps 4-5)
BUCKET_FACTORS: dict[str, Factor] = {
    f.name: f
    for f in (
        Factor(
            "bucket_restitution",
            "Db",
            "1",
            0.0,
            1.0,
            True,
            False,
            0.05,
            0.95,
            "coefficient of restitution, particle-bucket",
        ),
        Factor("bucket_static_friction", "Eb", "1", 0.0, 2.0, description="static friction, particle-bucket"),
        Factor(
            "bucket_rolling_friction", "Fb", "1", 0.0, 1.0, description="rolling friction, particle-bucket"
        ),
    )
}

FRICTION_FACTORS = ("static_friction", "rolling_friction")


def check_factor(name: str) -> Factor:
    """The :class:`Factor` called ``name``; InputError naming the known factors otherwise."""
    known = {**SCREENING_FACTORS, **BUCKET_FACTORS}
    try:
        return known[name]
    except KeyError:
        raise InputError(field="factor", value=name, allowed=f"one of {', '.join(known)}") from None


@dataclass
class Design:
    """A design: factor names, the coded matrix (-1, 0, +1) and the physical values.

    ``coded`` (n, k); ``values`` (n, k) in SI units; ``levels`` maps each factor to its
    (low, centre, high) values; ``kind`` names the design; ``resolution`` is None for
    designs that are not fractional factorials.
    """

    factors: list[str]
    coded: np.ndarray
    values: np.ndarray
    levels: dict[str, tuple[float, float, float]]
    kind: str
    resolution: int | None = None

    def runs(self) -> list[dict[str, float]]:
        """One mapping factor -> value per run."""
        return [dict(zip(self.factors, map(float, row), strict=True)) for row in self.values]

    def __len__(self) -> int:
        return self.values.shape[0]


def _fractional_generators(k: int) -> tuple[str, int]:
    """A fractional-factorial generator string of resolution >= V for k factors."""
    letters = "abcdefghijklmnopqrstuvwxyz"
    if k <= 4:
        return " ".join(letters[:k]), 99  # full factorial
    table = {
        5: ("a b c d abcd", 5),
        6: ("a b c d e abcde", 6),
        7: ("a b c d e f abcdef", 7),
        8: ("a b c d e f abcd abef", 5),
    }  # standard minimum-aberration generators
    if k not in table:
        raise InputError(field="factors", value=k, allowed="screening supports 2 to 8 factors")
    return table[k]


def screening_design(
    baseline: Mapping[str, float],
    factors: Sequence[str] | None = None,
    *,
    kind: str = "fractional",
    low: float = 0.5,
    high: float = 1.5,
    center_points: int = 3,
    source: str | None = None,
) -> Design:
    """Two-level screening design around ``baseline`` (values in SI units).

    Each factor runs at ``low`` x and ``high`` x its baseline (default 0.5 and 1.5),
    clipped to its physical range (e.g. restitution <= 0.95). ``kind="fractional"``:
    resolution >= V fractional factorial (2^(6-1) = 32 runs for six factors), which
    estimates main effects and two-factor interactions; ``kind="plackett_burman"``:
    main effects only (8 runs for six factors). ``center_points`` runs at the baseline
    estimate curvature and pure error.
    """
    import pyDOE3

    names = list(factors) if factors is not None else list(SCREENING_FACTORS)
    if len(set(names)) != len(names) or len(names) < 2:
        raise InputError(field="factors", value=names, allowed="at least two distinct factor names")
    specs = [check_factor(n) for n in names]
    if not (0 < low < 1 < high):
        raise InputError(field="low/high", value=(low, high), allowed="0 < low < 1 < high (multipliers)")
    if center_points < 0:
        raise InputError(field="center_points", value=center_points, allowed="must be >= 0")
    levels: dict[str, tuple[float, float, float]] = {}
    for f in specs:
        if f.name not in baseline:
            raise InputError(
                field=f"baseline.{f.name}", value=None, allowed="a baseline value is required", source=source
            )
        b = f.check(baseline[f.name], source)
        lo, hi = f.clip(low * b), f.clip(high * b)
        if not lo < b < hi:
            raise InputError(
                field=f"baseline.{f.name}",
                value=b,
                source=source,
                allowed=f"needs room for two levels inside the range ({f.allowed()})",
            )
        levels[f.name] = (lo, b, hi)
    k = len(names)
    if kind == "fractional":
        gen, resolution = _fractional_generators(k)
        coded = np.asarray(pyDOE3.fracfact(gen), dtype=float)
        resolution = None if resolution == 99 else resolution
    elif kind == "plackett_burman":
        coded = np.asarray(pyDOE3.pbdesign(k), dtype=float)
        resolution = 3
    else:
        raise InputError(field="kind", value=kind, allowed="'fractional' or 'plackett_burman'")
    coded = np.vstack([coded, np.zeros((int(center_points), k))])
    values = np.empty_like(coded)
    for j, n in enumerate(names):
        lo, b, hi = levels[n]
        values[:, j] = np.where(coded[:, j] < 0, lo, np.where(coded[:, j] > 0, hi, b))
    return Design(names, coded, values, levels, kind, resolution)


@dataclass(frozen=True)
class ScreeningResult(Result):
    """Effects on a response (e.g. the repose angle [deg]) from a screening design.

    ``main_effects[f]`` = mean response at the high level minus at the low level;
    ``interactions[(a, b)]`` the same for the product column a*b (half the change of
    a's effect when b goes from low to high, times two); ``margin_of_error`` Lenth's
    95 % margin: effects beyond it are ``active``; ``curvature`` mean of the centre
    runs minus mean of the factorial runs; ``ranking`` factors by |main effect|.
    """

    factors: list[str]
    main_effects: dict[str, float]
    interactions: dict[tuple[str, str], float]
    intercept: float
    margin_of_error: float
    active: list[str]
    curvature: float | None
    ranking: list[str]
    friction_dominates: bool
    conclusion: str
    design: Design = field(repr=False)
    response: np.ndarray = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        """Effects, margin, active factors, curvature, ranking and conclusion as a plain dict
        (the response's unit; interactions keyed ``"a*b"``)."""
        return to_jsonable(
            {
                "main_effects": dict(self.main_effects),
                "interactions": {f"{a}*{b}": v for (a, b), v in self.interactions.items()},
                "margin_of_error": self.margin_of_error,
                "active": list(self.active),
                "curvature": self.curvature,
                "ranking": list(self.ranking),
                "friction_dominates": self.friction_dominates,
                "conclusion": self.conclusion,
            }
        )


def _lenth_margin(effects: np.ndarray, alpha: float = 0.05) -> float:
    """Lenth's margin of error for unreplicated two-level effects."""
    a = np.abs(effects[np.isfinite(effects)])
    if a.size < 3:
        return float("nan")
    s0 = 1.5 * np.median(a)
    trimmed = a[a < 2.5 * s0]
    pse = 1.5 * np.median(trimmed) if trimmed.size else s0
    dof = a.size / 3.0
    return float(stats.t.ppf(1 - alpha / 2, dof) * pse)


def analyse_screening(
    design: Design, response: Sequence[float], *, name: str = "repose angle"
) -> ScreeningResult:
    """Main effects, two-factor interactions, Lenth margin, curvature and ranking.

    ``response`` (n,) one value per run of ``design`` (same order), e.g. repose angles
    [deg]. Interactions are estimated only for designs of resolution >= V (for a
    Plackett-Burman design they are aliased with main effects and left out).
    """
    y = np.asarray(response, dtype=float)
    if y.shape != (len(design),) or not np.all(np.isfinite(y)):
        raise InputError(
            field="response",
            value=f"shape {y.shape}",
            allowed=f"{len(design)} finite values, one per design run",
        )
    x = design.coded
    factorial = np.any(x != 0, axis=1)
    k = len(design.factors)
    pairs = list(itertools.combinations(range(k), 2))
    with_interactions = design.resolution is None or design.resolution >= 5
    cols = [np.ones(len(y))] + [x[:, j] for j in range(k)]
    if with_interactions:
        cols += [x[:, a] * x[:, b] for a, b in pairs]
    matrix = np.column_stack(cols)
    # factorial runs only: centre points would bias the intercept in the presence of curvature
    coef, *_ = np.linalg.lstsq(matrix[factorial], y[factorial], rcond=None)
    effects = 2.0 * coef[1:]
    main = {design.factors[j]: float(effects[j]) for j in range(k)}
    inter = (
        {(design.factors[a], design.factors[b]): float(effects[k + i]) for i, (a, b) in enumerate(pairs)}
        if with_interactions
        else {}
    )
    margin = _lenth_margin(effects)
    labels = list(main) + [f"{a}*{b}" for a, b in inter]
    active = [
        lab for lab, e in zip(labels, effects, strict=True) if math.isfinite(margin) and abs(e) > margin
    ]
    centre = ~factorial
    curvature = float(y[centre].mean() - y[factorial].mean()) if centre.any() else None
    ranking = sorted(main, key=lambda f: -abs(main[f]))
    friction_in = [f for f in FRICTION_FACTORS if f in main]
    if len(friction_in) == 2:
        top = set(ranking[:2])
        dominates = top == set(FRICTION_FACTORS)
        text = ", ".join(f"{f} {main[f]:+.3g}" for f in ranking)
        if dominates:
            conclusion = (
                f"static and rolling friction have the two largest main effects on the {name} "
                f"({text}): the paper's conclusion (E and F dominate) holds on these data"
            )
        else:
            conclusion = (
                f"the paper's conclusion does NOT hold on these data: the two largest main effects on "
                f"the {name} are {ranking[0]} and {ranking[1]} ({text})"
            )
    else:
        dominates = False
        conclusion = "static and rolling friction were not both screened; no conclusion on their dominance"
    return ScreeningResult(
        design.factors,
        main,
        inter,
        float(coef[0]),
        margin,
        active,
        curvature,
        ranking,
        dominates,
        conclusion,
        design,
        y,
    )


def full_factorial(
    levels: Mapping[str, Sequence[float]], source: str | None = None
) -> list[dict[str, float]]:
    """Every combination of the given factor levels, e.g. 4 x 4 x 4 = 64 runs.

    ``levels`` maps factor name -> its levels (SI units); every level is checked against
    the factor's physical range. Runs are ordered with the last factor varying fastest.
    """
    if not levels:
        raise InputError(field="levels", value={}, allowed="at least one factor with levels")
    names = list(levels)
    checked = []
    for n in names:
        f = check_factor(n)
        vals = [f.check(v, source) for v in levels[n]]
        if len(vals) < 1 or len(set(vals)) != len(vals):
            raise InputError(
                field=f"levels.{n}", value=list(levels[n]), allowed="distinct values", source=source
            )
        checked.append(vals)
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*checked)]


def latin_hypercube(
    bounds: Mapping[str, tuple[float, float]], n: int, seed: int = 0, source: str | None = None
) -> list[dict[str, float]]:
    """``n`` Latin-hypercube points in the box ``bounds`` (factor -> (low, high), SI units).

    Each factor's range is cut into ``n`` equal strata and every stratum holds exactly one
    point (scipy ``qmc.LatinHypercube`` with centred-discrepancy optimisation).
    """
    from scipy.stats import qmc

    if n < 1:
        raise InputError(field="n", value=n, allowed="must be >= 1")
    names = list(bounds)
    lo, hi = check_bounds(bounds, source)
    sampler = qmc.LatinHypercube(d=len(names), optimization="random-cd" if len(names) > 1 else None, rng=seed)
    unit = sampler.random(n)
    pts = lo + unit * (hi - lo)
    return [dict(zip(names, map(float, row), strict=True)) for row in pts]


def check_bounds(
    bounds: Mapping[str, tuple[float, float]], source: str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Validate factor bounds; return (low (k,), high (k,)) arrays."""
    if not bounds:
        raise InputError(field="bounds", value={}, allowed="at least one factor", source=source)
    lo, hi = [], []
    for name, pair in bounds.items():
        f = check_factor(name)
        try:
            a, b = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise InputError(
                field=f"bounds.{name}", value=pair, allowed="a (low, high) pair", source=source
            ) from None
        f.check(a, source)
        f.check(b, source)
        if not a < b:
            raise InputError(field=f"bounds.{name}", value=(a, b), allowed="low < high", source=source)
        lo.append(a)
        hi.append(b)
    return np.asarray(lo), np.asarray(hi)
