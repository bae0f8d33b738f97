"""The empirical stage of the end-to-end demo: Eq. (1)-(3) fitted on the paper's 5 t loader."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from .. import bucket
from ..results import Result
from .io import bundled_measurements_path, read_measurements
from .model import CalibrationResult, calibrate
from .plot import plot_calibration

__all__ = ["EmpiricalDemoResult", "demo_stage", "catalog_predictions"]

K_DECIMALS = 3
"""Decimals k is rounded to before K is fitted, as the paper does (its Sec. 3: k = 1.013)."""


@dataclass(frozen=True)
class EmpiricalDemoResult(Result):
    """The fit (:class:`~.model.CalibrationResult`) and the Eq. (1) shovel force [N] it predicts
    for every loader class of :func:`wheelloader.bucket.catalog`.

    ``to_dict()`` gives the fit's fields (k, K, per-loader rows in kN), ``note``, and the
    predictions in kN (``predicted_kN``) and N (``predicted_N``).
    """

    fit: CalibrationResult
    predicted_N: dict[str, float]
    note: str = f"k rounded to {K_DECIMALS} decimals before K is fitted, as the paper does"

    @property
    def headline(self) -> str:
        """One line for the console: the fitted k and K."""
        return f"k = {self.fit.model.k:.4g}, K = {self.fit.model.K:.5g}"

    def to_dict(self) -> dict:
        """The result as a plain, JSON-ready dict (forces in kN and N as the keys say)."""
        return {**self.fit.to_dict(), "note": self.note,
                "predicted_kN": {name: force / 1000.0 for name, force in self.predicted_N.items()},
                "predicted_N": dict(self.predicted_N)}


def catalog_predictions(fit: CalibrationResult) -> dict[str, float]:
    """Eq. (1) shovel force [N] of every catalog class (bucket width B and depth L1 of its bucket)."""
    out = {}
    for row in bucket.catalog():
        name = str(row["class"])
        machine = bucket.load_class(name)
        out[name] = fit.model.predict(machine.bucket_width, machine.bucket_depth)
    return out


def demo_stage(out_dir: Path, quick: bool = False) -> EmpiricalDemoResult:
    """Fit Eq. (1)-(3) on the paper's 5 t loader (k rounded as the paper does), predict every
    catalog class, and write ``empirical.json`` and ``empirical.png`` under ``out_dir``."""
    out_dir = Path(out_dir)
    fit = calibrate(read_measurements(bundled_measurements_path()), k_decimals=K_DECIMALS)
    result = EmpiricalDemoResult(fit=fit, predicted_N=catalog_predictions(fit))
    (out_dir / "empirical.json").write_text(json.dumps(result.to_dict(), indent=2))
    measured = {r.loader for r in fit.rows}
    plot_calibration(fit, out_dir / "empirical.png",
                     {n: f for n, f in result.predicted_N.items() if n not in measured})
    return result
