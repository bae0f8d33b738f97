"""The main job on built-in defaults (``make demo`` / ``wheelloader demo``).

Chain: material calibration -> bucket and linkage of the loader classes -> shovel force
(empirical Eq. 1, fitted on the paper's 5 t loader; DEM bed and moving-mesh stages) ->
drivetrain power matching of the 35 t electric loader. Each stage writes its files under
``out_dir`` and returns its result (a dict or a result object with ``to_dict()``); the whole
report goes to ``out_dir/report.json`` and ``out_dir/report.md``. Stages run in order; a
finished stage's files are kept even if a later one fails. Every stage module is imported
explicitly: a broken module fails the demo loudly.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import bucket, drivetrain
from ..empirical import demo as empirical_demo
from ..results import Result, to_jsonable

__all__ = ["DemoSummary", "StageReport", "run_demo", "empirical_stage"]

empirical_stage = empirical_demo.demo_stage
"""The empirical stage (:func:`wheelloader.empirical.demo.demo_stage`), under its former name."""


@dataclass(frozen=True)
class StageReport(Result):
    """One stage of the demo: ``status``, wall time ``runtime_s`` [s], a one-line ``headline``
    (engineering units) and the stage's ``result`` as a plain dict (SI unless keys say so)."""

    status: str
    runtime_s: float
    headline: str
    result: dict[str, Any]


@dataclass(frozen=True)
class DemoSummary(Result):
    """What the demo did: the output folder and, per stage, its :class:`StageReport`."""

    out_dir: Path
    stages: dict[str, StageReport]

    def lines(self) -> list[str]:
        """Console lines: where the report is, then per stage status, runtime [s] and headline."""
        out = [f"report written to {self.out_dir / 'report.json'}"]
        for name, st in self.stages.items():
            out.append(f"  {name:<12} {st.status:<10} {st.runtime_s:7.1f} s  {st.headline}")
        return out


def _calibration_stage(out_dir: Path, quick: bool, results: dict[str, Any]) -> Any:
    from ..calibration import demo_stage  # imported when run: it loads the compiled DEM engine

    return demo_stage(out_dir, quick=quick)


def _dem_stage(out_dir: Path, quick: bool, results: dict[str, Any]) -> Any:
    from ..dem import demo_stage

    return demo_stage(out_dir, quick=quick)


def _dem_mesh_stage(out_dir: Path, quick: bool, results: dict[str, Any]) -> Any:
    from ..dem.demo import mesh_demo_stage

    return mesh_demo_stage(out_dir, quick=quick)


def _shovel_stage(out_dir: Path, quick: bool, results: dict[str, Any]) -> Any:
    from ..shovel.demo import demo_stage

    files = results.get("calibration", {}).get("files", {}) or {}
    material = next((v for v in files.values() if str(v).endswith((".yaml", ".yml"))), None)
    return demo_stage(out_dir, quick=quick, material_file=material)


def _power_stage(out_dir: Path, quick: bool, results: dict[str, Any]) -> Any:
    force = results["empirical"]["predicted_N"]["35t"]
    return drivetrain.demo_stage(out_dir, quick=quick, shovel_force_N=force)


STAGES: tuple[tuple[str, Callable[[Path, bool, dict[str, Any]], Any]], ...] = (
    ("calibration", _calibration_stage),
    ("bucket", lambda d, q, r: bucket.demo_stage(d, quick=q)),
    ("empirical", lambda d, q, r: empirical_demo.demo_stage(d, quick=q)),
    ("dem", _dem_stage),
    ("dem_mesh", _dem_mesh_stage),
    ("shovel", _shovel_stage),
    ("power", _power_stage),
)
"""The stages in order: (name, runner(out_dir, quick, results of the earlier stages))."""


def _headline(name: str, data: dict[str, Any]) -> str:
    """One line per stage for the console, in engineering units (report edge)."""
    try:
        if name == "calibration":
            return (f"repose {data['repose_angle_deg']:.1f} deg vs target "
                    f"{data['target_repose_angle_deg']:.1f} deg in {data['dem_runs']} DEM runs"
                    + ("" if data.get("converged") else " (not converged)"))
        if name == "bucket":
            return f"{len(data['classes'])} classes rated"
        if name == "empirical":
            return f"k = {data['k']:.4g}, K = {data['K']:.5g}"
        if name == "dem":
            return (f"{data['particles']} clumps, solid fraction {data['solid_fraction']:.3f}, "
                    f"coordination {data['coordination']:.2f}")
        if name == "power":
            t = data["table3"]
            return (f"no load {t['no_load']['total_W'] / 1e3:.0f} kW, "
                    f"full load {t['full_load']['total_W'] / 1e3:.0f} kW (paper 456 / 576 kW)")
    except (KeyError, TypeError):
        return ""
    return ""


def _as_dict(data: Any) -> dict[str, Any]:
    """A stage's result as a plain dict: stages return a dict or a result with ``to_dict()``."""
    return data.to_dict() if hasattr(data, "to_dict") else dict(data)


def run_demo(out_dir: str | Path = "out", *, quick: bool = False) -> DemoSummary:
    """Run every stage into ``out_dir``; returns the summary (also in report.json and report.md)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stages: dict[str, StageReport] = {}
    results: dict[str, Any] = {}
    for name, fn in STAGES:
        t0 = time.perf_counter()
        data = _as_dict(fn(out_dir, quick, results))
        results[name] = data
        headline = data.pop("headline", "") or _headline(name, data)
        stages[name] = StageReport(status="done", runtime_s=time.perf_counter() - t0,
                                   headline=headline, result=data)
        # written after every stage so finished results survive a later failure
        (out_dir / "report.json").write_text(json.dumps(to_jsonable(stages), indent=2))
    summary = DemoSummary(out_dir=out_dir, stages=stages)
    _write_markdown(summary)
    return summary


def _write_markdown(summary: DemoSummary) -> Path:
    """``report.md``: what ran, the headline of each stage and the plots, for a person to read."""
    lines = ["# wheelloader demo report", "", "| stage | status | runtime s | result |", "|---|---|---|---|"]
    for name, st in summary.stages.items():
        lines.append(f"| {name} | {st.status} | {st.runtime_s:.1f} | {st.headline} |")
    plots = sorted(p.relative_to(summary.out_dir) for p in summary.out_dir.rglob("*.png"))
    if plots:
        lines += ["", "## Plots", ""] + [f"![{p.stem}]({p.as_posix()})" for p in plots]
    path = summary.out_dir / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
