"""Demo stage of the calibration capability: a small Bayesian calibration of the bundled ore.

A twin experiment, so the answer is known: the repose angle of the bundled crushed ore
(``data/materials/ore.yaml``) is simulated once with known "true" coefficients, that angle
is handed to the Bayesian calibrator as the measurement, and the calibrator searches
(restitution, static friction, rolling friction) for it. Files under
``out_dir/calibration/``: the calibrated material YAML, ``runs.csv``/``runs.parquet``
(every DEM run), ``calibration_history.png`` and ``consistent_set.png``.

The full demo uses the low-noise slice test (``slice_pedestal_pour``: 1500 ore particles
poured onto a raised strip in a slice periodic along the ridge, 6 particle diameters long;
the fixed-base angle of the ridge, ~23 s per run on one core). Its seed-to-seed scatter is
0.61 deg (6 seeds at the truth, 53.27 deg mean); the lifted cylinder at the 400 particles
the demo could afford scatters by 3.3 deg (6 seeds), so a 0.5-1 deg calibration on it
measured the noise. Tolerance 1 deg (1.6 x the scatter), the scatter given to the GP as its
noise floor. ``quick=True`` is a smoke test (250 particles, lifted cylinder, 3 calibration
runs, 1 deg tolerance); it is not expected to converge.
"""

from __future__ import annotations

import importlib.resources
import time
from dataclasses import dataclass
from pathlib import Path

from ..results import Result
from .calibrate import calibrate
from .material import BulkMaterial, load_bulk_material
from .repose import repose_simulation
from .workflow import write_calibration_outputs

__all__ = ["demo_stage", "bundled_ore", "CalibrationDemoResult"]

TRUTH = {"restitution": 0.5, "static_friction": 0.6, "rolling_friction": 0.15}
#: particles poured in the full demo's slice test, and its seed-to-seed scatter at TRUTH [deg]
SLICE_COUNT = 1500
SLICE_SCATTER_DEG = 0.61


@dataclass(frozen=True)
class CalibrationDemoResult(Result):
    """What the calibration demo found: the ``material`` name, ``particles_per_test`` and the
    ``repose_test`` method, the known ``seed_scatter_deg`` [deg] (None in the quick run), the
    ``true_parameters`` of the twin experiment and its ``target_repose_angle_deg`` [deg], the
    ``calibrated_parameters`` and their simulated ``repose_angle_deg`` [deg] against
    ``tolerance_deg`` [deg], ``converged``, ``dem_runs`` (the target's run included),
    ``truth_in_consistent_set``, ``consistent_ranges`` per factor, the calibrator's ``note``,
    ``wall_s`` [s] and the written ``files``."""

    material: str
    particles_per_test: int
    repose_test: str
    seed_scatter_deg: float | None
    true_parameters: dict[str, float]
    target_repose_angle_deg: float
    calibrated_parameters: dict[str, float]
    repose_angle_deg: float | None
    tolerance_deg: float
    converged: bool
    dem_runs: int
    truth_in_consistent_set: bool
    consistent_ranges: dict[str, list[float]]
    note: str
    wall_s: float
    files: dict[str, str]


def bundled_ore() -> BulkMaterial:
    """The bundled crushed-ore material (a copy of ``examples/materials/ore.yaml``)."""
    path = importlib.resources.files("wheelloader") / "data" / "materials" / "ore.yaml"
    with importlib.resources.as_file(path) as p:
        return load_bulk_material(p)


def demo_stage(out_dir: Path, quick: bool = False) -> CalibrationDemoResult:
    """Run the calibration demo, write its files under ``out_dir/calibration`` and return what
    it found (SI units; angles in degrees; ``to_dict()`` for the report)."""
    start = time.perf_counter()
    out = Path(out_dir) / "calibration"
    cfg = bundled_ore()
    material = cfg.model_dump(mode="json", exclude={"calibrated"})
    if quick:  # smoke test only: a pile needs a few hundred particles to have a measurable flank
        count, method, scatter = 250, "lifted_cylinder", None
        n_initial, budget, tolerance = 2, 3, 1.0
    else:
        count, method, scatter = SLICE_COUNT, "slice_pedestal_pour", SLICE_SCATTER_DEG
        material["repose_test"].update(slice_length_diameters=6.0, rest_time_s=0.25, max_time_s=3.0)
        # 6 + up to 6 runs of ~23 s keep `make demo` well inside its 10 min on 2 cores
        n_initial, budget, tolerance = 6, 12, 1.0
    fixed = {"material": material, "count": count, "method": method, "threads": 1}
    measured = repose_simulation({**fixed, **TRUTH, "seed": 100})["repose_angle_deg"]
    result = calibrate(
        repose_simulation,
        {"repose_angle_deg": measured},
        method="bayes",
        bounds=cfg.calibration.bounds,
        budget=budget,
        n_initial=n_initial,
        tolerances={"repose_angle_deg": tolerance},
        fixed_params=fixed,
        seed=0,
        seed_scatter={"repose_angle_deg": scatter} if scatter else None,
        store=out / "store",
        workers=1,  # in-process: no worker start-up (numba cache load) and no __main__ guard needed
        progress=False,
    )
    files = write_calibration_outputs(cfg, result, out, truth=TRUTH)
    return CalibrationDemoResult(
        material=cfg.name,
        particles_per_test=count,
        repose_test=method,
        seed_scatter_deg=scatter,
        true_parameters=dict(TRUTH),
        target_repose_angle_deg=float(measured),
        calibrated_parameters=dict(result.params),
        repose_angle_deg=result.simulated.get("repose_angle_deg"),
        tolerance_deg=tolerance,
        converged=result.converged,
        dem_runs=result.dem_runs + 1,
        truth_in_consistent_set=result.contains(TRUTH),
        consistent_ranges={k: list(v) for k, v in result.consistent_ranges.items()},
        note=result.note,
        wall_s=time.perf_counter() - start,
        files=files,
    )
