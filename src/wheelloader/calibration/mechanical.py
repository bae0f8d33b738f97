"""Mechanical calibration: the particle-bucket interaction from a machine's shoveling curves.

The second half of the paper's calibration (PAPER section 5, steps 4-5): with the particle
-particle coefficients fixed by the static calibration (repose angle and bulk density met),
the coefficients of the particles against the bucket's steel - restitution, static friction
and rolling friction, the ``bucket`` section of the material file - are fitted so that the
DEM's lift- and tilt-cylinder forces on a shoveling pass match those measured on the
machine, each DEM run driven by the measured vehicle travel and cylinder strokes.

Targets (:func:`curve_targets`): the features of the measured mean curves that
:func:`~wheelloader.calibration.curves.curve_features` extracts - the peak and the time-mean
of each cylinder's force [N]. Peaks and means are robust to the small time shifts between
repeats and between measurement and simulation, which a curve sampled point by point is not,
and the peak is what the paper matches ("the peak cylinder force coincides with the peak
shovel force"). Tolerance of each: ``max(2 s / sqrt(n), 2 % of the value)`` with ``s`` the
feature's standard deviation across the ``n`` repeats (the 95 % interval of their mean, not
narrower than the DEM's own run-to-run scatter of ~1-2 %). Without curves, the peak shovel
force [N] (the paper's one measured figure for a complete machine, 160 kN on the 5 t loader)
is the single target (tolerance 3 %).

Methods (:data:`METHODS`): ``factorial`` the paper's 3^3 full factorial (27 runs, the run
closest to the targets wins); ``bp`` the same 27 runs, a BP network from the three factors
to the features, inverted for the best match and verified by one more run; ``bayes`` the
Gaussian-process search of :class:`~wheelloader.calibration.BayesCalibrator` (default 12
runs). All runs go through the resumable sweep store (local workers or Dask), one settled
pile serves every run (the pile does not depend on the bucket interaction), and every run
keeps its force curves, so the match plot needs no rerun.

Particle-particle factors (``restitution``, ``static_friction``, ``rolling_friction``) may be
added to the calibrated set. They are searched inside the ranges the static calibration found
consistent with the repose angle, and held to that set jointly: the static targets join the
measured ones, evaluated at no DEM cost by a Gaussian process fitted to the static
calibration's own runs (:class:`StaticConstraint`, from the material's ``calibrated`` record).
Each such run builds its own pile.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..results import to_jsonable
from .material import BUCKET_FIELDS, BulkMaterial, save_bulk_material

__all__ = [
    "MECHANICAL_BOUNDS", "METHODS", "CURVE_TARGETS", "FORCE_TARGET", "shovel_simulation", "ShovelRunner",
    "StaticConstraint", "ConstrainedSimulator", "curve_targets", "mechanical_bounds", "calibrate_mechanical",
]  # fmt: skip

#: default search box of the particle-bucket factors (steel against ore and rock)
MECHANICAL_BOUNDS: dict[str, tuple[float, float]] = {
    "bucket_restitution": (0.2, 0.8),
    "bucket_static_friction": (0.2, 1.0),
    "bucket_rolling_friction": (0.01, 0.3),
}
#: method name -> calibrator name (:mod:`wheelloader.calibration.calibrate`)
METHODS: dict[str, str] = {"factorial": "grid", "bp": "bp", "bayes": "bayes"}
#: the features of the measured curves used as targets
CURVE_TARGETS = ("lift_peak_N", "tilt_peak_N", "lift_mean_N", "tilt_mean_N")
#: the target without curves: the peak shovel force [N]
FORCE_TARGET = "peak_shovel_force_N"
_PARTICLE_FACTORS = ("restitution", "static_friction", "rolling_friction")
#: relative tolerance floor of a curve feature, and of the shovel-force target
FEATURE_TOLERANCE_FLOOR = 0.02
FORCE_TOLERANCE = 0.03
#: sample interval of the force curves kept with every run [s]
CURVE_INTERVAL = 0.02


def shovel_simulation(params: dict) -> dict:
    """Sweep/calibration simulator: one shoveling pass from a complete job input (SI units).

    ``params``: ``material`` (a :class:`BulkMaterial` as a mapping), the factor overrides by
    name (:data:`~wheelloader.calibration.material.BUCKET_FIELDS` and the particle-particle
    ``restitution``, ``static_friction``, ``rolling_friction``), ``machine`` (class name),
    ``pile`` (a :class:`~wheelloader.shovel.PileSpec` as a mapping), ``pile_cache`` (folder or
    None), ``trajectory`` (``time``, ``travel``, ``lift_stroke``, ``tilt_stroke`` lists [s, m]
    or None for the standard pass), ``window`` [s] of the force average, ``threads``.
    Returns the peak shovel force, peak lift and tilt forces [N], the insertion depth at the
    peak [m], payload [kg], fill factor, the pile's bulk density [kg/m^3] and face angle [deg],
    the curve features of :func:`~wheelloader.calibration.curves.curve_features`, the run's
    wall time [s], and the force curves every :data:`CURVE_INTERVAL` s as arrays
    (``curve_time_s``, ``curve_lift_force_N``, ``curve_tilt_force_N``, ``curve_shovel_force_N``)
    with the path they ran on (``curve_travel_m``, ``curve_lift_stroke_m``, ``curve_tilt_stroke_m``).
    """
    from ..bucket import load_class
    from ..config import validate_mapping
    from ..shovel import PileSpec, Trajectory, build_pile, simulate
    from .curves import curve_features

    factors = {k: float(params[k]) for k in (*BUCKET_FIELDS, *_PARTICLE_FACTORS) if k in params}
    material = validate_mapping(BulkMaterial, params["material"], "job input").with_factors(factors)
    machine = load_class(str(params["machine"]))
    spec = validate_mapping(PileSpec, params["pile"], "job input (pile)")
    threads = params.get("threads")
    pile = build_pile(spec, material, cache_dir=params.get("pile_cache"), threads=threads, progress=False)
    traj = params.get("trajectory")
    trajectory = (
        Trajectory(
            np.asarray(traj["time"], float),
            np.asarray(traj["travel"], float),
            np.asarray(traj["lift_stroke"], float),
            np.asarray(traj["tilt_stroke"], float),
            source=str(traj.get("source", "measured")),
        )
        if traj
        else None
    )
    window = float(params.get("window", 0.1))
    res = simulate(machine, pile, trajectory, threads=threads, progress=False, window=window)
    s, ser = res.summary, res.series
    t = np.asarray(ser["time_s"])
    # the pass's cylinder forces are already averaged over ``window`` (assemble); averaging them
    # again here, as the measured curves are, keeps the twin experiment consistent but lowers
    # a sharp simulated peak against a measured one averaged once (an open point)
    feats = curve_features(t, ser["lift_force_N"], ser["tilt_force_N"], window=window)
    grid = np.arange(0.0, float(t[-1]) + 1e-12, CURVE_INTERVAL)
    return {
        FORCE_TARGET: s.peak_shovel_force_N,
        "peak_lift_force_N": s.peak_lift_force_N,
        "peak_tilt_force_N": s.peak_tilt_force_N,
        "peak_insertion_depth_m": s.peak_insertion_depth_m,
        "peak_vertical_force_N": s.peak_vertical_force_N,
        "payload_kg": s.payload_kg,
        "pile_bulk_density_kg_m3": pile.bulk_density,
        "pile_face_angle_deg": pile.face_angle_deg,
        "pile_height_m": pile.height,
        "pile_build_s": 0.0 if pile.from_cache else pile.wall_time,
        "fill_factor": s.fill_factor,
        "runtime_s": s.wall_time_s,
        "particles": s.particles,
        **{k: float(v) for k, v in feats.items()},
        "curve_time_s": grid,
        "curve_lift_force_N": np.interp(grid, t, ser["lift_force_N"]),
        "curve_tilt_force_N": np.interp(grid, t, ser["tilt_force_N"]),
        "curve_shovel_force_N": np.interp(grid, t, ser["shovel_force_N"]),
        "curve_travel_m": np.interp(grid, t, ser["travel_m"]),
        "curve_lift_stroke_m": np.interp(grid, t, ser["lift_stroke_m"]),
        "curve_tilt_stroke_m": np.interp(grid, t, ser["tilt_stroke_m"]),
    }


def curve_targets(curves: Any, window: float = 0.1) -> tuple[dict[str, float], dict[str, float]]:
    """Targets and tolerances (both [N]) from measured curves (a
    :class:`~wheelloader.calibration.curves.MeasuredCurves`): the features of
    :data:`CURVE_TARGETS` of the mean curve, tolerance ``max(2 s / sqrt(n), 2 % of the
    value)`` with ``s`` the feature's spread across the ``n`` repeats."""
    feats = curves.features(window)
    spread = curves.feature_spread(window)
    n = max(int(curves.repeats), 1)
    values = {k: float(feats[k]) for k in CURVE_TARGETS}
    tol = {
        k: max(2.0 * float(spread.get(k, 0.0)) / math.sqrt(n), FEATURE_TOLERANCE_FLOOR * abs(v), 1.0)
        for k, v in values.items()
    }
    return values, tol


class StaticConstraint:
    """The static calibration's targets (the repose angle [deg], ...) at any particle-particle point.

    A Gaussian process (:class:`~wheelloader.calibration.surrogates.GPSurrogate`, the Bayesian
    calibrator's surrogate) fitted to the static calibration's own DEM runs, recorded in the
    material's ``calibrated`` record (``runs``, ``bounds``, ``targets``, ``tolerances``). It
    costs no DEM run: a mechanical calibration that also moves particle-particle factors adds
    these targets, so its result and its consistent set stay inside the set consistent with the
    static measurement jointly, not only inside each factor's marginal range.
    """

    def __init__(self, material: BulkMaterial, seed: int = 0) -> None:
        from .surrogates import GPSurrogate

        rec = material.calibrated
        if rec is None or len(rec.runs) < 3 or not rec.bounds or not rec.tolerances:
            raise InputError(
                field="calibrated.runs",
                value=0 if rec is None else len(rec.runs),
                allowed="the static calibration's DEM runs (at least 3) with its bounds and tolerances: "
                "calibrate the material with `wheelloader calibrate bulk` (this version records them)",
            )
        self.factors = list(rec.bounds)
        self.targets = {k: float(v) for k, v in rec.targets.items() if k in rec.tolerances}
        self.tolerances = {k: float(rec.tolerances[k]) for k in self.targets}
        current = material.factor_values()
        self.base = {f: float(current[f]) for f in self.factors}
        lo = np.array([rec.bounds[f][0] for f in self.factors], dtype=float)
        hi = np.array([rec.bounds[f][1] for f in self.factors], dtype=float)
        x = np.array([[run[f] for f in self.factors] for run in rec.runs], dtype=float)
        self.models = {}
        for name in self.targets:
            y = np.array([run[name] for run in rec.runs], dtype=float)
            self.models[name] = GPSurrogate(lo, hi, seed=seed).fit(x, y)

    def predict(self, params: Mapping[str, float]) -> dict[str, float]:
        """Each static target's surrogate value at ``params`` (factors not given: the material's)."""
        point = np.array([[float(params.get(f, self.base[f])) for f in self.factors]])
        return {name: float(gp.predict(point)[0][0]) for name, gp in self.models.items()}


class ConstrainedSimulator:
    """A sweep simulator whose outputs also carry the :class:`StaticConstraint`'s predictions
    (picklable: it runs in sweep workers)."""

    def __init__(self, simulator: Callable[[dict], Mapping[str, Any]], constraint: StaticConstraint) -> None:
        self.simulator = simulator
        self.constraint = constraint

    def __call__(self, params: dict) -> dict:
        out = dict(self.simulator(params))
        out.update(self.constraint.predict(params))
        return out


def mechanical_bounds(
    material: BulkMaterial,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    particle_factors: Sequence[str] = (),
) -> dict[str, tuple[float, float]]:
    """The search box: the bucket factors (default :data:`MECHANICAL_BOUNDS`) and any
    ``particle_factors`` inside the static calibration's consistent ranges (InputError if
    the material carries no such record)."""
    box = dict(bounds or MECHANICAL_BOUNDS)
    for name in box:
        if name not in BUCKET_FIELDS and name not in _PARTICLE_FACTORS:
            raise InputError(
                field="bounds",
                value=name,
                allowed=f"one of {', '.join((*BUCKET_FIELDS, *_PARTICLE_FACTORS))}",
            )
    for name in particle_factors:
        if name not in _PARTICLE_FACTORS:
            raise InputError(
                field="--particle-factor", value=name, allowed=f"one of {', '.join(_PARTICLE_FACTORS)}"
            )
        rec = material.calibrated
        ranges = rec.consistent_ranges if rec is not None else {}
        if name not in ranges:
            raise InputError(
                field="--particle-factor",
                value=name,
                allowed="a factor of the static calibration's consistent set: calibrate the material "
                "with `wheelloader calibrate bulk` first (its file records the consistent ranges)",
            )
        lo, hi = (float(v) for v in ranges[name])
        if not hi > lo:
            cur = float(material.factor_values()[name])
            lo, hi = cur * 0.95, cur * 1.05
        box[name] = (lo, hi)
    return box


def _trajectory_params(curves: Any) -> dict[str, Any] | None:
    if curves is None:
        return None
    tr = curves.trajectory()
    return {
        "time": np.asarray(tr.time).tolist(),
        "travel": np.asarray(tr.travel).tolist(),
        "lift_stroke": np.asarray(tr.lift_stroke).tolist(),
        "tilt_stroke": np.asarray(tr.tilt_stroke).tolist(),
        "source": "measured",
    }


class ShovelRunner:
    """:func:`shovel_simulation` with the run settings that do not change its result - the pile
    cache folder and the DEM threads - kept out of the job input, so that the sweep store's key
    (a hash of the input) does not change with them (picklable: it runs in sweep workers)."""

    def __init__(self, pile_cache: str | Path | None = None, threads: int | None = None) -> None:
        self.pile_cache = None if pile_cache is None else str(pile_cache)
        self.threads = None if threads is None else int(threads)

    def __call__(self, params: dict) -> dict:
        return shovel_simulation({**params, "pile_cache": self.pile_cache, "threads": self.threads})


def calibrate_mechanical(
    material: BulkMaterial,
    machine_name: str,
    *,
    curves: Any = None,
    shovel_force: float | None = None,
    method: str = "bayes",
    budget: int | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    particle_factors: Sequence[str] = (),
    scale: float = 5.0,
    out_dir: str | Path = "out/mechanical",
    pile_cache: str | Path | None = None,
    seed: int = 0,
    workers: int | None = 1,
    scheduler: Any = None,
    threads: int | None = None,
    progress: bool = True,
    window: float = 0.1,
    truth: Mapping[str, float] | None = None,
    simulator: Callable[[dict], Mapping[str, Any]] | None = None,
) -> dict[str, Any]:
    """Fit the particle-bucket interaction of ``material`` on class ``machine_name``.

    ``curves`` measured shoveling curves (:class:`~wheelloader.calibration.curves.MeasuredCurves`;
    the DEM runs follow their travel and strokes) or ``shovel_force`` [N] the measured peak
    shovel force (the DEM runs take the standard pass); ``method`` one of :data:`METHODS`;
    ``budget`` DEM runs (bayes only: default 12; the factorial and bp take the 3^k runs);
    ``particle_factors`` particle-particle factors fitted too, inside the static calibration's
    consistent set (:class:`StaticConstraint`: its targets join the measured ones);
    ``scale`` the pile's coarse-graining factor; ``truth`` known factor values (a twin
    experiment: marked on the plots); ``simulator`` replaces :func:`shovel_simulation` (same
    inputs and outputs; no pile is built). Writes under ``out_dir`` the calibrated material
    YAML (with its ``bucket`` section and ``bucket_calibrated`` record), ``runs.csv``/
    ``.parquet``, ``match.png`` (curves against curves), ``consistent_set.png``/``.csv`` and
    ``summary.json``; returns the summary (SI units).
    """
    from ..bucket import load_class
    from ..shovel import build_pile, default_pile_spec
    from .calibrate import calibrate
    from .sweeps import ResultStore

    _check_request(method, curves, shovel_force, budget, workers, scheduler)
    machine = load_class(machine_name)
    box = mechanical_bounds(material, bounds, particle_factors)
    targets, tolerances = _measured_targets(curves, shovel_force, window)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cache = Path(pile_cache) if pile_cache is not None else out / "pile-cache"
    spec = default_pile_spec(machine, material, scale=scale)
    t0 = time.perf_counter()
    pile = None
    if simulator is None and not particle_factors:
        # one pile for every run: build it here, not in racing workers
        pile = build_pile(spec, material, cache_dir=cache, threads=threads, progress=progress)
    sim = simulator or ShovelRunner(cache, threads)
    if particle_factors:
        constraint = StaticConstraint(material, seed=seed)
        targets.update(constraint.targets)
        tolerances.update(constraint.tolerances)
        sim = ConstrainedSimulator(sim, constraint)
    fixed = _job_input(material, machine.name, spec, curves, window)
    n_budget = (budget or 12) if method == "bayes" else None  # factorial/bp: the 3^k design
    store = ResultStore(out / "store")
    result = calibrate(
        sim,
        targets,
        method=METHODS[method],
        bounds=box,
        budget=n_budget,
        tolerances=tolerances,
        fixed_params=fixed,
        seed=seed,
        store=store,
        workers=workers,
        scheduler=scheduler,
        progress=progress,
        levels=3,
        n_initial=min(8, max(2, (n_budget or 12) - 4)),
    )
    files, match = _write_outputs(
        out, material, machine.name, method, result, store, curves, shovel_force, truth
    )
    summary = {
        "material": material.name,
        "machine": machine.name,
        "method": method,
        **_result_summary(result, truth),
        "match": match,
        "repeats": int(curves.repeats) if curves is not None else None,
        "scale": float(scale),
        "pile_particles": int(pile.particle_count) if pile is not None else None,
        "wall_s": time.perf_counter() - t0,
        "files": files,
    }
    (out / "summary.json").write_text(json.dumps(to_jsonable(summary), indent=2))
    files["summary"] = str(out / "summary.json")
    return summary


def _job_input(material: BulkMaterial, machine: str, spec: Any, curves: Any, window: float) -> dict:
    """What every run of the calibration shares (the sweep store's key covers it and the code)."""
    from ..shovel.pile import code_version

    return {
        "material": material.model_dump(mode="json", exclude={"bucket_calibrated", "description"}),
        "machine": machine,
        "pile": spec.model_dump(mode="json"),
        "trajectory": _trajectory_params(curves),
        "window": float(window),
        "code": code_version(),
    }


def _check_request(
    method: str, curves: Any, shovel_force: float | None, budget: int | None, workers: Any, scheduler: Any
) -> None:
    """InputError naming the option unless the request can start (cheap: before any pile)."""
    if method not in METHODS:
        raise InputError(field="--method", value=method, allowed=f"one of {', '.join(METHODS)}")
    if (curves is None) == (shovel_force is None):
        raise InputError(
            field="--measured/--shovel-force",
            value="both" if curves is not None else "neither",
            allowed="measured cylinder curves or a measured peak shovel force, exactly one",
        )
    if shovel_force is not None and not (math.isfinite(shovel_force) and 0 < shovel_force < 1e8):
        raise InputError(field="--shovel-force", value=shovel_force, allowed="a force in (0, 1e8) N")
    if budget is not None and method != "bayes":
        raise InputError(
            field="--budget",
            value=budget,
            allowed=f"only with --method bayes ({method} runs the 3^k factorial)",
        )
    if budget is not None and not 2 <= int(budget) <= 64:
        raise InputError(field="--budget", value=budget, allowed="2 to 64 DEM runs")
    if scheduler is None and workers is not None and int(workers) < 1:
        raise InputError(field="--workers", value=workers, allowed="1 or more local worker processes")


def _measured_targets(
    curves: Any, shovel_force: float | None, window: float
) -> tuple[dict[str, float], dict[str, float]]:
    """Targets and tolerances [N]: the curve features, or the peak shovel force at 3 %."""
    if curves is not None:
        return curve_targets(curves, window)
    return {FORCE_TARGET: float(shovel_force)}, {FORCE_TARGET: FORCE_TOLERANCE * float(shovel_force)}


def _write_outputs(
    out: Path,
    material: BulkMaterial,
    machine: str,
    method: str,
    result: Any,
    store: Any,
    curves: Any,
    shovel_force: float | None,
    truth: Mapping[str, float] | None,
) -> tuple[dict[str, str], dict[str, float]]:
    """The calibrated YAML, the run table, the match and consistent-set plots and the set as CSV
    under ``out``; returns the paths and the match errors of the calibrated run."""
    from .plots import consistent_set_plot, curve_match_plot
    from .workflow import calibration_record, write_runs

    best_key = _closest_run(result.runs, result.factors, result.params)
    arrays = store.load_arrays(best_key) if best_key else {}
    calibrated = material.with_factors(result.params).model_copy(
        update={"bucket_calibrated": calibration_record(result, method)}
    )
    files = {"material": str(save_bulk_material(calibrated, out / f"{material.name}-bucket-calibrated.yaml"))}
    files.update(write_runs(result, out))
    if arrays:
        title = f"{machine}, {material.name}: {method} calibration"
        plot = curve_match_plot(out / "match.png", arrays, curves, title=title, shovel_force=shovel_force)
        files["match_plot"] = str(plot)
    x = result.runs[result.factors].to_numpy(dtype=float)
    best = np.array([result.params[f] for f in result.factors])
    tv = np.array([truth[f] for f in result.factors]) if truth else None
    plot = consistent_set_plot(
        result.consistent, result.factors, out / "consistent_set.png", runs=x, best=best, truth=tv
    )
    files["consistent_set_plot"] = str(plot)
    header = ",".join(result.factors)
    np.savetxt(out / "consistent_set.csv", result.consistent, delimiter=",", header=header, comments="")
    files["consistent_set_csv"] = str(out / "consistent_set.csv")
    targets = {t.name: t.value for t in result.targets}
    return files, _match(curves, arrays, result.simulated, targets)


def _result_summary(result: Any, truth: Mapping[str, float] | None) -> dict[str, Any]:
    """The calibration's outcome for ``summary.json`` (SI units)."""
    return {
        "factors": result.factors,
        "bounds": result.bounds,
        "params": result.params,
        "targets": {t.name: t.value for t in result.targets},
        "tolerances": {t.name: t.tolerance for t in result.targets},
        "simulated": {k: float(v) for k, v in result.simulated.items() if _finite(v)},
        "converged": result.converged,
        "dem_runs": result.dem_runs,
        "consistent_ranges": result.consistent_ranges,
        "consistent_fraction": result.consistent_fraction,
        "contains_truth": result.contains(truth) if truth else None,
        "surrogate_error": result.surrogate_error,
        "note": result.note,
    }


def _finite(v: Any) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def _closest_run(runs: Any, factors: list[str], params: Mapping[str, float]) -> str | None:
    """Store key of the successful run nearest to ``params`` (the calibrated point)."""
    ok = runs[runs["status"] == "ok"]
    if ok.empty:
        return None
    x = ok[factors].to_numpy(dtype=float)
    p = np.array([params[f] for f in factors])
    return str(ok["key"].iloc[int(np.argmin(np.abs(x - p).sum(axis=1)))])


def _match(
    curves: Any,
    arrays: Mapping[str, np.ndarray],
    simulated: Mapping[str, float],
    targets: Mapping[str, float],
) -> dict[str, float]:
    """RMS [N] and relative peak errors of the calibrated run against the measurement."""
    from .curves import curve_rms

    out: dict[str, float] = {}
    for name, value in targets.items():
        if name in simulated and _finite(simulated[name]) and value != 0:
            out[f"{name}_error"] = float(simulated[name]) / value - 1.0
    if curves is not None and arrays:
        t = np.asarray(arrays["curve_time_s"])
        for cyl in ("lift", "tilt"):
            out[f"{cyl}_rms_N"] = float(
                curve_rms(
                    np.asarray(curves.time),
                    np.asarray(getattr(curves, f"{cyl}_force")),
                    t,
                    np.asarray(arrays[f"curve_{cyl}_force_N"]),
                )
            )
    return out
