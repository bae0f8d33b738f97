"""Material files, the calibration workflow (on a stand-in simulator) and CLI input errors."""

from __future__ import annotations

from pathlib import Path

import calib_standins as standins
import pandas as pd
import pytest
from typer.testing import CliRunner

from wheelloader.calibration.material import load_bulk_material
from wheelloader.calibration.workflow import calibrate_bulk_material, screen_material
from wheelloader.cli import app
from wheelloader.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
ORE = ROOT / "examples" / "materials" / "ore.yaml"
runner = CliRunner()


def test_example_material_loads_and_maps_onto_the_dem_names() -> None:
    cfg = load_bulk_material(ORE)
    assert cfg.particle.shape == "triple_sphere" and cfg.interaction.rolling_model == "edem_standard"
    changed = cfg.with_factors({"static_friction": 0.7, "particle_density": 2900.0})
    assert changed.interaction.static_friction == 0.7 and changed.material.density_kg_m3 == 2900.0
    assert cfg.interaction.static_friction == 0.5  # the original is untouched
    with pytest.raises(InputError, match="restitution"):
        cfg.with_factors({"restitution": 1.5})
    with pytest.raises(InputError, match="factor"):
        cfg.with_factors({"stiffness": 1.0})


def test_bad_material_file_names_the_field(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        ORE.read_text().replace(
            "static_friction: 0.5\n  rolling_friction: 0.1", "static_friction: -0.5\n  rolling_friction: 0.1"
        )
    )
    with pytest.raises(InputError, match=r"interaction.static_friction = -0.5"):
        load_bulk_material(bad)


def test_workflow_writes_yaml_runs_and_plots(tmp_path: Path) -> None:
    cfg = load_bulk_material(ORE)
    s = calibrate_bulk_material(
        cfg,
        38.0,
        method="bayes",
        out_dir=tmp_path,
        progress=False,
        workers=1,
        simulator=standins.repose_standin,
    )
    for key in (
        "restitution",
        "static_friction",
        "rolling_friction",
        "particle_density_kg_m3",
        "repose_angle_deg",
        "target_repose_angle_deg",
        "dem_runs",
    ):
        assert key in s
    assert s["converged"] and abs(s["repose_angle_deg"] - 38.0) <= 0.5 and s["dem_runs"] <= 16
    calibrated = load_bulk_material(s["files"]["material"])
    assert calibrated.interaction.static_friction == pytest.approx(s["static_friction"])
    assert calibrated.calibrated.dem_runs == s["dem_runs"]
    runs = pd.read_csv(s["files"]["runs_csv"])
    assert len(runs) == s["dem_runs"] and runs["key"].is_unique
    for plot in ("history_plot", "consistent_set_plot"):
        assert Path(s["files"][plot]).stat().st_size > 5000
    # a repeated command reuses the store: same answer, no new simulator calls
    again = calibrate_bulk_material(
        cfg,
        38.0,
        method="bayes",
        out_dir=tmp_path,
        progress=False,
        workers=1,
        simulator=standins.repose_standin,
    )
    assert again["static_friction"] == s["static_friction"]
    assert len(list((tmp_path / "store" / "records").glob("*.json"))) == s["dem_runs"]


def test_screening_workflow_on_the_standin(tmp_path: Path) -> None:
    cfg = load_bulk_material(ORE)
    s = screen_material(cfg, out_dir=tmp_path, progress=False, workers=1, simulator=standins.repose_standin)
    assert s["runs"] == 35 and s["friction_dominates"]
    assert s["main_effects"]["poisson_ratio"] == pytest.approx(0.0, abs=1e-9)  # the stand-in ignores it
    assert Path(s["files"]["main_effects_plot"]).exists() and Path(s["files"]["interaction_plot"]).exists()


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--repose-angle", "0"], "repose_angle_deg = 0.0"),
        (["--repose-angle", "95"], "repose_angle_deg = 95.0"),
        (["--repose-angle", "38", "--method", "simplex"], "--method"),
        (["--repose-angle", "38", "--bulk-density", "-5"], "bulk_density_kg_m3"),
        (["--repose-angle", "38", "--dask-cluster", "remote"], "--dask-cluster"),
        (["--repose-angle", "38", "--pedestal-angle", "95"], "pedestal_angle_deg = 95.0"),
    ],
)
def test_cli_bad_input_exits_2(args: list[str], needle: str) -> None:
    result = runner.invoke(app, ["calibrate", "bulk", str(ORE), *args, "--json"])
    assert result.exit_code == 2, result.output
    assert needle in result.output and "Traceback" not in result.output


def test_cli_missing_file_and_bad_field(tmp_path: Path) -> None:
    result = runner.invoke(app, ["calibrate", "bulk", str(tmp_path / "none.yaml"), "--repose-angle", "38"])
    assert result.exit_code == 2 and "file not found" in result.output
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        ORE.read_text().replace(
            "restitution: 0.5\n  static_friction: 0.5\n  rolling_friction: 0.1",
            "restitution: 1.7\n  static_friction: 0.5\n  rolling_friction: 0.1",
        )
    )
    result = runner.invoke(app, ["calibrate", "repose", str(bad)])
    assert result.exit_code == 2 and "interaction.restitution = 1.7" in result.output


def test_particle_density_loop_converges_on_a_standin(monkeypatch: pytest.MonkeyPatch) -> None:
    """Loop logic on a stand-in bed: solid fraction 0.60, slightly rising with density, 0.3 % scatter."""
    import numpy as np

    import wheelloader.calibration.bulk_density as vt

    rng = np.random.default_rng(4)
    calls = []

    def standin(lab, spec, **kwargs):
        material = lab.material
        phi = 0.60 + 0.002 * (material.density - 3000.0) / 1000.0 + 0.0018 * rng.standard_normal()
        calls.append(material.density)
        return vt.BulkDensityResult(phi * material.density, phi, material.density, 500, 0.26, 0.2,
                                    (0, 0, 0), (1, 1, 1), 0.0, 0.5, True, 0)

    monkeypatch.setattr(vt, "measure_bulk_density", standin)
    cfg = load_bulk_material(ORE)
    calibrated, history = vt.calibrate_particle_density(cfg, 1850.0, progress=False)
    assert abs(history[-1].bulk_density_kg_m3 - 1850.0) <= 18.5 and len(history) <= 4
    assert calibrated.material.density_kg_m3 == pytest.approx(calls[-1])
    assert calibrated.material.density_kg_m3 == pytest.approx(1850.0 / 0.6, rel=0.02)
    with pytest.raises(InputError, match="bulk_density_kg_m3"):
        vt.calibrate_particle_density(cfg, 0.0, progress=False)


@pytest.mark.parametrize(("line", "needle"), [
    ("  seed_scatter_deg: -0.3\n", "calibration.seed_scatter_deg = -0.3"),
    ("  explore_runs: 100\n", "calibration.explore_runs = 100"),
])
def test_bad_calibration_settings_name_the_field(tmp_path: Path, line: str, needle: str) -> None:
    bad = tmp_path / "bad.yaml"
    text = ORE.read_text()
    assert "\ncalibration:\n" in text
    bad.write_text(text.replace("\ncalibration:\n", "\ncalibration:\n" + line, 1))
    with pytest.raises(InputError, match=needle):
        load_bulk_material(bad)
