"""Bulk-material calibration: virtual laboratory tests, designs, surrogates, sweeps.

The static calibration of a bulk material as a tool: (1) the particle density from a measured
bulk density, (2) screening of the six material factors by a fractional factorial design,
(3) restitution, static and rolling friction from a measured angle of repose; and the
mechanical calibration (4-5) of the particle-bucket interaction from shoveling measurements:

* :mod:`.angle` - angle of repose measured from a pile's free surface;
* :mod:`.virtual_tests` - the virtual laboratory tests on the DEM engine, one module each
  (:mod:`.bulk_density`, :mod:`.repose_cylinder`, :mod:`.repose_pour`, :mod:`.repose_slice`;
  :mod:`.repose` runs a repose test from the material file's spec, :mod:`.lab` holds what they share);
* :mod:`.designs` - factors, screening designs (fractional factorial), full factorials, LHS;
* :mod:`.surrogates` - BP network (MLP) with inversion, Gaussian process with expected improvement;
* :mod:`.calibrate` - :func:`calibrate` and the grid / bp / bayes calibrators (:mod:`.calibrators`,
  estimators in the manner of scikit-learn) and the consistent parameter set;
* :mod:`.sweeps` - the resumable job runner (hash-keyed Parquet store, local pool or Dask);
* :mod:`.plots` - main-effects, interaction and calibration plots (PNG);
* :mod:`.curves` - measured shoveling curves (cylinder forces or pressures, strokes, travel;
  repeats averaged) and their features;
* :mod:`.mechanical` - the mechanical calibration: the particle-bucket interaction fitted to
  a machine's cylinder curves or its peak shovel force on the DEM shoveling pass.

Names are imported lazily so ``import wheelloader.calibration`` stays cheap and does not
compile the DEM kernels.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "ReposeAngleMeasurement": "angle",
    "measure_repose_angle": "angle",
    "surface_points": "angle",
    "Job": "sweeps",
    "ResultStore": "sweeps",
    "SweepReport": "sweeps",
    "job_key": "sweeps",
    "run_sweep": "sweeps",
    "plan_workers": "sweeps",
    "Factor": "designs",
    "SCREENING_FACTORS": "designs",
    "screening_design": "designs",
    "analyse_screening": "designs",
    "ScreeningResult": "designs",
    "full_factorial": "designs",
    "latin_hypercube": "designs",
    "BPNetwork": "surrogates",
    "GPSurrogate": "surrogates",
    "expected_improvement": "surrogates",
    "CalibrationResult": "calibrate",
    "calibrate": "calibrate",
    "GridCalibrator": "calibrate",
    "BPCalibrator": "calibrate",
    "BayesCalibrator": "calibrate",
    "Calibrator": "calibrate",
    "BulkMaterial": "material",
    "load_bulk_material": "material",
    "repose_angle_test": "virtual_tests",
    "bulk_density_test": "virtual_tests",
    "calibrate_particle_density": "virtual_tests",
    "ReposeTestResult": "virtual_tests",
    "BulkDensityResult": "virtual_tests",
    "demo_stage": "demo",
    "MeasuredCurves": "curves",
    "read_curves": "curves",
    "curve_features": "curves",
    "calibrate_mechanical": "mechanical",
    "shovel_simulation": "mechanical",
    "CalibrationDemoResult": "demo",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'wheelloader.calibration' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
