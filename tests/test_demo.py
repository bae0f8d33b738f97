"""The demo job runs every stage and writes its report (quick sizes)."""

import json

import pytest

from wheelloader.report import run_demo


@pytest.mark.slow
def test_demo_quick_runs_every_stage(tmp_path):
    summary = run_demo(tmp_path, quick=True)
    assert {name: st.status for name, st in summary.stages.items()} == {
        name: "done" for name in ("calibration", "bucket", "empirical", "dem", "dem_mesh", "shovel", "power")}
    data = json.loads((tmp_path / "empirical.json").read_text())
    assert data["k"] == pytest.approx(1.013)  # the paper's k and K (Sec. 3)
    assert data["K"] == pytest.approx(4.7318, rel=1e-3)
    # the fitted model predicts the calibration loader's measured 160 kN
    assert data["predicted_kN"]["5t"] == pytest.approx(160.0, rel=1e-3)
    assert (tmp_path / "empirical.png").stat().st_size > 1000
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["empirical"]["result"]["K"] == pytest.approx(data["K"])
    # the power stage receives the 35 t shovel force predicted by Eq. (1)
    assert report["power"]["result"]["shovel_force_peak_N"] == pytest.approx(
        1000 * data["predicted_kN"]["35t"], rel=1e-9)
    assert "| power | done |" in (tmp_path / "report.md").read_text()
    # the shovel stage ran the 5 t pass in the calibrated material: the bucket met the pile and
    # took a payload (a fill factor between 0 and the 2:1 heap's 1)
    sh = report["shovel"]["result"]["summary"]
    assert sh["peak_shovel_force_N"] > 0 and 0.05 < sh["fill_factor"] < 1.2
    assert report["shovel"]["result"]["material_file"].endswith("-calibrated.yaml")
    assert (tmp_path / "shovel" / "timeseries.csv").exists()
