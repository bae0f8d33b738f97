"""Calibrators in the manner of scikit-learn estimators: grid, BP network, Bayesian optimisation.

Parameters go to the constructor, :meth:`Calibrator.fit` ``(targets)`` runs the calibration and
returns the calibrator, whose results are attributes ending in ``_``: ``result_`` (a
:class:`CalibrationResult`), ``params_``, ``simulated_``, ``converged_``, ``dem_runs_``,
``consistent_set_`` (parameter samples consistent with the targets) and ``history_`` (the
table of every run). Every calibrator drives the same *simulator* (a picklable callable
``params -> dict``, e.g. :func:`~wheelloader.calibration.repose.repose_simulation`) through the
resumable sweep runner, so an interrupted calibration resumes from its store. The methods
are described in :mod:`wheelloader.calibration.calibrate`.
"""

from __future__ import annotations

import math
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from ..errors import InputError
from ..results import Result, to_jsonable
from .designs import check_bounds, latin_hypercube
from .surrogates import BPNetwork, GPSurrogate, expected_improvement, mismatch_samples_ei, sobol_points
from .sweeps import Job, ResultStore, run_sweep
from .targets import Target, make_targets, mismatch

__all__ = [
    "CalibrationResult",
    "Calibrator",
    "GridCalibrator",
    "BPCalibrator",
    "BayesCalibrator",
    "DEFAULT_BOUNDS",
]

#: default search box of the three calibration factors (typical ranges for ores and rock)
DEFAULT_BOUNDS: dict[str, tuple[float, float]] = {
    "restitution": (0.2, 0.8),
    "static_friction": (0.2, 1.0),
    "rolling_friction": (0.02, 0.4),
}

#: ``predictor(points (m, k)) -> (inside the consistent set (m,), predicted outputs (m, targets))``
Predictor = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class CalibrationResult(Result):
    """Outcome of a calibration (frozen: a new calibration gives a new result).

    ``params`` calibrated factor values; ``simulated`` the simulator outputs of the DEM
    run at ``params``; ``dem_runs`` simulator runs used; ``converged`` whether that run
    is within tolerance of every target; ``runs`` a DataFrame of every run (phase,
    factors, outputs, mismatch in tolerances); ``consistent`` (m, k) parameter samples
    consistent with the targets and ``consistent_ranges`` their per-factor (min, max);
    ``consistent_fraction`` the share of the search box they cover; ``surrogate_error``
    the BP network's cross-validated error per target (bp only); ``wall_s`` [s].
    """

    method: str
    factors: list[str]
    bounds: dict[str, tuple[float, float]]
    params: dict[str, float]
    simulated: dict[str, float]
    targets: list[Target]
    dem_runs: int
    converged: bool
    runs: Any = field(repr=False)
    consistent: np.ndarray = field(repr=False)
    consistent_ranges: dict[str, tuple[float, float]]
    consistent_fraction: float
    surrogate_error: dict[str, dict] | None
    wall_s: float
    note: str
    _predictor: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = field(default=None, repr=False)

    def contains(self, params: Mapping[str, float]) -> bool:
        """Whether ``params`` lies in the consistent set (by the method's surrogate/interpolant)."""
        if self._predictor is None:
            return False
        x = np.array([[float(params[f]) for f in self.factors]])
        return bool(self._predictor(x)[0])

    def mismatch(self) -> dict[str, float]:
        """Simulated minus target at the calibrated parameters, per target."""
        return {t.name: float(self.simulated.get(t.name, math.nan) - t.value) for t in self.targets}


    def to_dict(self) -> dict[str, Any]:
        """The result as a plain, JSON-ready dict: method, params, simulated outputs, targets,
        runs, convergence, the consistent set's size, share of the box and ranges, the surrogate
        error, wall time [s] and the note (SI units; angles in degrees)."""
        return to_jsonable(
            {
                "method": self.method,
                "params": dict(self.params),
                "simulated": dict(self.simulated),
                "targets": {t.name: {"value": t.value, "tolerance": t.tolerance} for t in self.targets},
                "dem_runs": self.dem_runs,
                "converged": self.converged,
                "consistent_set": {
                    "samples": int(len(self.consistent)),
                    "fraction_of_box": self.consistent_fraction,
                    "ranges": {k: list(v) for k, v in self.consistent_ranges.items()},
                },
                "surrogate_error": self.surrogate_error,
                "wall_s": self.wall_s,
                "note": self.note,
            }
        )


class _Evaluator:
    """Runs points through the sweep runner and keeps every outcome in order."""

    def __init__(self, simulator, store, factors, targets, fixed, seed, workers, scheduler, progress):
        self.simulator = simulator
        self.store = store
        self.factors = factors
        self.targets = targets
        self.fixed = dict(fixed or {})
        self.seed = seed
        self.workers = workers
        self.scheduler = scheduler
        self.progress = progress
        self.rows: list[dict] = []

    def params_for(self, point: Mapping[str, float]) -> dict:
        return {**self.fixed, **{f: float(point[f]) for f in self.factors}, "seed": self.seed}

    def __call__(self, points: Sequence[Mapping[str, float]], phase: str) -> list[dict | None]:
        jobs = [Job(self.params_for(p), label=phase) for p in points]
        run_sweep(
            jobs,
            self.simulator,
            self.store,
            workers=self.workers,
            scheduler=self.scheduler,
            progress=self.progress,
            description=f"calibration ({phase})",
        )
        out: list[dict | None] = []
        for p, job in zip(points, jobs, strict=True):
            rec = self.store.get(job.key) or {}
            res = rec.get("results", {}) if rec.get("status") == "ok" else None
            row = {
                "phase": phase,
                **{f: float(p[f]) for f in self.factors},
                "status": rec.get("status", "missing"),
                "key": job.key,
            }
            if res is not None:
                row.update({t.name: res.get(t.name) for t in self.targets})
                row["mismatch"] = mismatch(res, self.targets)
                for extra in ("angle_spread_deg", "angle_sem_deg", "runtime_s", "particles"):
                    if extra in res:
                        row[extra] = res[extra]
            else:
                row["mismatch"] = math.nan
                row["error"] = rec.get("error", "")
            self.rows.append(row)
            out.append(res)
        return out

    @property
    def runs(self) -> int:
        return len(self.rows)

    def table(self):
        import pandas as pd

        return pd.DataFrame(self.rows)

    def training(self) -> tuple[np.ndarray, np.ndarray]:
        ok = [r for r in self.rows if np.isfinite(r["mismatch"])]
        x = np.array([[r[f] for f in self.factors] for r in ok])
        y = np.array([[r[t.name] for t in self.targets] for r in ok], dtype=float)
        return x, y



def _fit_gps(lo, hi, seed, x, y, tgts, scatter) -> list[GPSurrogate]:
    return [
        GPSurrogate(lo, hi, seed=seed, noise_floor=scatter.get(t.name)).fit(x, y[:, j])
        for j, t in enumerate(tgts)
    ]


def _straddle_points(gps, tvals, scales, x, lo, hi, n, seed) -> list[np.ndarray]:
    """``n`` new points where membership of the consistent set is least certain (straddle).

    Score per candidate: the smallest over targets of (1.96 sd - | |mu - target| - tol |) / tol;
    candidates within 0.1 (unit cube) of a run or of a point already picked are skipped.
    """
    cand = sobol_points(lo, hi, 4096, seed)
    score = np.full(len(cand), np.inf)
    for g, t, sc in zip(gps, tvals, scales, strict=True):
        mu, sd = g.predict(cand)
        score = np.minimum(score, (1.96 * sd - np.abs(np.abs(mu - t) - sc)) / sc)
    span = hi - lo
    taken = [np.asarray(p, dtype=float) for p in x]
    picked: list[np.ndarray] = []
    for i in np.argsort(-score):
        if all(np.linalg.norm((cand[i] - q) / span) >= 0.1 for q in taken):
            picked.append(cand[i])
            taken.append(cand[i])
            if len(picked) == n:
                break
    return picked


def _gp_inversion(gps, tvals, scales, start, lo, hi, seed) -> np.ndarray:
    """Parameters minimising the GP's expected squared mismatch, nearest to ``start``.

    Objective: sum over targets of ((mu - target)^2 + sd^2) / tol^2 (the expected squared
    mismatch of the latent response, so points far from the data are not chosen on a
    confident-looking extrapolation) + a 1e-3 pull towards ``start`` in the unit cube.
    """
    span = hi - lo

    def objective(p: np.ndarray) -> float:
        total = 1e-3 * float(np.sum(((p - start) / span) ** 2))
        for g, t, sc in zip(gps, tvals, scales, strict=True):
            mu, sd = g.predict(p[None, :])
            total += float(((mu[0] - t) ** 2 + sd[0] ** 2) / sc**2)
        return total

    starts = [np.asarray(start, dtype=float), *sobol_points(lo, hi, 4, seed + 3)]
    return np.clip(_bounded_minimum(objective, starts, lo, hi), lo, hi)


def _bounded_minimum(objective, starts, lo, hi) -> np.ndarray:
    """The best of L-BFGS-B runs of ``objective`` inside the box [lo, hi], one from each start."""
    from scipy import optimize

    sols = [
        optimize.minimize(objective, s0, method="L-BFGS-B", bounds=list(zip(lo, hi, strict=True)))
        for s0 in starts
    ]
    return min(sols, key=lambda r: r.fun).x


def _grid_points(factors, lo, hi, levels):
    axes = [np.linspace(a, b, levels) for a, b in zip(lo, hi, strict=True)]
    mesh = np.meshgrid(*axes, indexing="ij")
    pts = np.column_stack([m.ravel() for m in mesh])
    return axes, [dict(zip(factors, map(float, row), strict=True)) for row in pts]


def _consistent(samples: np.ndarray, mask: np.ndarray, factors, lo, hi):
    inside = samples[mask]
    ranges = {
        f: (float(inside[:, j].min()), float(inside[:, j].max())) if len(inside) else (math.nan, math.nan)
        for j, f in enumerate(factors)
    }
    return inside, ranges, float(mask.mean()) if mask.size else 0.0



@dataclass
class _Problem:
    """One fit's validated inputs: targets, factors and their box, the evaluator, the samples of
    the box the consistent set is drawn from."""

    targets: list[Target]
    bounds: dict[str, tuple[float, float]]
    factors: list[str]
    lo: np.ndarray
    hi: np.ndarray
    evaluate: _Evaluator
    samples: np.ndarray

    @property
    def tvals(self) -> np.ndarray:
        return np.array([t.value for t in self.targets])

    @property
    def scales(self) -> np.ndarray:
        return np.array([t.tolerance for t in self.targets])

    def point(self, x: np.ndarray) -> dict[str, float]:
        return dict(zip(self.factors, map(float, x), strict=True))

    def outputs(self, y_row: np.ndarray) -> dict[str, float]:
        return dict(zip([t.name for t in self.targets], map(float, y_row), strict=True))


@dataclass(frozen=True)
class _Outcome:
    """What a search found: the best parameters (unit: the factors'), their simulated outputs and
    mismatch (in tolerances), the consistent-set predictor, the method's note, the surrogate error."""

    best_x: np.ndarray
    simulated: dict[str, float]
    best_mismatch: float
    predictor: Predictor | None
    note: str
    surrogate_error: dict[str, dict] | None = None


class Calibrator:
    """Base of the calibrators: calibrate the factors in ``bounds`` so the simulator's outputs
    match the targets given to :meth:`fit`.

    ``simulator(params) -> {output name: value}`` is called with ``fixed_params`` plus one value
    per factor plus ``seed``; ``bounds`` factor name -> (low, high) in the factor's unit (default
    :data:`DEFAULT_BOUNDS`); ``budget`` the most simulator runs; ``tolerances`` per target name
    (default 0.5 deg for angles, 1 % of the value otherwise); ``store`` a sweep store directory
    (default: a temporary one) so a re-run reuses finished runs; ``workers``/``scheduler`` as
    :func:`~wheelloader.calibration.sweeps.run_sweep`; ``n_consistent_samples`` Sobol points of
    the box from which the consistent set is drawn.
    """

    method: ClassVar[str] = ""

    def __init__(
        self,
        simulator: Callable[[dict], Mapping[str, Any]],
        *,
        bounds: Mapping[str, tuple[float, float]] | None = None,
        budget: int | None = None,
        tolerances: Mapping[str, float] | None = None,
        fixed_params: Mapping[str, Any] | None = None,
        seed: int = 0,
        store: ResultStore | str | Path | None = None,
        workers: int | None = 1,
        scheduler: Any = None,
        progress: bool = True,
        n_consistent_samples: int = 4096,
    ) -> None:
        self.simulator = simulator
        self.bounds = bounds
        self.budget = budget
        self.tolerances = tolerances
        self.fixed_params = fixed_params
        self.seed = seed
        self.store = store
        self.workers = workers
        self.scheduler = scheduler
        self.progress = progress
        self.n_consistent_samples = n_consistent_samples

    def fit(self, targets: Mapping[str, float] | Sequence[Target]) -> Calibrator:
        """Calibrate to ``targets`` (output name -> measured value, e.g. ``"repose_angle_deg"``
        [deg], ``"bulk_density_kg_m3"`` [kg/m^3], or :class:`Target` objects); returns ``self``
        with the ``*_`` result attributes set."""
        problem = self._problem(targets)
        start = time.perf_counter()
        outcome = self._search(problem)
        result = self._result(problem, outcome, time.perf_counter() - start)
        self.result_ = result
        self.params_ = result.params
        self.simulated_ = result.simulated
        self.converged_ = result.converged
        self.dem_runs_ = result.dem_runs
        self.consistent_set_ = result.consistent
        self.history_ = result.runs
        return self

    # steps of fit ------------------------------------------------------------------------------
    def _check(self, targets: list[Target]) -> None:
        """Method-specific input checks (before any run)."""
        if self.budget is not None and int(self.budget) < 2:
            raise InputError(field="budget", value=self.budget, allowed="at least 2 simulator runs")

    def _problem(self, targets: Mapping[str, float] | Sequence[Target]) -> _Problem:
        tgts = make_targets(targets, self.tolerances)
        bounds = dict(self.bounds or DEFAULT_BOUNDS)
        factors = list(bounds)
        lo, hi = check_bounds(bounds)
        self._check(tgts)
        store = self.store
        if store is None:
            store = ResultStore(tempfile.mkdtemp(prefix="wheelloader-calibration-"))
        elif not isinstance(store, ResultStore):
            store = ResultStore(store)
        ev = _Evaluator(
            self.simulator, store, factors, tgts, self.fixed_params, self.seed, self.workers,
            self.scheduler, self.progress,
        )
        samples = sobol_points(lo, hi, self.n_consistent_samples, self.seed + 1)
        return _Problem(tgts, bounds, factors, lo, hi, ev, samples)

    def _search(self, problem: _Problem) -> _Outcome:
        raise NotImplementedError

    def _result(self, problem: _Problem, found: _Outcome, wall_s: float) -> CalibrationResult:
        tgts, factors, lo, hi = problem.targets, problem.factors, problem.lo, problem.hi
        predictor = found.predictor
        samples = problem.samples
        mask = predictor(samples)[0] if predictor is not None else np.zeros(len(samples), bool)
        # a run within tolerance is consistent by direct evidence, whatever the interpolant says
        # (a grid's best run at a corner of the box lies where no sample of it falls)
        matched = [r for r in problem.evaluate.rows if np.isfinite(r["mismatch"]) and r["mismatch"] <= 1.0]
        runs_inside = np.array([[r[f] for f in factors] for r in matched]).reshape(-1, len(factors))
        inside, ranges, frac = _consistent(
            np.vstack([samples, runs_inside]), np.concatenate([mask, np.ones(len(runs_inside), bool)]),
            factors, lo, hi,
        )
        frac = float(mask.mean()) if mask.size else 0.0
        k = len(factors)
        names = ", ".join(t.name for t in tgts)
        identif = (
            f"{names} alone cannot identify {k} parameters: {frac:.0%} of the search box is consistent "
            f"with the target(s) (ranges: "
            + "; ".join(f"{f} {a:.3g}-{b:.3g}" for f, (a, b) in ranges.items())
            + "). "
            if len(tgts) < k
            else f"{frac:.0%} of the search box is consistent with the targets. "
        )
        converged = found.best_mismatch <= 1.0
        note = (
            identif
            + found.note
            + ("" if converged else "; NOT converged: no run within tolerance (raise --budget)")
        )
        return CalibrationResult(
            method=self.method,
            factors=factors,
            bounds={f: (float(a), float(b)) for f, a, b in zip(factors, lo, hi, strict=True)},
            params=problem.point(found.best_x),
            simulated=found.simulated,
            targets=tgts,
            dem_runs=problem.evaluate.runs,
            converged=converged,
            runs=problem.evaluate.table(),
            consistent=inside,
            consistent_ranges=ranges,
            consistent_fraction=frac,
            surrogate_error=found.surrogate_error,
            wall_s=wall_s,
            note=note,
            _predictor=(lambda pts: predictor(pts)[0]) if predictor is not None else None,
        )


class GridCalibrator(Calibrator):
    """A full factorial of ``levels`` levels per factor inside the bounds (4 x 4 x 4 = 64 DEM runs
    for restitution, static and rolling friction; a ``budget`` sets the levels to
    floor(budget^(1/k))); the run closest to the targets wins, the consistent set is read off the
    linear interpolation between the grid runs."""

    method: ClassVar[str] = "grid"

    def __init__(
        self, simulator: Callable[[dict], Mapping[str, Any]], *, levels: int = 4, **kwargs: Any
    ) -> None:
        super().__init__(simulator, **kwargs)
        self.levels = levels

    def _n_levels(self, k: int) -> int:
        n_levels = int(self.levels)
        if self.budget is not None:
            n_levels = max(2, int(math.floor(int(self.budget) ** (1.0 / k) + 1e-9)))
        return n_levels

    def _grid(self, problem: _Problem):
        """Run the grid: (axes, levels, x, y, index of the best run, its mismatch)."""
        k = len(problem.factors)
        n_levels = self._n_levels(k)
        if n_levels < 2:
            raise InputError(field="levels", value=self.levels, allowed="at least 2 levels per factor")
        axes, points = _grid_points(problem.factors, problem.lo, problem.hi, n_levels)
        problem.evaluate(points, "grid")
        x, y = problem.evaluate.training()
        if len(x) == 0:
            raise InputError("every simulator run of the grid failed; see the run table for the errors")
        mism = np.max(np.abs(y - problem.tvals) / problem.scales, axis=1)
        i_best = int(np.argmin(mism))
        return axes, n_levels, x, y, i_best, float(mism[i_best])

    def _search(self, problem: _Problem) -> _Outcome:
        axes, n_levels, x, y, i_best, best_mismatch = self._grid(problem)
        k = len(problem.factors)
        tvals, scales = problem.tvals, problem.scales
        predictor = None
        if len(x) == n_levels**k:
            from scipy.interpolate import RegularGridInterpolator

            grids = [
                RegularGridInterpolator(axes, y[:, j].reshape([n_levels] * k))
                for j in range(len(problem.targets))
            ]

            def predictor(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
                pred = np.column_stack([g(pts) for g in grids])
                return np.all(np.abs(pred - tvals) <= scales, axis=1), pred

        # with failed runs the consistent set stays empty: no interpolant over a holed grid
        note = f"grid of {n_levels}^{k} = {n_levels**k} runs, linear interpolation between grid runs"
        return _Outcome(x[i_best], problem.outputs(y[i_best]), best_mismatch, predictor, note)


class BPCalibrator(GridCalibrator):
    """The grid (one run of the ``budget`` kept back), a BP network (MLP) fitted to it per target,
    its k-fold cross-validated error reported, the network inverted (bounded optimisation
    started at the best grid run) to a parameter set that hits the targets, and that set verified
    by one more DEM run; the consistent set widens the tolerance by the cross-validated RMSE."""

    method: ClassVar[str] = "bp"

    def _n_levels(self, k: int) -> int:
        n_levels = super()._n_levels(k)
        if self.budget is not None and n_levels**k + 1 > int(self.budget):
            n_levels = max(2, int(math.floor((int(self.budget) - 1) ** (1.0 / k) + 1e-9)))
        return n_levels

    def _search(self, problem: _Problem) -> _Outcome:
        _, n_levels, x, y, i_best, best_mismatch = self._grid(problem)
        tgts, lo, hi, seed = problem.targets, problem.lo, problem.hi, self.seed
        tvals, scales = problem.tvals, problem.scales
        best_x, simulated = x[i_best], problem.outputs(y[i_best])
        nets = [BPNetwork(seed=seed).fit(x, y[:, j], lo, hi) for j in range(len(tgts))]
        surrogate_error = {t.name: nets[j].cross_validate(x, y[:, j], seed=seed) for j, t in enumerate(tgts)}
        rmse = np.array([surrogate_error[t.name]["rmse"] for t in tgts])

        def bp_pred(pts: np.ndarray) -> np.ndarray:
            return np.column_stack([n.predict(pts) for n in nets])

        def predictor(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            pred = bp_pred(pts)
            return np.all(np.abs(pred - tvals) <= scales + rmse, axis=1), pred

        # inversion: nearest point to the best grid run (unit-cube distance) that the network maps
        # onto the target; the tiny distance term picks one point of the consistent surface
        span = hi - lo

        def objective(p: np.ndarray) -> float:
            miss = (bp_pred(p[None, :])[0] - tvals) / scales
            return float(np.sum(miss**2) + 1e-3 * np.sum(((p - best_x) / span) ** 2))

        inv = _bounded_minimum(objective, [best_x, *sobol_points(lo, hi, 4, seed + 2)], lo, hi)
        res = problem.evaluate([problem.point(inv)], "verify")[0]
        # the verified inversion replaces the grid run unless the grid run was closer
        if res is not None and mismatch(res, tgts) <= best_mismatch:
            best_x = inv
            simulated = {t.name: float(res[t.name]) for t in tgts}
            best_mismatch = mismatch(res, tgts)
        k = len(problem.factors)
        note = (
            f"grid of {n_levels}^{k} runs + BP inversion verified by one DEM run; BP cross-validated "
            + ", ".join(f"RMSE {surrogate_error[t.name]['rmse']:.3g} for {t.name}" for t in tgts)
        )
        return _Outcome(best_x, simulated, best_mismatch, predictor, note, surrogate_error)


class BayesCalibrator(Calibrator):
    """Bayesian optimisation: a Gaussian process per target fitted to a Latin-hypercube start
    (``n_initial`` runs, default 8) and refined one DEM run at a time at the maximum of the
    expected improvement of the mismatch (Jones, Schonlau and Welch, J. Global Optim. 13 (1998)
    455), stopping when a run lies within the tolerance of every target or the budget (default
    16) is spent; one run of the budget is kept for a *verification run* at the GP's inversion
    (the point minimising the expected squared mismatch ``sum(((mu - target)^2 + sd^2) / tol^2)``
    near the best run: the GP mean averages the scatter of the runs around it), which becomes
    the result when it is within tolerance, or when it misses by less than every other run.

    ``seed_scatter`` (per target name, the target's unit) the known seed-to-seed standard
    deviation of one simulator run: the GP noise is kept at or above it (see
    :class:`~wheelloader.calibration.surrogates.GPSurrogate`). ``explore_runs`` (default 0) more
    runs, within the budget, refine the consistent set two at a time where the GP is least sure
    whether the response is inside the tolerance band (the straddle rule of Bryan et al., NIPS
    2005: maximum of 1.96 sd - | |mu - target| - tol |). The consistent set widens the tolerance
    by two GP standard deviations.
    """

    method: ClassVar[str] = "bayes"

    def __init__(
        self,
        simulator: Callable[[dict], Mapping[str, Any]],
        *,
        n_initial: int = 8,
        seed_scatter: Mapping[str, float] | None = None,
        explore_runs: int = 0,
        **kwargs: Any,
    ) -> None:
        super().__init__(simulator, **kwargs)
        self.n_initial = n_initial
        self.seed_scatter = seed_scatter
        self.explore_runs = explore_runs

    def _check(self, targets: list[Target]) -> None:
        names = [t.name for t in targets]
        for name, v in dict(self.seed_scatter or {}).items():
            if name not in names:
                raise InputError(field="seed_scatter", value=name, allowed=f"a target name: {names}")
            if not (math.isfinite(float(v)) and float(v) >= 0):
                raise InputError(
                    field=f"seed_scatter of {name}", value=v, allowed="a standard deviation >= 0"
                )
        explore = self.explore_runs
        if not (isinstance(explore, int | np.integer) and explore >= 0):
            raise InputError(field="explore_runs", value=explore, allowed="a whole number of runs >= 0")
        super()._check(targets)

    def _fit(self, problem: _Problem):
        """(x, y, GPs) of the successful runs so far."""
        x, y = problem.evaluate.training()
        scatter = dict(self.seed_scatter or {})
        return x, y, _fit_gps(problem.lo, problem.hi, self.seed, x, y, problem.targets, scatter)

    def _search(self, problem: _Problem) -> _Outcome:
        n_budget = 16 if self.budget is None else int(self.budget)
        n0 = min(int(self.n_initial), n_budget)
        if n0 < 2:
            raise InputError(field="n_initial", value=self.n_initial, allowed="at least 2 initial runs")
        problem.evaluate(latin_hypercube(problem.bounds, n0, seed=self.seed), "initial")
        x, y, mism, gps = self._sequential(problem, n_budget)
        i_best = int(np.argmin(mism))
        best = (x[i_best], problem.outputs(y[i_best]), float(mism[i_best]))
        verified = "no verification run (budget spent)"
        if problem.evaluate.runs < n_budget:
            best, verified = self._verify(problem, gps, best)
            x, y, gps = self._fit(problem)
        x, y, gps, explored = self._explore(problem, n_budget, x, y, gps)
        if explored:
            verified += f"; {explored} runs refining the consistent set"
        tvals, scales = problem.tvals, problem.scales

        def predictor(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            out = [g.predict(pts) for g in gps]
            mu = np.column_stack([o[0] for o in out])
            sd = np.column_stack([o[1] for o in out])
            return np.all(np.abs(mu - tvals) <= scales + 2.0 * sd, axis=1), mu

        return _Outcome(*best, predictor, self._note(problem, n0, verified, gps))

    def _sequential(self, problem: _Problem, n_budget: int):
        """Expected-improvement runs until one is within tolerance or one run of the budget is left."""
        ev, lo, hi, seed = problem.evaluate, problem.lo, problem.hi, self.seed
        tgts, tvals, scales = problem.targets, problem.tvals, problem.scales
        k = len(problem.factors)
        rng = np.random.default_rng(seed)
        while True:
            x, y, gps = self._fit(problem)
            if len(x) < 2:
                raise InputError("fewer than two simulator runs succeeded; see the run table for the errors")
            mism = np.max(np.abs(y - tvals) / scales, axis=1)
            # one run of the budget stays for the verification run
            if mism.min() <= 1.0 or ev.runs >= n_budget - 1:
                return x, y, mism, gps
            i_best = int(np.argmin(mism))
            local = x[i_best] + rng.normal(0.0, 0.08, (512, k)) * (hi - lo)
            cand = np.vstack([sobol_points(lo, hi, 2048, seed + 10 + ev.runs), np.clip(local, lo, hi)])
            preds = [g.predict(cand) for g in gps]
            if len(tgts) == 1:
                mu, sd = preds[0]
                ei = expected_improvement(mu / scales[0], sd / scales[0], tvals[0] / scales[0], mism.min())
            else:
                mus = np.column_stack([p[0] for p in preds])
                sds = np.column_stack([p[1] for p in preds])
                ei = mismatch_samples_ei(mus, sds, tvals, scales, mism.min(), seed=seed + ev.runs)
            # never re-run a point already simulated (same input = same key = no new information)
            dist = np.min(np.linalg.norm((cand[:, None, :] - x[None]) / (hi - lo), axis=2), axis=1)
            ei[dist < 1e-3] = -1.0
            ev([problem.point(cand[int(np.argmax(ei))])], "sequential")

    def _verify(self, problem: _Problem, gps, best):
        """One run at the GP inversion; it replaces ``best`` (x, outputs, mismatch) when within
        tolerance, or when it misses by less than ``best``."""
        tgts = problem.targets
        inv = _gp_inversion(gps, problem.tvals, problem.scales, best[0], problem.lo, problem.hi, self.seed)
        res = problem.evaluate([problem.point(inv)], "verify")[0]
        m = mismatch(res, tgts) if res is not None else math.nan
        if math.isfinite(m):
            simulated = {t.name: float(res[t.name]) for t in tgts}
            if m <= 1.0:
                return (inv, simulated, m), "result: the GP inversion, verified by one run"
            if m < best[2]:  # missed, but still the closest run of all
                return (inv, simulated, m), "the GP inversion missed but came closest; result: that run"
        return best, "the GP inversion's verification run missed; result: the closest run"

    def _explore(self, problem: _Problem, n_budget: int, x, y, gps):
        """Refine the consistent set with what is left of ``explore_runs`` (and of the budget)."""
        ev = problem.evaluate
        n_explore = max(0, min(int(self.explore_runs), n_budget - ev.runs))
        explored = 0
        while explored < n_explore:
            batch = _straddle_points(gps, problem.tvals, problem.scales, x, problem.lo, problem.hi,
                                     min(2, n_explore - explored), self.seed + 20 + ev.runs)
            ev([problem.point(p) for p in batch], "explore")
            explored += len(batch)
            x, y, gps = self._fit(problem)
        return x, y, gps, explored

    def _note(self, problem: _Problem, n0: int, verified: str, gps) -> str:
        scatter = dict(self.seed_scatter or {})
        n_sequential = sum(r["phase"] == "sequential" for r in problem.evaluate.rows)
        return (
            f"{n0} Latin-hypercube runs + {n_sequential} expected-improvement runs; "
            + verified
            + "; GP seed scatter "
            + ", ".join(f"{g.noise_std:.2g} for {t.name}" for g, t in zip(gps, problem.targets, strict=True))
            + (
                " (known scatter " + ", ".join(f"{v:.2g} for {k}" for k, v in scatter.items())
                + "; the fit is kept >= 0.71 x it)"
                if scatter
                else ""
            )
        )
