"""A tiny real project shared by the project tests: the soft-sphere test material, eight
lifted-cylinder repose tests (a 2^3 grid) and the power matching of the bundled 35 t loader.
A couple of minutes on 2 cores; its result set feeds the runner, report and browser tests."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SOFT = ROOT / "examples" / "materials" / "soft_spheres.yaml"

TINY = f"""\
name: tiny test project
material:
  file: {SOFT}
  repose_angle_deg: 25
static_calibration:
  method: grid
  budget: 8
  tolerance_deg: 2
  count: 500
run:
  compute: [static_calibration, power_matching]
  workers: 1
"""


def write_project(folder: Path, text: str = TINY, name: str = "project.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path
