"""The runner on the tiny real project: results from the stage APIs, reuse, partial reruns,
a corrupt stored stage recomputed without a DEM run."""

from __future__ import annotations

import json
import shutil

import pytest
from tiny_project import TINY, write_project

from wheelloader.project import load_project, run_project
from wheelloader.project.progress import count_records


def _records(out):
    folder = out / "work" / "static_calibration" / "store" / "records"
    return {p.name: p.stat().st_mtime_ns for p in folder.glob("*.json")}


def test_stages_match_their_apis_run_directly(tiny_run):
    from wheelloader.drivetrain import load_vehicle, match_power
    from wheelloader.drivetrain.matching import MatchRequirements

    project, out, run = tiny_run
    assert {k: v.status for k, v in run.stages.items()} == {
        "static_calibration": "computed",
        "power_matching": "computed",
    }
    # the calibration's DEM runs: the 2^3 grid, every one stored once in the sweep store
    assert len(_records(out)) == 8
    cal = run.results["static_calibration"]["summary"]
    assert cal["dem_runs"] == 8
    runs = [r for r in run.results["static_calibration"]["runs"]]
    # the calibrated point is the finite run closest to the measured 25 deg (grid method)
    best = min(runs, key=lambda r: abs(r["repose_angle_deg"] - 25.0))
    assert cal["repose_angle_deg"] == pytest.approx(best["repose_angle_deg"], rel=1e-12)
    assert {f: cal[f] for f in ("restitution", "static_friction", "rolling_friction")} == {
        f: best[f] for f in ("restitution", "static_friction", "rolling_friction")
    }
    # power matching: the same numbers as match_power on the bundled 35 t (Eq. 1 force)
    direct = match_power(load_vehicle("35t"), MatchRequirements()).to_dict()
    got = run.results["power_matching"]["match"]
    assert got["table3"]["full_load"]["total_W"] == pytest.approx(
        direct["table3"]["full_load"]["total_W"], rel=1e-12
    )
    assert got["table3"]["no_load"]["total_W"] == pytest.approx(
        direct["table3"]["no_load"]["total_W"], rel=1e-12
    )
    # the report's JSON carries the same numbers, its CSV the same table (kW at the report edge)
    report = json.loads((out / "report.json").read_text())
    assert report["results"]["power_matching"]["match"]["table3"] == got["table3"]
    csv = (out / "tables" / "table3.csv").read_text().splitlines()
    total_kw = float(csv[2].split(",")[1])
    assert total_kw == pytest.approx(direct["table3"]["full_load"]["total_W"] / 1e3, rel=1e-9)


def test_rerun_reuses_every_stage_and_changed_input_reruns_downstream_only(tiny_run, tmp_path):
    project, out, first = tiny_run
    out2 = tmp_path / "copy"
    shutil.copytree(out, out2, symlinks=True)
    before = _records(out2)
    again = run_project(project, out2)
    assert {k: v.status for k, v in again.stages.items()} == {
        "static_calibration": "reused",
        "power_matching": "reused",
    }
    assert _records(out2) == before  # no DEM run touched
    a = json.loads((out / "report.json").read_text())["results"]
    b = json.loads((out2 / "report.json").read_text())["results"]
    for stage in ("static_calibration", "power_matching"):
        a[stage].pop("timing"), b[stage].pop("timing")
        assert a[stage] == b[stage]
    # one drivetrain input changed: only the power matching runs again
    changed = write_project(tmp_path, TINY.replace("run:\n", "drivetrain:\n  allowed_slip: 0.25\nrun:\n"))
    third = run_project(load_project(changed), out2)
    assert third.stages["static_calibration"].status == "reused"
    assert third.stages["power_matching"].status == "computed"
    assert third.stages["power_matching"].key != first.stages["power_matching"].key
    assert _records(out2) == before


def test_corrupt_stored_stage_is_recomputed_from_the_stored_dem_runs(tiny_run, tmp_path):
    project, out, first = tiny_run
    out2 = tmp_path / "copy"
    shutil.copytree(out, out2, symlinks=True)
    stored = out2 / "stages" / "static_calibration" / f"{first.stages['static_calibration'].key}.json"
    text = stored.read_text()
    stored.write_text(text[: len(text) // 3])  # a truncated file
    before = _records(out2)
    again = run_project(project, out2)
    assert again.stages["static_calibration"].status == "recomputed"
    assert again.stages["power_matching"].status == "reused"  # same numbers upstream: same key
    assert _records(out2) == before  # every DEM run came from the sweep store
    assert count_records([out2 / "work" / "static_calibration" / "store"]) == 8
    a, b = first.results["static_calibration"], again.results["static_calibration"]
    assert a["summary"]["repose_angle_deg"] == b["summary"]["repose_angle_deg"]
    assert a["material"] == b["material"]
    assert "corrupt" in (out2 / "run.log").read_text()


@pytest.mark.slow
def test_scheduler_runs_the_missing_dem_runs_on_dask(tiny_run, tmp_path):
    """``--scheduler``: the sweeps go to a Dask scheduler at that address; two stored runs are
    removed, run again there, and the stage's numbers are those of the local run."""
    from distributed import LocalCluster

    project, out, first = tiny_run
    out2 = tmp_path / "copy"
    shutil.copytree(out, out2, symlinks=True)
    shutil.rmtree(out2 / "stages" / "static_calibration")
    records = sorted((out2 / "work" / "static_calibration" / "store" / "records").glob("*.json"))
    removed = {p.name for p in records[:2]}
    for p in records[:2]:
        p.unlink()
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        again = run_project(project, out2, scheduler=cluster.scheduler_address)
    assert again.stages["static_calibration"].status == "computed"
    assert set(_records(out2)) == set(_records(out)) and removed <= set(_records(out2))
    a, b = first.results["static_calibration"]["summary"], again.results["static_calibration"]["summary"]
    for key in ("repose_angle_deg", "restitution", "static_friction", "rolling_friction", "dem_runs"):
        assert a[key] == b[key]
    assert again.stages["power_matching"].status == "reused"


def test_scheduler_must_be_an_address(tiny_run, tmp_path):
    from wheelloader.errors import InputError

    project, _, _ = tiny_run
    with pytest.raises(InputError, match="--scheduler"):
        run_project(project, tmp_path / "o", scheduler="localhost:8786")
    assert not (tmp_path / "o").exists()
