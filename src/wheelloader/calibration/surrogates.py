"""Surrogate models of a DEM response (e.g. the repose angle) over material parameters.

* :class:`BPNetwork` - the paper's back-propagation network: a multilayer perceptron
  (scikit-learn ``MLPRegressor``, tanh hidden layers, L-BFGS training) on inputs scaled
  to the unit cube and a standardised output; k-fold cross-validated error; inversion
  (multi-start bounded optimisation of ``(f(x) - target)^2``) and the set of inputs whose
  prediction lies within a tolerance of the target.
* :class:`GPSurrogate` - a Gaussian process (Matern 5/2 with one length scale per input,
  plus a white-noise term for the seed-to-seed scatter of DEM results), giving a mean
  and a standard deviation at any input.
* :func:`expected_improvement` - expected improvement of the mismatch ``|f(x) - t|``
  under a Gaussian prediction ``f(x) ~ N(mu, sigma^2)``, in closed form:

      EI = E[max(b - |F - t|, 0)]
         = int_{t-b}^{t} (b - t + F) p(F) dF + int_{t}^{t+b} (b + t - F) p(F) dF

  where ``b`` is the best mismatch so far; with ``int_l^u F p(F) dF = mu (Phi(z_u) -
  Phi(z_l)) - sigma (phi(z_u) - phi(z_l))`` both parts are elementary.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np
from scipy import optimize, stats
from threadpoolctl import threadpool_limits

from ..errors import InputError

__all__ = ["BPNetwork", "GPSurrogate", "expected_improvement", "mismatch_samples_ei", "sobol_points"]


def _as_2d(x: np.ndarray | Sequence, k: int | None = None) -> np.ndarray:
    a = np.atleast_2d(np.asarray(x, dtype=float))
    if k is not None and a.shape[1] != k:
        raise InputError(field="inputs", value=f"shape {a.shape}", allowed=f"(n, {k}) array")
    if not np.all(np.isfinite(a)):
        raise InputError(field="inputs", value="non-finite", allowed="finite values")
    return a


def _training_data(x, y, n_min: int, k: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Inputs (n, k) and outputs (n,) as float arrays; InputError unless n >= ``n_min`` of each."""
    x = _as_2d(x, k)
    y = np.asarray(y, dtype=float).ravel()
    if y.shape[0] != x.shape[0] or x.shape[0] < n_min:
        raise InputError(
            field="training data",
            value=f"{x.shape[0]} inputs, {y.shape[0]} outputs",
            allowed=f"the same number (>= {n_min}) of inputs and outputs",
        )
    return x, y


def sobol_points(lo: np.ndarray, hi: np.ndarray, n: int, seed: int = 0) -> np.ndarray:
    """``n`` scrambled Sobol points in the box [lo, hi] (n rounded up to a power of two)."""
    from scipy.stats import qmc

    m = int(np.ceil(np.log2(max(n, 2))))
    unit = qmc.Sobol(d=len(lo), scramble=True, rng=seed).random_base2(m)
    return lo + unit * (hi - lo)


class _Scaled:
    """Inputs scaled to the unit cube of the training bounds, output standardised."""

    def _set_scaling(
        self, x: np.ndarray, y: np.ndarray, lo: np.ndarray | None, hi: np.ndarray | None
    ) -> None:
        self.lo = x.min(axis=0) if lo is None else np.asarray(lo, dtype=float)
        self.hi = x.max(axis=0) if hi is None else np.asarray(hi, dtype=float)
        span = self.hi - self.lo
        self.span = np.where(span > 0, span, 1.0)
        self.y_mean = float(y.mean())
        self.y_std = float(y.std()) or 1.0

    def _u(self, x: np.ndarray) -> np.ndarray:
        return (x - self.lo) / self.span


class BPNetwork(_Scaled):
    """Back-propagation (MLP) surrogate ``y = f(x)``; ``x`` (n, k) in SI units, ``y`` (n,).

    ``hidden`` layer sizes (default one layer of 10 tanh neurons), ``alpha`` L2 penalty,
    ``ensemble`` number of networks from different seeds averaged (reduces the variance
    of a small training set), ``seed`` for reproducibility.
    """

    def __init__(
        self,
        hidden: Sequence[int] = (10,),
        *,
        alpha: float = 1e-3,
        ensemble: int = 3,
        seed: int = 0,
        max_iter: int = 2000,
    ) -> None:
        if ensemble < 1 or not hidden or min(hidden) < 1:
            raise InputError(
                field="hidden/ensemble",
                value=(tuple(hidden), ensemble),
                allowed="at least one hidden layer of >= 1 neuron and ensemble >= 1",
            )
        self.hidden = tuple(int(h) for h in hidden)
        self.alpha = float(alpha)
        self.ensemble = int(ensemble)
        self.seed = int(seed)
        self.max_iter = int(max_iter)
        self.models: list = []

    def fit(
        self, x: np.ndarray, y: np.ndarray, lo: np.ndarray | None = None, hi: np.ndarray | None = None
    ) -> BPNetwork:
        """Train on inputs ``x`` (n, k) and outputs ``y`` (n,); ``lo``/``hi`` the input box."""
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.neural_network import MLPRegressor

        x, y = _training_data(x, y, 4)
        self._set_scaling(x, y, lo, hi)
        u, v = self._u(x), (y - self.y_mean) / self.y_std
        self.models = []
        for i in range(self.ensemble):
            net = MLPRegressor(
                hidden_layer_sizes=self.hidden,
                activation="tanh",
                solver="lbfgs",
                alpha=self.alpha,
                max_iter=self.max_iter,
                random_state=self.seed + i,
            )
            # small dense problems: BLAS threads only add contention (and oversubscribe sweep workers)
            with warnings.catch_warnings(), threadpool_limits(1):
                warnings.simplefilter("ignore", ConvergenceWarning)
                net.fit(u, v)
            self.models.append(net)
        self.k = x.shape[1]
        return self

    def predict(self, x: np.ndarray) -> np.ndarray:
        """Predicted outputs (m,) at inputs ``x`` (m, k)."""
        if not self.models:
            raise RuntimeError("BPNetwork.predict called before fit")
        u = self._u(_as_2d(x, self.k))
        v = np.mean([self._forward(m, u) for m in self.models], axis=0)
        return self.y_mean + self.y_std * v

    @staticmethod
    def _forward(net, u: np.ndarray) -> np.ndarray:
        """The trained network's forward pass (tanh hidden layers, identity output).

        Same arithmetic as ``MLPRegressor.predict`` without its per-call input checks,
        which dominate the cost of the thousands of small calls an inversion makes.
        """
        a = u
        last = len(net.coefs_) - 1
        for i, (w, b) in enumerate(zip(net.coefs_, net.intercepts_, strict=True)):
            a = a @ w + b
            if i < last:
                a = np.tanh(a)
        return a[:, 0]

    def cross_validate(self, x: np.ndarray, y: np.ndarray, folds: int = 5, seed: int = 0) -> dict:
        """k-fold cross-validated error of this architecture on (x, y), in units of y.

        Returns ``rmse``, ``mae``, ``max_abs`` and ``folds``; every point is predicted by
        a network that did not see it.
        """
        from sklearn.model_selection import KFold

        x = _as_2d(x)
        y = np.asarray(y, dtype=float).ravel()
        folds = int(min(folds, x.shape[0]))
        if folds < 2:
            raise InputError(field="folds", value=folds, allowed=">= 2 and at most the number of points")
        pred = np.empty_like(y)
        lo, hi = x.min(axis=0), x.max(axis=0)
        for train, test in KFold(folds, shuffle=True, random_state=seed).split(x):
            net = BPNetwork(
                self.hidden, alpha=self.alpha, ensemble=self.ensemble, seed=self.seed, max_iter=self.max_iter
            ).fit(x[train], y[train], lo, hi)
            pred[test] = net.predict(x[test])
        err = pred - y
        return {
            "rmse": float(np.sqrt(np.mean(err**2))),
            "mae": float(np.mean(np.abs(err))),
            "max_abs": float(np.max(np.abs(err))),
            "folds": folds,
        }

    def invert(
        self,
        target: float,
        lo: np.ndarray,
        hi: np.ndarray,
        *,
        n_starts: int = 16,
        seed: int = 0,
        start: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Inputs in the box [lo, hi] whose prediction equals ``target``.

        Multi-start L-BFGS-B on ``(f(x) - target)^2`` from ``start`` (if given) and Sobol
        points. Returns ``(solutions (m, k), predictions (m,))`` sorted by mismatch; the
        first row comes from ``start`` when it converges as well as the others.
        """
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        starts = sobol_points(lo, hi, n_starts, seed)[:n_starts]
        if start is not None:
            starts = np.vstack([np.asarray(start, float), starts])

        def objective(p: np.ndarray) -> float:
            return float((self.predict(p[None, :])[0] - target) ** 2)

        sols, preds = [], []
        for s in starts:
            res = optimize.minimize(objective, s, method="L-BFGS-B", bounds=list(zip(lo, hi, strict=True)))
            sols.append(res.x)
            preds.append(self.predict(res.x[None, :])[0])
        sols, preds = np.array(sols), np.array(preds)
        order = np.argsort(np.abs(preds - target), kind="stable")
        return sols[order], preds[order]


class GPSurrogate(_Scaled):
    """Gaussian-process surrogate with mean and standard deviation, inputs in the box [lo, hi].

    Kernel: constant x Matern(nu = 2.5, one length scale per input on the unit cube)
    + white noise (the DEM's seed-to-seed scatter; its level is fitted). ``noise_floor``
    (units of y, e.g. deg; optional) is the known seed-to-seed standard deviation of one
    evaluation: the fitted noise is kept at or above half its variance (0.71 x the
    standard deviation), because a dozen noisy runs otherwise let the likelihood explain
    the scatter as signal (fitted noise 0.004-0.16 deg against a measured 0.35 deg).
    """

    def __init__(
        self,
        lo: np.ndarray,
        hi: np.ndarray,
        *,
        seed: int = 0,
        restarts: int = 4,
        noise_floor: float | None = None,
    ) -> None:
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        if self.lo.shape != self.hi.shape or not np.all(self.hi > self.lo):
            raise InputError(field="bounds", value=(self.lo.tolist(), self.hi.tolist()), allowed="low < high")
        if noise_floor is not None and not (math.isfinite(float(noise_floor)) and float(noise_floor) >= 0):
            raise InputError(field="noise_floor", value=noise_floor, allowed="a finite std. deviation >= 0")
        self.seed = int(seed)
        self.restarts = int(restarts)
        self.noise_floor = None if noise_floor is None else float(noise_floor)
        self.model = None

    def fit(self, x: np.ndarray, y: np.ndarray) -> GPSurrogate:
        """Fit to inputs ``x`` (n, k) and outputs ``y`` (n,)."""
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.gaussian_process import GaussianProcessRegressor
        from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

        x, y = _training_data(x, y, 2, self.lo.size)
        self._set_scaling(x, y, self.lo, self.hi)
        k = self.lo.size
        noise_lo, noise_hi, noise0 = 1e-6, 5e-1, 1e-3
        if self.noise_floor:  # known scatter, in the scaled units of the fit
            noise_lo = min(0.5 * (self.noise_floor / self.y_std) ** 2, 0.5 * noise_hi)
            noise0 = max(noise0, 2.0 * noise_lo)
        kernel = ConstantKernel(1.0, (1e-2, 1e2)) * Matern(
            np.full(k, 0.5), (5e-2, 2e1), nu=2.5
        ) + WhiteKernel(noise0, (noise_lo, noise_hi))
        self.model = GaussianProcessRegressor(
            kernel, normalize_y=False, n_restarts_optimizer=self.restarts, random_state=self.seed
        )
        with warnings.catch_warnings(), threadpool_limits(1):
            warnings.simplefilter("ignore", ConvergenceWarning)
            self.model.fit(self._u(x), (y - self.y_mean) / self.y_std)
        return self

    def predict(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mean (m,) and standard deviation (m,) of the prediction at ``x`` (m, k), units of y.

        The standard deviation is that of the latent function (the fitted white noise,
        i.e. the seed scatter, is not included): it is the uncertainty of the surrogate.
        """
        if self.model is None:
            raise RuntimeError("GPSurrogate.predict called before fit")
        u = self._u(_as_2d(x, self.lo.size))
        mu, sd = self.model.predict(u, return_std=True)
        noise = self.noise_variance_scaled()
        sd = np.sqrt(np.maximum(sd**2 - noise, 1e-12))
        return self.y_mean + self.y_std * mu, self.y_std * sd

    def noise_variance_scaled(self) -> float:
        params = self.model.kernel_.get_params()
        return float(params.get("k2__noise_level", 0.0))

    @property
    def noise_std(self) -> float:
        """Fitted white-noise standard deviation in units of y (e.g. the seed scatter [deg])."""
        return float(np.sqrt(self.noise_variance_scaled()) * self.y_std)


def expected_improvement(mu: np.ndarray, sigma: np.ndarray, target: float, best: float) -> np.ndarray:
    """Expected improvement of the mismatch ``|F - target|`` below ``best`` for F ~ N(mu, sigma^2).

    ``mu``, ``sigma`` (m,) the Gaussian prediction; ``best`` the smallest mismatch found so
    far (>= 0), in the same units. Closed form, see the module docstring; for sigma -> 0
    it tends to ``max(best - |mu - target|, 0)``.
    """
    mu = np.asarray(mu, dtype=float)
    s = np.maximum(np.asarray(sigma, dtype=float), 1e-12)
    b = max(float(best), 0.0)
    t = float(target)

    def part(alpha: float, beta: float, lower: float, upper: float) -> np.ndarray:
        zl, zu = (lower - mu) / s, (upper - mu) / s
        d_cdf = stats.norm.cdf(zu) - stats.norm.cdf(zl)
        d_pdf = stats.norm.pdf(zu) - stats.norm.pdf(zl)
        return alpha * d_cdf + beta * (mu * d_cdf - s * d_pdf)

    ei = part(b - t, 1.0, t - b, t) + part(b + t, -1.0, t, t + b)
    return np.maximum(ei, 0.0)


def mismatch_samples_ei(
    mus: np.ndarray,
    sigmas: np.ndarray,
    targets: np.ndarray,
    scales: np.ndarray,
    best: float,
    n_samples: int = 256,
    seed: int = 0,
) -> np.ndarray:
    """Monte-Carlo expected improvement of ``max_j |F_j - t_j| / scale_j`` for several outputs.

    ``mus``, ``sigmas`` (m, q) independent Gaussian predictions of q outputs; ``targets``,
    ``scales`` (q,); ``best`` the smallest combined mismatch so far. Returns (m,).
    """
    rng = np.random.default_rng(seed)
    z = rng.standard_normal((n_samples, 1, mus.shape[1]))
    f = mus[None] + sigmas[None] * z
    g = np.max(np.abs(f - targets) / scales, axis=2)
    return np.mean(np.maximum(best - g, 0.0), axis=0)
