"""Bad project input: one line naming the file and field, exit 2, before any DEM work."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from tiny_project import ROOT, TINY, write_project

from wheelloader.errors import InputError
from wheelloader.project import load_project
from wheelloader.project.runner import check_out_dir


def _cli(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    return subprocess.run(
        [sys.executable, "-m", "wheelloader", "run", *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )


def test_tiny_project_loads_with_its_defaults(tmp_path):
    lp = load_project(write_project(tmp_path))
    assert lp.project.material.repose_angle_deg == 25.0
    assert lp.project.table.classes == ["3t", "5t", "7t", "9t", "12t", "15t", "35t"]
    assert lp.wants("static_calibration") and lp.wants("power_matching")
    assert not lp.wants("shovel_table") and not lp.wants("mechanical_calibration")
    assert lp.material.name == "soft-spheres"
    # the paper's one measured row is the default measurement (160 kN on the 5 t loader)
    assert [(m.loader, m.shovel_force) for m in lp.measured] == [("5t", 160e3)]


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("  count: 500\n", "  count: 500\n  colour: red\n", "static_calibration.colour"),
        ("soft_spheres.yaml", "no_such_material.yaml", "material.file"),
        ("repose_angle_deg: 25", "repose_angle_deg: 95", "material.repose_angle_deg"),
        (
            "repose_angle_deg: 25",
            "repose_angle_deg: 25\n  bulk_density_kg_m3: -3",
            "material.bulk_density_kg_m3",
        ),
        ("run:\n", "table:\n  classes: [5t, 40t]\nrun:\n", "table.classes"),
        ("run:\n", "cosimulation:\n  class: 5t\nrun:\n", "cosimulation.class"),
        ("run:\n", "mechanical:\n  class: 5t\nrun:\n", "mechanical"),
        ("run:\n", "drivetrain:\n  vehicle: nowhere.yaml\nrun:\n", "drivetrain.vehicle"),
    ],
)
def test_bad_input_names_file_and_field(tmp_path, old, new, field):
    text = TINY.replace(old, new)
    if field == "cosimulation.class":  # the co-simulation is asked for: the 5 t has no drivetrain
        text = text.replace("compute: [static_calibration, power_matching]", "compute: [cosimulation]")
    assert text != TINY
    path = write_project(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_project(path)
    message = str(info.value)
    assert str(path) in message and field in message


def test_cli_exit_2_before_any_dem_work(tmp_path):
    path = write_project(tmp_path, TINY.replace("repose_angle_deg: 25", "repose_angle_deg: 0"))
    out = tmp_path / "out"
    proc = _cli(str(path), "--out", str(out))
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "material.repose_angle_deg" in lines[0] and str(path) in lines[0]
    assert not out.exists()  # nothing was started, not even the output folder


def test_cli_output_folder_that_is_a_file(tmp_path):
    path = write_project(tmp_path)
    target = tmp_path / "a-file"
    target.write_text("x")
    proc = _cli(str(path), "--out", str(target))
    assert proc.returncode == 2 and "--out" in proc.stderr and "file" in proc.stderr
    with pytest.raises(InputError, match="--out"):
        check_out_dir(target / "below")  # a folder below a file cannot be created


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders: the check cannot fail")
def test_output_folder_not_writable(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(InputError, match="writable"):
            check_out_dir(ro)
    finally:
        ro.chmod(0o700)


def test_cli_help_lists_run():
    proc = subprocess.run(
        [sys.executable, "-m", "wheelloader", "--help"],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT / "src")},
        timeout=60,
    )
    assert proc.returncode == 0 and "run" in proc.stdout


def test_bundled_projects_validate():
    demo = load_project(ROOT / "examples" / "projects" / "demo.yaml")
    assert demo.project.table.classes == ["5t", "35t"] and demo.project.cosimulation.machine_class == "35t"
    assert [c for c in demo.project.run.compute if demo.wants(c)] == [
        "static_calibration",
        "shovel_table",
        "cosimulation",
        "power_matching",
    ]
    full = load_project(ROOT / "examples" / "projects" / "full.yaml")
    assert len(full.project.table.classes) == 7 and full.wants("mechanical_calibration")
    assert full.project.mechanical.shovel_force_N == 160e3  # the paper's 5 t measurement
    assert full.wants("paper_calibration") and not demo.wants("paper_calibration")
