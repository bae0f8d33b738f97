"""The shovel stage of ``wheelloader demo``: the 5 t standard pass in the calibrated material.

The calibrated material of the demo's calibration stage (or the bundled crushed ore) is
built into the class's default pile (periodic slice, coarse-grained) and the 5 t bucket is
driven through it on the standard S1 pass; the peak shovel force is set beside the
empirical Eq. 1 with the paper's 5 t calibration (K = 4.7318, k = 1.013: 160 kN measured)
and the analytic F1-F5 model (:mod:`wheelloader.shovel.force_model`) at the same depth.
Files under ``out_dir/shovel/``. Units: SI (kN only in the headline).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..results import Result

__all__ = ["ShovelDemoResult", "demo_stage"]

#: The paper's 5 t calibration of Eq. 1 (PAPER section 3): measured 160 kN.
PAPER_5T_FORCE_N = 160e3


@dataclass(frozen=True)
class ShovelDemoResult(Result):
    """What the shovel stage found (SI units): the DEM summary, the paper's measured force, the
    analytic F1-F5 model's force at the DEM's peak insertion depth and its shares."""

    material_file: str
    summary: dict[str, Any]
    paper_measured_force_N: float
    dem_over_measured: float
    analytic_force_N: float
    analytic_shares: dict[str, float]
    files: dict[str, str]
    headline: str


def demo_stage(
    out_dir: Path, quick: bool = False, material_file: str | Path | None = None, threads: int | None = None
) -> ShovelDemoResult:
    """Run the 5 t standard pass (default scale s = 5; ``quick``: s = 6) and write its files."""
    import importlib.resources

    from ..bucket import load_class
    from ..calibration.material import load_bulk_material
    from . import build_pile, default_pile_spec, simulate
    from .output import write_outputs

    out = Path(out_dir) / "shovel"
    if material_file is None:
        material_file = importlib.resources.files("wheelloader") / "data" / "materials" / "ore.yaml"
    material = load_bulk_material(material_file)
    machine = load_class("5t")
    spec = default_pile_spec(machine, material, scale=6.0 if quick else 5.0)
    pile = build_pile(spec, material, cache_dir=Path(out_dir) / "pile-cache", threads=threads, progress=False)
    result = simulate(machine, pile, threads=threads, progress=False)
    files = write_outputs(result, out)
    s = result.summary
    ratio = s.peak_shovel_force_N / PAPER_5T_FORCE_N
    from ..errors import InputError
    from .force_model import bucket_force, material_parameters

    try:  # a pile whose face or density could not be measured has no analytic figure
        analytic = bucket_force(machine, s.peak_insertion_depth_m, **material_parameters(material, pile))
        analytic_force, analytic_shares = analytic.shovel_force_N, dict(analytic.shares)
    except InputError:
        analytic_force, analytic_shares = float("nan"), {}
    headline = (
        f"5 t pass: peak shovel force {s.peak_shovel_force_N / 1e3:.0f} kN at "
        f"{s.peak_insertion_depth_m:.2f} m (paper measured 160 kN; analytic F1-F5 model "
        f"{analytic_force / 1e3:.0f} kN), payload {s.payload_kg / 1e3:.2f} t"
    )
    return ShovelDemoResult(
        str(material_file),
        s.to_dict(),
        PAPER_5T_FORCE_N,
        ratio,
        analytic_force,
        analytic_shares,
        files,
        headline,
    )
