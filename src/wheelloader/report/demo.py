"""The main job on built-in defaults (``make demo`` / ``wheelloader demo``).

Chain, as far as the capabilities exist: material calibration -> bucket and
linkage of the loader classes -> shovel force (empirical Eq. 1, fitted on the
paper's 5 t loader; DEM where available) -> drivetrain power matching of the
35 t electric loader. Each stage writes its files under ``out_dir`` and returns
a JSON-able summary; the whole report goes to ``out_dir/report.json``.
Stages run in order; a finished stage's files are kept even if a later one fails.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import bucket, drivetrain
from ..empirical import bundled_measurements_path, calibrate, plot_calibration, read_measurements
from ..results import to_jsonable

__all__ = ["DemoSummary", "run_demo", "empirical_stage"]


@dataclass
class DemoSummary:
    """What the demo did: per stage its status, runtime [s] and summary."""

    out_dir: Path
    stages: dict[str, dict[str, Any]] = field(default_factory=dict)

    def lines(self) -> list[str]:
        out = [f"report written to {self.out_dir / 'report.json'}"]
        for name, st in self.stages.items():
            out.append(f"  {name:<12} {st['status']:<10} {st['runtime_s']:7.1f} s  {st.get('headline', '')}")
        return out


def _catalog_predictions(result) -> dict[str, float]:
    """Eq. (1) shovel force [N] of every catalog class."""
    out = {}
    for row in bucket.catalog():
        name = str(row["class"])
        machine = bucket.load_class(name)
        out[name] = result.model.predict(machine.bucket_width, machine.bucket_depth)
    return out


def empirical_stage(out_dir: Path, quick: bool = False) -> dict[str, Any]:
    """Fit Eq. (1)-(3) on the paper's 5 t loader; predict every catalog class;
    write empirical.json and empirical.png."""
    result = calibrate(read_measurements(bundled_measurements_path()), k_decimals=3)
    data = result.to_dict()
    data["note"] = "k rounded to 3 decimals before K is fitted, as the paper does"
    predictions = _catalog_predictions(result)
    data["predicted_kN"] = {name: force / 1000.0 for name, force in predictions.items()}
    (out_dir / "empirical.json").write_text(json.dumps(to_jsonable(data), indent=2))
    plot_calibration(result, out_dir / "empirical.png",
                     {n: f for n, f in predictions.items() if n not in {r.loader for r in result.rows}})
    data["headline"] = f"k = {result.model.k:.4g}, K = {result.model.K:.5g}"
    data["predicted_N"] = predictions
    return data


def _calibration_stage(out_dir: Path, quick: bool, results: dict[str, Any]) -> Any:
    from ..calibration import demo_stage  # imported when run: it loads the compiled DEM engine

    return demo_stage(out_dir, quick=quick)


def _dem_stage(out_dir: Path, quick: bool, results: dict[str, Any]) -> Any:
    from ..dem import demo_stage

    return demo_stage(out_dir, quick=quick)


def _dem_mesh_stage(out_dir: Path, quick: bool, results: dict[str, Any]) -> Any:
    from ..dem.mesh import demo_stage

    return demo_stage(out_dir, quick=quick)


def _power_stage(out_dir: Path, quick: bool, results: dict[str, Any]) -> Any:
    force = results.get("empirical", {}).get("predicted_N", {}).get("35t")
    return drivetrain.demo_stage(out_dir, quick=quick, shovel_force_N=force)


def _headline(name: str, data: dict[str, Any]) -> str:
    """One line per stage for the console, in engineering units (report edge)."""
    try:
        if name == "calibration":
            return (f"repose {data['repose_angle_deg']:.1f} deg vs target "
                    f"{data['target_repose_angle_deg']:.1f} deg in {data['dem_runs']} DEM runs"
                    + ("" if data.get("converged") else " (not converged)"))
        if name == "bucket":
            return f"{len(data['classes'])} classes rated"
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
    """Run every available stage into ``out_dir``; returns the summary (also in report.json)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = DemoSummary(out_dir)
    results: dict[str, Any] = {}

    stages: list[tuple[str, Callable[[Path, bool, dict], Any]]] = [
        ("calibration", _calibration_stage),
        ("bucket", lambda d, q, r: bucket.demo_stage(d, quick=q)),
        ("empirical", lambda d, q, r: empirical_stage(d, quick=q)),
        ("dem", _dem_stage),
        ("dem_mesh", _dem_mesh_stage),
        ("power", _power_stage),
    ]
    for name, fn in stages:
        t0 = time.perf_counter()
        data = _as_dict(fn(out_dir, quick, results))
        results[name] = data
        headline = data.pop("headline", "") or _headline(name, data)
        summary.stages[name] = {"status": "done", "runtime_s": time.perf_counter() - t0,
                                "headline": headline, "result": data}
        # written after every stage so finished results survive a later failure
        (out_dir / "report.json").write_text(json.dumps(to_jsonable(summary.stages), indent=2))
    _write_markdown(summary)
    return summary


def _write_markdown(summary: DemoSummary) -> Path:
    """``report.md``: what ran, the headline of each stage and the plots, for a person to read."""
    lines = ["# wheelloader demo report", "", "| stage | status | runtime s | result |", "|---|---|---|---|"]
    for name, st in summary.stages.items():
        lines.append(f"| {name} | {st['status']} | {st['runtime_s']:.1f} | {st.get('headline', '')} |")
    plots = sorted(p.relative_to(summary.out_dir) for p in summary.out_dir.rglob("*.png"))
    if plots:
        lines += ["", "## Plots", ""] + [f"![{p.stem}]({p.as_posix()})" for p in plots]
    path = summary.out_dir / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
