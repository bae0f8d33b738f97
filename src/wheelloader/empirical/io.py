"""Reading measured-loader tables for the empirical model (CSV, kN and metres)."""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

from ..tables import Column, read_csv
from .model import Measurement

__all__ = ["MEASUREMENT_COLUMNS", "read_measurements", "bundled_measurements_path"]

MEASUREMENT_COLUMNS = [
    Column("loader", text=True),
    Column("shovel_force_kN", "kN", gt=0, lt=1e5),
    Column("bucket_width_m", "m", gt=0, le=20),
    Column("bucket_depth_m", "m", gt=0, le=10),
    Column("insertion_depth_m", "m", required=False, gt=0, le=10),
]


def read_measurements(path: str | Path) -> list[Measurement]:
    """Read a CSV with columns ``loader, shovel_force_kN, bucket_width_m, bucket_depth_m``
    and optional ``insertion_depth_m``; forces are converted to newtons. Each loader appears
    once (a repeated or conflicting row is refused)."""
    table = read_csv(path, MEASUREMENT_COLUMNS, key=("loader",))
    out = []
    for i, name in enumerate(table["loader"]):
        depth = float(table["insertion_depth_m"][i])
        out.append(
            Measurement(
                loader=name,
                shovel_force=1000.0 * float(table["shovel_force_kN"][i]),
                bucket_width=float(table["bucket_width_m"][i]),
                bucket_depth=float(table["bucket_depth_m"][i]),
                insertion_depth=None if math.isnan(depth) else depth,
            )
        )
    return out


def bundled_measurements_path() -> Path:
    """The paper's 5 t calibration example shipped with the package."""
    return Path(str(resources.files("wheelloader") / "data" / "empirical" / "paper_5t.csv"))
