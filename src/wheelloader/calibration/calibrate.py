"""Calibration drivers: find material parameters whose simulated response hits measured targets.

Three methods, all driving the same *simulator* (a picklable callable ``params -> dict``,
e.g. :class:`~wheelloader.calibration.virtual_tests.ReposeSimulator`) through the
resumable sweep runner, so an interrupted calibration resumes from its store:

``grid``  (the paper, PAPER.md section 5 step 3): a full factorial of ``levels`` levels
          per factor inside the bounds (4 x 4 x 4 = 64 DEM runs for restitution, static
          and rolling friction); the run closest to the target wins.
``bp``    (the paper's BP network): the same grid, a BP network (MLP) fitted to it,
          its k-fold cross-validated error reported, the network inverted (bounded
          optimisation started at the best grid run) to a parameter set that hits the
          target, and that set verified by one more DEM run.
``bayes`` (beyond the paper): a Gaussian process fitted to a small Latin-hypercube start
          (default 8 runs) and refined one DEM run at a time at the maximum of the
          expected improvement of the mismatch ``|angle - target|``, stopping when a
          simulated run lies within the tolerance of every target or the budget is spent;
          then one verification run at the GP's inversion (the point whose predicted
          response best hits the target), which becomes the result when it is within
          tolerance (the GP mean averages the seed scatter of the runs around it).

Identifiability: one repose angle cannot pin three parameters - a whole surface of
(restitution, static friction, rolling friction) gives the same angle. Every method
therefore reports the *consistent set*: the sampled parameter combinations in the box
whose predicted response is within tolerance of every target (for the surrogates, the
tolerance is widened by the surrogate's own uncertainty: the cross-validated RMSE of the
BP network, two standard deviations of the GP). More targets (a bulk density, a second
angle from another test) narrow it: pass them as further entries of ``targets``; the
mismatch is then the largest of the per-target mismatches in units of their tolerances.
"""

from __future__ import annotations

import math
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .designs import CALIBRATION_FACTORS, check_bounds, latin_hypercube
from .surrogates import BPNetwork, GPSurrogate, expected_improvement, mismatch_samples_ei, sobol_points
from .sweeps import Job, ResultStore, run_sweep

__all__ = ["Target", "make_targets", "CalibrationResult", "calibrate", "DEFAULT_BOUNDS", "METHODS"]

METHODS = ("grid", "bp", "bayes")

#: default search box of the three calibration factors (typical ranges for ores and rock)
DEFAULT_BOUNDS: dict[str, tuple[float, float]] = {
    "restitution": (0.2, 0.8),
    "static_friction": (0.2, 1.0),
    "rolling_friction": (0.02, 0.4),
}


@dataclass(frozen=True)
class Target:
    """A measured quantity: simulator output ``name``, measured ``value``, ``tolerance`` (same unit)."""

    name: str
    value: float
    tolerance: float


_TARGET_RULES: dict[str, tuple[float, float, str]] = {
    # name: (exclusive lower, exclusive upper, unit)
    "repose_angle_deg": (0.0, 90.0, "deg"),
    "bulk_density_kg_m3": (0.0, 25000.0, "kg/m^3"),
}


def make_targets(
    targets: Mapping[str, float] | Sequence[Target], tolerances: Mapping[str, float] | None = None
) -> list[Target]:
    """Validated targets. Default tolerances: 0.5 deg for angles, 1 % of the value otherwise.

    A repose angle must lie strictly between 0 and 90 deg; a bulk density between 0 and
    25000 kg/m^3 (InputError otherwise).
    """
    tolerances = dict(tolerances or {})
    items = (
        [(t.name, t.value, t.tolerance) for t in targets]
        if not isinstance(targets, Mapping)
        else [(k, v, tolerances.get(k)) for k, v in targets.items()]
    )
    if not items:
        raise InputError(field="targets", value=[], allowed="at least one measured target")
    out = []
    for name, value, tol in items:
        v = float(value)
        rule = _TARGET_RULES.get(name)
        if rule is None and name.endswith("_angle_deg"):  # any other measured angle, e.g. pedestal_angle_deg
            rule = _TARGET_RULES["repose_angle_deg"]
        lo, hi, unit = rule or (-math.inf, math.inf, "")
        if not (math.isfinite(v) and lo < v < hi):
            raise InputError(
                field=name, value=value, allowed=f"must lie strictly between {lo:g} and {hi:g} {unit}"
            )
        if tol is None:
            tol = 0.5 if name.endswith("_deg") else 0.01 * abs(v)
        tol = float(tol)
        if not (tol > 0 and math.isfinite(tol)):
            raise InputError(field=f"tolerance of {name}", value=tol, allowed="must be > 0")
        out.append(Target(name, v, tol))
    return out


@dataclass
class CalibrationResult:
    """Outcome of a calibration.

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

    def as_dict(self) -> dict:
        return {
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
                row["mismatch"] = _mismatch(res, self.targets)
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


def _mismatch(res: Mapping[str, Any], targets: Sequence[Target]) -> float:
    """Largest per-target |simulated - target| in units of the target's tolerance."""
    vals = []
    for t in targets:
        v = res.get(t.name)
        if v is None or not math.isfinite(float(v)):
            return math.nan
        vals.append(abs(float(v) - t.value) / t.tolerance)
    return max(vals)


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


def calibrate(
    simulator: Callable[[dict], Mapping[str, Any]],
    targets: Mapping[str, float] | Sequence[Target],
    *,
    method: str = "bayes",
    bounds: Mapping[str, tuple[float, float]] | None = None,
    budget: int | None = None,
    levels: int = 4,
    n_initial: int = 8,
    tolerances: Mapping[str, float] | None = None,
    fixed_params: Mapping[str, Any] | None = None,
    seed: int = 0,
    store: ResultStore | str | Path | None = None,
    workers: int | None = 1,
    scheduler: Any = None,
    progress: bool = True,
    n_consistent_samples: int = 4096,
    seed_scatter: Mapping[str, float] | None = None,
    explore_runs: int = 0,
) -> CalibrationResult:
    """Calibrate the factors in ``bounds`` so the simulator's outputs match ``targets``.

    ``simulator(params) -> {output name: value}`` is called with ``fixed_params`` plus
    one value per factor plus ``seed``; ``targets`` maps output names (e.g.
    ``"repose_angle_deg"`` [deg], ``"bulk_density_kg_m3"``) to measured values;
    ``method`` one of grid | bp | bayes (module docstring); ``budget`` the most
    simulator runs (grid/bp: sets the levels per factor as floor(budget^(1/k)),
    bayes: default 16); ``store`` a sweep store directory (default: a temporary one) so
    a re-run reuses finished runs. ``seed_scatter`` (optional, per target name, the target's
    unit) is the known seed-to-seed standard deviation of one simulator run: bayes keeps its
    GP noise at or above it (see :class:`GPSurrogate`), and ``result.note`` reports it.

    Bayes ends with a *verification run*: the parameter set minimising the GP's expected
    squared mismatch ``sum(((mu - target)^2 + sd^2) / tol^2)`` near the best run (the GP mean
    averages the scatter of the runs around it, where the closest single run has won partly
    on its own scatter) is simulated once; it becomes the result when that run is within
    tolerance, otherwise the closest run stays the result. One run of ``budget`` is kept
    for it. ``explore_runs`` (bayes, default 0) more runs, within ``budget``, then refine the
    *consistent set*: two at a time at the points where the GP is least sure whether the
    response is inside the tolerance band (the straddle rule of Bryan et al., NIPS 2005:
    maximum of 1.96 sd - | |mu - target| - tol |). With ten runs in three factors the GP's
    level set can miss a curved part of the surface (docs/validation-calibration.md 5.2).
    """
    if method not in METHODS:
        raise InputError(field="method", value=method, allowed=f"one of {', '.join(METHODS)}")
    tgts = make_targets(targets, tolerances)
    bounds = dict(bounds or DEFAULT_BOUNDS)
    factors = list(bounds)
    lo, hi = check_bounds(bounds)
    scatter = dict(seed_scatter or {})
    for name, v in scatter.items():
        if name not in [t.name for t in tgts]:
            names = [t.name for t in tgts]
            raise InputError(field="seed_scatter", value=name, allowed=f"a target name: {names}")
        if not (math.isfinite(float(v)) and float(v) >= 0):
            raise InputError(field=f"seed_scatter of {name}", value=v, allowed="a standard deviation >= 0")
    if not (isinstance(explore_runs, int | np.integer) and explore_runs >= 0):
        raise InputError(field="explore_runs", value=explore_runs, allowed="a whole number of runs >= 0")
    if budget is not None and int(budget) < 2:
        raise InputError(field="budget", value=budget, allowed="at least 2 simulator runs")
    if store is None:
        store = ResultStore(tempfile.mkdtemp(prefix="wheelloader-calibration-"))
    elif not isinstance(store, ResultStore):
        store = ResultStore(store)
    start = time.perf_counter()
    ev = _Evaluator(simulator, store, factors, tgts, fixed_params, seed, workers, scheduler, progress)
    scales = np.array([t.tolerance for t in tgts])
    tvals = np.array([t.value for t in tgts])
    samples = sobol_points(lo, hi, n_consistent_samples, seed + 1)
    surrogate_error = None
    k = len(factors)

    if method in ("grid", "bp"):
        n_levels = int(levels)
        if budget is not None:
            n_levels = max(2, int(math.floor(int(budget) ** (1.0 / k) + 1e-9)))
            if method == "bp" and n_levels**k + 1 > int(budget):
                n_levels = max(2, int(math.floor((int(budget) - 1) ** (1.0 / k) + 1e-9)))
        if n_levels < 2:
            raise InputError(field="levels", value=levels, allowed="at least 2 levels per factor")
        axes, points = _grid_points(factors, lo, hi, n_levels)
        ev(points, "grid")
        x, y = ev.training()
        if len(x) == 0:
            raise InputError("every simulator run of the grid failed; see the run table for the errors")
        mism = np.max(np.abs(y - tvals) / scales, axis=1)
        i_best = int(np.argmin(mism))
        best_x = x[i_best]
        simulated = dict(zip([t.name for t in tgts], map(float, y[i_best]), strict=True))
        best_mismatch = float(mism[i_best])
        if method == "grid":
            full = len(x) == n_levels**k
            if full:
                from scipy.interpolate import RegularGridInterpolator

                grids = [
                    RegularGridInterpolator(axes, y[:, j].reshape([n_levels] * k)) for j in range(len(tgts))
                ]

                def predictor(pts: np.ndarray) -> np.ndarray:
                    pred = np.column_stack([g(pts) for g in grids])
                    return np.all(np.abs(pred - tvals) <= scales, axis=1), pred

                mask = predictor(samples)[0]
            else:  # some runs failed: the consistent set is the successful runs within tolerance
                predictor = None
                mask = np.zeros(len(samples), bool)
            inside, ranges, frac = _consistent(samples, mask, factors, lo, hi)
            note_extra = (
                f"grid of {n_levels}^{k} = {n_levels**k} runs, linear interpolation between grid runs"
            )
        else:
            nets = [BPNetwork(seed=seed).fit(x, y[:, j], lo, hi) for j in range(len(tgts))]
            surrogate_error = {
                t.name: nets[j].cross_validate(x, y[:, j], seed=seed) for j, t in enumerate(tgts)
            }
            rmse = np.array([surrogate_error[t.name]["rmse"] for t in tgts])

            def bp_pred(pts: np.ndarray) -> np.ndarray:
                return np.column_stack([n.predict(pts) for n in nets])

            def predictor(pts: np.ndarray):
                pred = bp_pred(pts)
                return np.all(np.abs(pred - tvals) <= scales + rmse, axis=1), pred

            mask = predictor(samples)[0]
            inside, ranges, frac = _consistent(samples, mask, factors, lo, hi)
            # inversion: nearest point to the best grid run (unit-cube distance) that the network maps
            # onto the target; the tiny distance term picks one point of the consistent surface
            span = hi - lo

            def objective(p: np.ndarray) -> float:
                miss = (bp_pred(p[None, :])[0] - tvals) / scales
                return float(np.sum(miss**2) + 1e-3 * np.sum(((p - best_x) / span) ** 2))

            inv = _bounded_minimum(objective, [best_x, *sobol_points(lo, hi, 4, seed + 2)], lo, hi)
            res = ev([dict(zip(factors, map(float, inv), strict=True))], "verify")[0]
            if res is not None and _mismatch(res, tgts) <= best_mismatch:
                best_x = inv
                simulated = {t.name: float(res[t.name]) for t in tgts}
                best_mismatch = _mismatch(res, tgts)
            elif res is not None:  # the grid run was closer than the verified inversion: keep it, say so
                pass
            note_extra = (
                f"grid of {n_levels}^{k} runs + BP inversion verified by one DEM run; BP cross-validated "
                + ", ".join(f"RMSE {surrogate_error[t.name]['rmse']:.3g} for {t.name}" for t in tgts)
            )
    else:  # bayes
        n_budget = 16 if budget is None else int(budget)
        n0 = min(int(n_initial), n_budget)
        if n0 < 2:
            raise InputError(field="n_initial", value=n_initial, allowed="at least 2 initial runs")
        ev(latin_hypercube(bounds, n0, seed=seed), "initial")
        rng = np.random.default_rng(seed)
        gps: list[GPSurrogate] = []
        while True:
            x, y = ev.training()
            if len(x) < 2:
                raise InputError("fewer than two simulator runs succeeded; see the run table for the errors")
            mism = np.max(np.abs(y - tvals) / scales, axis=1)
            gps = _fit_gps(lo, hi, seed, x, y, tgts, scatter)
            # one run of the budget stays for the verification run
            if mism.min() <= 1.0 or ev.runs >= n_budget - 1:
                break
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
            nxt = cand[int(np.argmax(ei))]
            ev([dict(zip(factors, map(float, nxt), strict=True))], "sequential")
        i_best = int(np.argmin(mism))
        best_x = x[i_best]
        simulated = dict(zip([t.name for t in tgts], map(float, y[i_best]), strict=True))
        best_mismatch = float(mism[i_best])
        verified = "no verification run (budget spent)"
        if ev.runs < n_budget:
            inv = _gp_inversion(gps, tvals, scales, best_x, lo, hi, seed)
            res = ev([dict(zip(factors, map(float, inv), strict=True))], "verify")[0]
            if res is not None and _mismatch(res, tgts) <= 1.0:
                best_x = inv
                simulated = {t.name: float(res[t.name]) for t in tgts}
                best_mismatch = _mismatch(res, tgts)
                verified = "result: the GP inversion, verified by one run"
            else:
                verified = "the GP inversion's verification run missed; result: the closest run"
            x, y = ev.training()
            gps = _fit_gps(lo, hi, seed, x, y, tgts, scatter)
        # refine the consistent set with what is left of explore_runs (and of the budget)
        n_explore = max(0, min(int(explore_runs), n_budget - ev.runs))
        explored = 0
        while explored < n_explore:
            batch = _straddle_points(gps, tvals, scales, x, lo, hi, min(2, n_explore - explored),
                                     seed + 20 + ev.runs)
            ev([dict(zip(factors, map(float, p), strict=True)) for p in batch], "explore")
            explored += len(batch)
            x, y = ev.training()
            gps = _fit_gps(lo, hi, seed, x, y, tgts, scatter)
        if explored:
            verified += f"; {explored} runs refining the consistent set"

        def predictor(pts: np.ndarray):
            out = [g.predict(pts) for g in gps]
            mu = np.column_stack([o[0] for o in out])
            sd = np.column_stack([o[1] for o in out])
            return np.all(np.abs(mu - tvals) <= scales + 2.0 * sd, axis=1), mu

        mask = predictor(samples)[0]
        inside, ranges, frac = _consistent(samples, mask, factors, lo, hi)
        note_extra = (
            f"{n0} Latin-hypercube runs + {sum(r['phase'] == 'sequential' for r in ev.rows)} "
            "expected-improvement runs; "
            + verified
            + "; GP seed scatter "
            + ", ".join(f"{g.noise_std:.2g} for {t.name}" for g, t in zip(gps, tgts, strict=True))
            + (
                " (known scatter " + ", ".join(f"{v:.2g} for {k}" for k, v in scatter.items())
                + "; the fit is kept >= 0.71 x it)"
                if scatter
                else ""
            )
        )

    names = ", ".join(t.name for t in tgts)
    identif = (
        f"{names} alone cannot identify {k} parameters: {frac:.0%} of the search box is consistent with the "
        f"target(s) (ranges: " + "; ".join(f"{f} {a:.3g}-{b:.3g}" for f, (a, b) in ranges.items()) + "). "
        if len(tgts) < k
        else f"{frac:.0%} of the search box is consistent with the targets. "
    )
    converged = best_mismatch <= 1.0
    note = (
        identif
        + note_extra
        + ("" if converged else "; NOT converged: no run within tolerance (raise --budget)")
    )
    contains = (lambda pts: predictor(pts)[0]) if predictor is not None else None
    return CalibrationResult(
        method=method,
        factors=factors,
        bounds={f: (float(a), float(b)) for f, a, b in zip(factors, lo, hi, strict=True)},
        params=dict(zip(factors, map(float, best_x), strict=True)),
        simulated=simulated,
        targets=tgts,
        dem_runs=ev.runs,
        converged=converged,
        runs=ev.table(),
        consistent=inside,
        consistent_ranges=ranges,
        consistent_fraction=frac,
        surrogate_error=surrogate_error,
        wall_s=time.perf_counter() - start,
        note=note,
        _predictor=contains,
    )


__all__ += ["CALIBRATION_FACTORS"]
