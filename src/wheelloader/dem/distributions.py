"""Particle size distributions for DEM insertion.

Every distribution draws positive sizes with ``sample(n, rng) -> (n,) float64``. What a
size means is up to the caller: for plain spheres it is the radius [m]; for clumps it is
the dimensionless scale factor applied to the clump template (offsets and radii).

The distributions are *number* distributions (each sampled value is one particle), except
:class:`SieveTable` with ``basis="mass"``, which reads a sieve curve as mass fraction
passing (the usual laboratory sieve analysis) and converts it to the number distribution
that reproduces that mass curve.

``moment(k)`` is the exact k-th raw moment of the number distribution (``mean()`` is
``moment(1)``); the inserter uses ``moment(3)`` to turn a target solid volume into a count.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any

import numpy as np
from scipy import special, stats

from wheelloader.errors import InputError

__all__ = [
    "SizeDistribution",
    "Constant",
    "Uniform",
    "Normal",
    "LogNormal",
    "SieveTable",
    "as_rng",
    "distribution_from_dict",
]


def as_rng(rng: np.random.Generator | int | None) -> np.random.Generator:
    """Return a numpy Generator: ``rng`` itself, or a new one seeded with the given int/None."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or isinstance(rng, (int, np.integer)):
        return np.random.default_rng(rng)
    raise InputError(field="rng", value=rng, allowed="must be a numpy Generator, an int seed or None")


def _positive_finite(field: str, value: Any, owner: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(field=f"{owner}.{field}", value=value, allowed="must be a number > 0") from None
    if not math.isfinite(v) or v <= 0.0:
        raise InputError(field=f"{owner}.{field}", value=value, allowed="must be finite and > 0")
    return v


def _check_count(n: Any) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise InputError(field="n", value=n, allowed="must be an integer >= 0")
    return int(n)


class SizeDistribution(ABC):
    """A distribution of positive particle sizes (radius [m] or clump scale factor [-])."""

    @abstractmethod
    def sample(self, n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """Draw ``n`` sizes (float64, shape (n,)); ``rng`` a Generator or a seed."""

    @abstractmethod
    def moment(self, k: int) -> float:
        """Exact k-th raw moment E[X^k] of the number distribution (units of size^k)."""

    @property
    @abstractmethod
    def support(self) -> tuple[float, float]:
        """(smallest, largest) possible size; the largest may be ``inf``."""

    @abstractmethod
    def to_dict(self) -> dict[str, Any]:
        """JSON-able description; :func:`distribution_from_dict` rebuilds the object."""

    def mean(self) -> float:
        """Mean size E[X] (same unit as the size)."""
        return self.moment(1)

    def std(self) -> float:
        """Standard deviation of the size (same unit as the size)."""
        m1 = self.moment(1)
        return math.sqrt(max(self.moment(2) - m1 * m1, 0.0))

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.to_dict().items() if k != "kind")
        return f"{type(self).__name__}({args})"


class Constant(SizeDistribution):
    """Every particle has the same size ``value`` (> 0)."""

    def __init__(self, value: float) -> None:
        self.value = _positive_finite("value", value, "Constant")

    def sample(self, n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
        return np.full(_check_count(n), self.value, dtype=np.float64)

    def moment(self, k: int) -> float:
        return self.value**k

    @property
    def support(self) -> tuple[float, float]:
        return (self.value, self.value)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "constant", "value": self.value}


class Uniform(SizeDistribution):
    """Sizes uniformly distributed in [low, high], 0 < low < high."""

    def __init__(self, low: float, high: float) -> None:
        self.low = _positive_finite("low", low, "Uniform")
        self.high = _positive_finite("high", high, "Uniform")
        if self.high <= self.low:
            raise InputError(field="Uniform.high", value=high, allowed=f"must be > low = {self.low!r}")

    def sample(self, n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
        return as_rng(rng).uniform(self.low, self.high, size=_check_count(n))

    def moment(self, k: int) -> float:
        a, b = self.low, self.high
        return (b ** (k + 1) - a ** (k + 1)) / ((k + 1) * (b - a))

    @property
    def support(self) -> tuple[float, float]:
        return (self.low, self.high)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "uniform", "low": self.low, "high": self.high}


def _check_bounds(owner: str, low: float | None, high: float | None) -> tuple[float, float]:
    lo = 0.0 if low is None else _positive_finite("low", low, owner)
    hi = math.inf if high is None else _positive_finite("high", high, owner)
    if hi <= lo:
        raise InputError(field=f"{owner}.high", value=high, allowed=f"must be > low = {lo!r}")
    return lo, hi


class _Truncated(SizeDistribution):
    """A distribution cut to ``[low, high]`` (``low = 0``, ``high = inf``: not cut)."""

    low: float
    high: float

    @property
    def support(self) -> tuple[float, float]:
        return (self.low, self.high)

    def _bounds_dict(self) -> dict[str, float | None]:
        """``low``/``high`` for :meth:`to_dict`, ``None`` where not cut."""
        return {
            "low": self.low if self.low > 0 else None,
            "high": self.high if math.isfinite(self.high) else None,
        }


class Normal(_Truncated):
    """Normal distribution of parent ``mean`` and ``std``, truncated to [low, high].

    Sizes are positive, so the distribution is always truncated at 0 at least
    (``low=None`` means 0, ``high=None`` means no upper bound). ``mean`` and ``std`` are the
    parameters of the parent normal; :meth:`mean` and :meth:`std` return those of the
    truncated distribution actually sampled.
    """

    def __init__(self, mean: float, std: float, low: float | None = None, high: float | None = None) -> None:
        self.mu = _positive_finite("mean", mean, "Normal")
        self.sigma = _positive_finite("std", std, "Normal")
        self.low, self.high = _check_bounds("Normal", low, high)
        self._a = (self.low - self.mu) / self.sigma
        self._b = (self.high - self.mu) / self.sigma
        # the bounds must keep a samplable probability mass (truncnorm degrades otherwise)
        mass = special.ndtr(self._b) - special.ndtr(self._a)
        if not mass > 1e-12:
            raise InputError(field="Normal.low/high", value=(low, high),
                             allowed=f"must keep some probability of N({self.mu!r}, {self.sigma!r})")
        self._dist = stats.truncnorm(self._a, self._b, loc=self.mu, scale=self.sigma)

    def sample(self, n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
        n = _check_count(n)
        if n == 0:
            return np.empty(0)
        return np.asarray(self._dist.rvs(size=n, random_state=as_rng(rng)), dtype=np.float64)

    def moment(self, k: int) -> float:
        return float(self._dist.moment(k))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "normal", "mean": self.mu, "std": self.sigma, **self._bounds_dict()}


class LogNormal(_Truncated):
    """Log-normal sizes: ln X ~ N(ln median, sigma^2), optionally truncated to [low, high].

    ``median`` is the median size of the untruncated distribution (same unit as the size),
    ``sigma`` the standard deviation of ln X (dimensionless). Without bounds
    E[X^k] = median^k exp(k^2 sigma^2 / 2).
    """

    def __init__(self, median: float, sigma: float, low: float | None = None,
                 high: float | None = None) -> None:
        self.median = _positive_finite("median", median, "LogNormal")
        self.sigma = _positive_finite("sigma", sigma, "LogNormal")
        self.low, self.high = _check_bounds("LogNormal", low, high)
        self._mu = math.log(self.median)
        self._a = -math.inf if self.low == 0.0 else (math.log(self.low) - self._mu) / self.sigma
        self._b = math.inf if math.isinf(self.high) else (math.log(self.high) - self._mu) / self.sigma
        self._mass = float(special.ndtr(self._b) - special.ndtr(self._a))
        if not self._mass > 1e-12:
            raise InputError(field="LogNormal.low/high", value=(low, high),
                             allowed="must keep some probability of the log-normal distribution")
        self._z = stats.truncnorm(self._a, self._b)

    def sample(self, n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
        n = _check_count(n)
        if n == 0:
            return np.empty(0)
        z = np.asarray(self._z.rvs(size=n, random_state=as_rng(rng)), dtype=np.float64)
        return np.exp(self._mu + self.sigma * z)

    def moment(self, k: int) -> float:
        s = self.sigma
        # truncated log-normal moment: shift the standard-normal window by k*sigma
        window = special.ndtr(self._b - k * s) - special.ndtr(self._a - k * s)
        return float(math.exp(k * self._mu + 0.5 * (k * s) ** 2) * window / self._mass)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "lognormal", "median": self.median, "sigma": self.sigma, **self._bounds_dict()}


class SieveTable(SizeDistribution):
    """Size distribution from a cumulative passing curve (a sieve analysis).

    ``sizes`` (strictly increasing, > 0) and ``passing_fraction`` (non-decreasing, from 0 at
    the first size to 1 at the last, dimensionless) define the cumulative fraction of
    material finer than each size; between table points the curve is linear in size.

    ``basis="number"`` (default): the fraction is by particle count, and sampling is the
    inverse of the piecewise-linear CDF. ``basis="mass"``: the fraction is by mass (volume),
    as a laboratory sieve analysis reports it; particles are then drawn by number with
    density proportional to (mass density) / size^3, so the mass-weighted sample reproduces
    the table. Sizes are whatever the caller samples (radius [m] for spheres, or scale
    factor): convert sieve apertures (diameters) to radii before passing them.
    """

    def __init__(self, sizes: Any, passing_fraction: Any, *, basis: str = "number") -> None:
        x = np.asarray(sizes, dtype=np.float64).ravel()
        f = np.asarray(passing_fraction, dtype=np.float64).ravel()
        if x.size < 2 or x.size != f.size:
            raise InputError(field="SieveTable.sizes", value=(x.size, f.size),
                             allowed="sizes and passing_fraction need the same length >= 2")
        if not np.all(np.isfinite(x)) or x[0] <= 0.0 or np.any(np.diff(x) <= 0.0):
            raise InputError(field="SieveTable.sizes", value=x.tolist(),
                             allowed="must be finite, > 0 and strictly increasing")
        if not np.all(np.isfinite(f)) or np.any(np.diff(f) < 0.0):
            raise InputError(field="SieveTable.passing_fraction", value=f.tolist(),
                             allowed="must be finite and non-decreasing")
        if abs(f[0]) > 1e-9 or abs(f[-1] - 1.0) > 1e-9:
            raise InputError(field="SieveTable.passing_fraction", value=f.tolist(),
                             allowed="must start at 0 and end at 1 (fractions, not percent)")
        if basis not in ("number", "mass"):
            raise InputError(field="SieveTable.basis", value=basis, allowed="must be 'number' or 'mass'")
        f = f.copy()
        f[0], f[-1] = 0.0, 1.0
        self.sizes = x
        self.passing_fraction = f
        self.basis = basis
        a, b = x[:-1], x[1:]
        w = np.diff(f)  # fraction (of count or mass) in each bin
        if basis == "number":
            self._bin_prob = w
        else:
            # mass density in a bin is w/(b-a); number density ~ that / s^3; integrate over the bin
            num = w / (b - a) * 0.5 * (a**-2 - b**-2)
            self._bin_prob = num / num.sum()
        self._bin_cdf = np.concatenate(([0.0], np.cumsum(self._bin_prob)))
        self._bin_cdf[-1] = 1.0

    def sample(self, n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
        n = _check_count(n)
        u = as_rng(rng).random(n)
        if self.basis == "number":
            return np.interp(u, self.passing_fraction, self.sizes)
        i = np.searchsorted(self._bin_cdf, u, side="right") - 1
        i = np.clip(i, 0, self.sizes.size - 2)
        while np.any(self._bin_prob[i] == 0.0):  # u fell on an empty bin's edge (measure zero)
            i = np.where(self._bin_prob[i] == 0.0, np.minimum(i + 1, self.sizes.size - 2), i)
        a, b = self.sizes[i], self.sizes[i + 1]
        v = (u - self._bin_cdf[i]) / self._bin_prob[i]
        # inverse CDF of a density ~ s^-3 on [a, b]
        return (a**-2 - np.clip(v, 0.0, 1.0) * (a**-2 - b**-2)) ** -0.5

    def moment(self, k: int) -> float:
        a, b = self.sizes[:-1], self.sizes[1:]
        if self.basis == "number":
            per_bin = (b ** (k + 1) - a ** (k + 1)) / ((k + 1) * (b - a))
        else:
            # E[s^k] on [a, b] for density ~ s^-3
            norm = 0.5 * (a**-2 - b**-2)
            if k == 2:
                integral = np.log(b / a)
            else:
                integral = (b ** (k - 2) - a ** (k - 2)) / (k - 2)
            per_bin = integral / norm
        return float(np.sum(self._bin_prob * per_bin))

    def passing(self, sizes: Any) -> np.ndarray:
        """Cumulative fraction (of the table's basis) finer than ``sizes``, from the table."""
        return np.interp(np.asarray(sizes, dtype=np.float64), self.sizes, self.passing_fraction)

    @property
    def support(self) -> tuple[float, float]:
        return (float(self.sizes[0]), float(self.sizes[-1]))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "sieve", "sizes": self.sizes.tolist(),
                "passing_fraction": self.passing_fraction.tolist(), "basis": self.basis}


_KINDS = {"constant": Constant, "uniform": Uniform, "normal": Normal, "lognormal": LogNormal,
          "sieve": SieveTable}


def distribution_from_dict(d: dict[str, Any]) -> SizeDistribution:
    """Rebuild a distribution from :meth:`SizeDistribution.to_dict` output (e.g. a checkpoint)."""
    if not isinstance(d, dict) or d.get("kind") not in _KINDS:
        raise InputError(field="distribution.kind", value=d.get("kind") if isinstance(d, dict) else d,
                         allowed=f"must be one of {sorted(_KINDS)}")
    args = {k: v for k, v in d.items() if k != "kind"}
    try:
        return _KINDS[d["kind"]](**args)
    except TypeError as exc:
        raise InputError(field="distribution", value=d, allowed=f"parameters do not fit: {exc}") from None
