"""The bucket stage of the end-to-end demo: every catalog class rated, plots and meshes of two."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from ..results import Result
from .catalog import CLASS_NAMES, load_class

__all__ = ["BucketDemoResult", "demo_stage", "DEMO_FIGURES"]

DEMO_FIGURES = (
    "struck_capacity_m3", "heaped_capacity_m3", "spec_capacity_m3", "inner_width_m",
    "bucket_depth_L1_m", "shell_mass_kg", "breakout_force_tilt_N", "breakout_force_lift_N",
    "breakout_rating_N", "hinge_pin_height_max_m", "dump_clearance_m", "tilt_back_ground_deg",
    "dump_angle_max_deg")
"""The figures of :class:`~wheelloader.bucket.machine.MachineSummary` the demo reports per class."""


@dataclass(frozen=True)
class BucketDemoResult(Result):
    """What the bucket stage did: per class the :data:`DEMO_FIGURES` (capacities [m^3], width and
    depth [m], shell mass [kg], breakout forces [N] of SAE J732, hinge-pin height and dump
    clearance [m], angles [deg]), the files written and the runtime [s]."""

    classes: dict[str, dict[str, float | None]]
    files: tuple[str, ...]
    runtime_s: float


def demo_stage(out_dir: Path, quick: bool = False) -> BucketDemoResult:
    """Bucket stage of the demo: files under ``out_dir/bucket/`` and the figures of every class.

    Writes profile PNG, coarse STL, linkage and envelope PNGs of the 5 t and 35 t classes
    (``quick`` skips the fine STL).
    """
    from .plots import plot_envelope, plot_linkage, plot_profile

    t0 = time.perf_counter()
    out = Path(out_dir) / "bucket"
    out.mkdir(parents=True, exist_ok=True)
    classes = {}
    for name in CLASS_NAMES:
        summary = load_class(name).summary()
        classes[name] = {k: getattr(summary, k) for k in DEMO_FIGURES}
    files: list[str] = []
    for name in ("5t", "35t"):
        m = load_class(name)
        files.append(str(plot_profile(m.bucket, out / f"{name}_profile.png", title=f"{name} bucket")))
        files.append(str(m.bucket.export_stl(out / f"{name}_bucket_coarse.stl", "coarse")))
        if not quick:
            files.append(str(m.bucket.export_stl(out / f"{name}_bucket_fine.stl", "fine")))
        files.append(str(plot_linkage(m, m.standard_strokes(), out / f"{name}_linkage.png")))
        files.append(str(plot_envelope(m, out / f"{name}_envelope.png", n=13 if quick else 25)))
    return BucketDemoResult(classes=classes, files=tuple(files), runtime_s=time.perf_counter() - t0)
