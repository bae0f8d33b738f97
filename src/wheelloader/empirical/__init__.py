"""Empirical shovel-force model of the paper, Eq. (1)-(3): F = 9.8 K L^1.25 B.

The paper: "Research on Shovel-Force Prediction and Power-Matching Optimization of a
Large-Tonnage Electric Wheel Loader" (Applied Sciences, 2024), section 3.

Public API: :func:`shovel_force` [N], :class:`EmpiricalModel` (``predict``),
:func:`calibrate` (least-squares k and K from measured loaders),
:func:`read_measurements` (CSV), :func:`plot_calibration` (PNG), :func:`demo_stage` (the
demo's empirical stage).
"""

from .demo import EmpiricalDemoResult, catalog_predictions, demo_stage
from .io import bundled_measurements_path, read_measurements
from .model import (
    CalibrationResult,
    CalibrationRow,
    EmpiricalModel,
    Measurement,
    calibrate,
    shovel_force,
    shovel_force_textbook,
)
from .plot import plot_calibration

__all__ = [
    "CalibrationResult",
    "CalibrationRow",
    "EmpiricalDemoResult",
    "EmpiricalModel",
    "Measurement",
    "bundled_measurements_path",
    "calibrate",
    "catalog_predictions",
    "demo_stage",
    "plot_calibration",
    "read_measurements",
    "shovel_force",
    "shovel_force_textbook",
]
