"""Calibration drivers: find material parameters whose simulated response hits measured targets.

Three methods, as estimators in the manner of scikit-learn (:mod:`.calibrators`:
:class:`GridCalibrator`, :class:`BPCalibrator`, :class:`BayesCalibrator`: parameters in the
constructor, ``fit(targets)`` returning the calibrator, results in attributes ending in
``_``), all driving the same *simulator* (a picklable callable ``params -> dict``, e.g.
:func:`~wheelloader.calibration.repose.repose_simulation`) through the resumable sweep
runner, so an interrupted calibration resumes from its store; :func:`calibrate` picks one by
name:

``grid``  (the static calibration by a factorial design): a full factorial of ``levels`` levels
          per factor inside the bounds (4 x 4 x 4 = 64 DEM runs for restitution, static
          and rolling friction); the run closest to the target wins.
``bp``    (a back-propagation network as surrogate): the same grid, a BP network (MLP) fitted to it,
          its k-fold cross-validated error reported, the network inverted (bounded
          optimisation started at the best grid run) to a parameter set that hits the
          target, and that set verified by one more DEM run.
``bayes`` (Bayesian optimisation): a Gaussian process fitted to a small Latin-hypercube start
          (default 8 runs) and refined one DEM run at a time at the maximum of the
          expected improvement of the mismatch ``|angle - target|``, stopping when a
          simulated run lies within the tolerance of every target or the budget is spent;
          then one verification run at the GP's inversion (the point whose predicted
          response best hits the target), which becomes the result when it is within
          tolerance (the GP mean averages the seed scatter of the runs around it), or
          when it misses by less than every other run.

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

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from ..errors import InputError
from .calibrators import (
    DEFAULT_BOUNDS,
    BayesCalibrator,
    BPCalibrator,
    CalibrationResult,
    Calibrator,
    GridCalibrator,
)
from .designs import CALIBRATION_FACTORS
from .targets import Target, make_targets

__all__ = [
    "Target",
    "make_targets",
    "CalibrationResult",
    "calibrate",
    "calibrator",
    "Calibrator",
    "GridCalibrator",
    "BPCalibrator",
    "BayesCalibrator",
    "DEFAULT_BOUNDS",
    "METHODS",
    "CALIBRATION_FACTORS",
]

#: the calibrator of each method name
CALIBRATORS: dict[str, type[Calibrator]] = {
    "grid": GridCalibrator,
    "bp": BPCalibrator,
    "bayes": BayesCalibrator,
}
METHODS = tuple(CALIBRATORS)


def calibrator(method: str, simulator: Callable[[dict], Mapping[str, Any]], **params: Any) -> Calibrator:
    """The calibrator of ``method`` (grid | bp | bayes) built with ``params`` (its constructor's)."""
    if method not in CALIBRATORS:
        raise InputError(field="method", value=method, allowed=f"one of {', '.join(METHODS)}")
    return CALIBRATORS[method](simulator, **params)


#: the parameters of one method only; :func:`calibrate` takes them for any method, as it always did
_METHOD_PARAMS = {
    "levels": ("grid", "bp"),
    "n_initial": ("bayes",),
    "seed_scatter": ("bayes",),
    "explore_runs": ("bayes",),
}


def calibrate(
    simulator: Callable[[dict], Mapping[str, Any]],
    targets: Mapping[str, float] | Sequence[Target],
    *,
    method: str = "bayes",
    **params: Any,
) -> CalibrationResult:
    """Calibrate the factors in ``bounds`` so the simulator's outputs match ``targets``: the
    calibrator of ``method`` (grid | bp | bayes, module docstring) built with ``params`` and
    fitted once; returns its ``result_``.

    ``targets`` maps output names (e.g. ``"repose_angle_deg"`` [deg], ``"bulk_density_kg_m3"``
    [kg/m^3]) to measured values. ``params`` are the calibrators' constructor parameters:
    ``bounds``, ``budget`` (grid/bp: sets the levels per factor as floor(budget^(1/k)), bayes:
    default 16), ``tolerances``, ``fixed_params``, ``seed``, ``store``, ``workers``,
    ``scheduler``, ``progress``, ``n_consistent_samples`` (:class:`Calibrator`), ``levels``
    (:class:`GridCalibrator`, :class:`BPCalibrator`), ``n_initial``, ``seed_scatter`` and
    ``explore_runs`` (:class:`BayesCalibrator`); those of another method are ignored.
    """
    own = {k: v for k, v in params.items() if method in _METHOD_PARAMS.get(k, (method,))}
    return calibrator(method, simulator, **own).fit(targets).result_
