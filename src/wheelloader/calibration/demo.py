"""Demo stage of the calibration capability: a small Bayesian calibration of the bundled ore.

A twin experiment, so the answer is known: the repose angle of the bundled crushed ore
(``data/materials/ore.yaml``) is simulated once with known "true" coefficients, that angle
is handed to the Bayesian calibrator as the measurement, and the calibrator searches
(restitution, static friction, rolling friction) for it. Files under
``out_dir/calibration/``: the calibrated material YAML, ``runs.csv``/``runs.parquet``
(every DEM run), ``calibration_history.png`` and ``consistent_set.png``.

``quick=True`` is a smoke test (250 particles, 3 calibration runs, 1 deg tolerance); it is
not expected to converge.
"""

from __future__ import annotations

import importlib.resources
import time
from pathlib import Path

from .calibrate import calibrate
from .material import BulkMaterial, load_bulk_material
from .virtual_tests import repose_simulation
from .workflow import write_calibration_outputs

__all__ = ["demo_stage", "bundled_ore"]

TRUTH = {"restitution": 0.5, "static_friction": 0.6, "rolling_friction": 0.15}


def bundled_ore() -> BulkMaterial:
    """The bundled crushed-ore material (a copy of ``examples/materials/ore.yaml``)."""
    path = importlib.resources.files("wheelloader") / "data" / "materials" / "ore.yaml"
    with importlib.resources.as_file(path) as p:
        return load_bulk_material(p)


def demo_stage(out_dir: Path, quick: bool = False) -> dict:
    """Run the calibration demo, write its files under ``out_dir/calibration`` and return a
    JSON-able summary (SI units; angles in degrees)."""
    start = time.perf_counter()
    out = Path(out_dir) / "calibration"
    cfg = bundled_ore()
    # a pile needs a few hundred particles to have a measurable flank; quick = smoke test only
    count = 250 if quick else 400
    # 6 + 6 runs keep `make demo` well inside its 10 min on 2 cores (~25 s per run)
    n_initial, budget, tolerance = (2, 3, 1.0) if quick else (6, 12, 0.5)
    fixed = {"material": cfg.model_dump(mode="json", exclude={"calibrated"}), "count": count}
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
        store=out / "store",
        workers=1,  # in-process: no worker start-up (numba cache load) and no __main__ guard needed
        progress=False,
    )
    files = write_calibration_outputs(cfg, result, out, truth=TRUTH)
    return {
        "material": cfg.name,
        "particles_per_test": count,
        "true_parameters": dict(TRUTH),
        "target_repose_angle_deg": float(measured),
        "calibrated_parameters": dict(result.params),
        "repose_angle_deg": result.simulated.get("repose_angle_deg"),
        "tolerance_deg": tolerance,
        "converged": result.converged,
        "dem_runs": result.dem_runs + 1,
        "truth_in_consistent_set": result.contains(TRUTH),
        "consistent_ranges": {k: list(v) for k, v in result.consistent_ranges.items()},
        "note": result.note,
        "wall_s": time.perf_counter() - start,
        "files": files,
    }
