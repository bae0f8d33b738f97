"""The class table's columns and resumability (a stand-in for the DEM), and its CLI errors.

The DEM column comes from a stand-in that returns Eq. 1 with the paper's 5 t K times a known
factor, so every other column and error can be checked against the paper's numbers
(PAPER section 3: 5 t, B = 2.88 m, L1 = 1.1407 m, L = 1.156 m, 160 kN, K = 4.7318,
k = 1.013). The DEM run itself is checked by the shoveling validation tests.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from wheelloader.bucket import load_class
from wheelloader.calibration.material import load_bulk_material
from wheelloader.cli import app
from wheelloader.empirical.io import bundled_measurements_path, read_measurements
from wheelloader.shovel.table import PAPER_K, PAPER_K_DEPTH, TABLE_COLUMNS, class_table, write_table

ROOT = Path(__file__).resolve().parents[2]
ORE = ROOT / "examples" / "materials" / "ore.yaml"
FACTOR = 1.1
CALLS = {"n": 0}


def eq1(machine_name: str) -> float:
    """Eq. 1 [N] with the paper's K and k, computed here from the catalog's B and L1."""
    m = load_class(machine_name)
    return 9.8e3 * PAPER_K * (PAPER_K_DEPTH * m.bucket_depth) ** 1.25 * m.bucket_width


def standin(params: dict) -> dict:
    CALLS["n"] += 1
    return {
        "peak_shovel_force_N": FACTOR * eq1(params["machine"]),
        "peak_insertion_depth_m": PAPER_K_DEPTH * load_class(params["machine"]).bucket_depth,
        "payload_kg": 1000.0,
        "fill_factor": 0.8,
        "particles": 100,
        "pile_bulk_density_kg_m3": 1850.0,
        "pile_face_angle_deg": 38.0,
    }


def test_table_columns_against_the_paper(tmp_path) -> None:
    mat = load_bulk_material(ORE)
    rows = read_measurements(bundled_measurements_path())
    t = class_table(
        mat, ["3t", "5t", "35t"], measured=rows, store=tmp_path / "store", progress=False, simulator=standin
    )
    by = {r.machine: r for r in t.rows}
    five = by["5t"]
    # the 5 t row: Eq. 1 with the paper's K reproduces the measured 160 kN (PAPER section 3)
    assert five.measured_N == pytest.approx(160e3)
    assert five.empirical_paper_K_N == pytest.approx(160e3, rel=2e-3)
    # refit on the one 5 t row: k = L / L1 = 1.156 / 1.1407 and K then hits 160 kN exactly
    assert t.refit_k == pytest.approx(1.156 / 1.1407, rel=1e-9)
    assert five.empirical_refit_N == pytest.approx(
        160e3 * (load_class("5t").bucket_depth / 1.1407) ** 1.25 * load_class("5t").bucket_width / 2.88,
        rel=1e-6,
    )
    # the DEM column and its error
    for name in ("3t", "35t"):
        assert by[name].dem_force_N == pytest.approx(FACTOR * eq1(name))
        assert by[name].empirical_paper_K_N == pytest.approx(eq1(name), rel=1e-12)
        assert by[name].measured_N != by[name].measured_N  # NaN: no measurement
    assert five.dem_error == pytest.approx(FACTOR * five.empirical_paper_K_N / 160e3 - 1.0, rel=1e-9)
    # the analytic column: the force model at L = k L1 with the pile's density and face
    from wheelloader.shovel.force_model import bucket_force, material_parameters

    p = material_parameters(mat)
    p.update(bulk_density=1850.0, face_angle_deg=38.0)
    ref = bucket_force(load_class("35t"), PAPER_K_DEPTH * load_class("35t").bucket_depth, **p).shovel_force_N
    assert by["35t"].analytic_N == pytest.approx(ref, rel=1e-12)
    assert by["35t"].analytic_vs_dem == pytest.approx(ref / by["35t"].dem_force_N - 1.0, rel=1e-9)
    assert sum(by["35t"].analytic_shares.values()) == pytest.approx(1.0)
    # files
    files = write_table(t, tmp_path / "out")
    import pandas as pd

    df = pd.read_csv(files["csv"])
    assert list(df.columns) == list(TABLE_COLUMNS) and len(df) == 3
    assert df.loc[df["class"] == "5t", "measured_N"].item() == pytest.approx(160e3)
    for key in ("force_by_class", "force_vs_BL125", "json"):
        assert Path(files[key]).stat().st_size > 1000


def nan_standin(params: dict) -> dict:
    """A pass whose payload and fill factor came out NaN (no payload samples)."""
    return {**standin(params), "payload_kg": float("nan"), "fill_factor": float("nan")}


def test_nan_results_stay_nan_in_the_table(tmp_path) -> None:
    t = class_table(
        load_bulk_material(ORE), ["5t"], store=tmp_path / "s", progress=False, simulator=nan_standin
    )
    r = t.rows[0]
    assert r.payload_kg != r.payload_kg and r.fill_factor != r.fill_factor  # NaN, not a crash
    assert r.dem_force_N == pytest.approx(FACTOR * eq1("5t"))


def test_table_resumes_from_its_store(tmp_path) -> None:
    mat = load_bulk_material(ORE)
    kw = dict(store=tmp_path / "store", progress=False, simulator=standin)
    class_table(mat, ["5t", "7t"], **kw)
    n = CALLS["n"]
    t = class_table(mat, ["5t", "7t", "9t"], **kw)
    assert CALLS["n"] == n + 1  # only the new class ran
    assert (t.executed, t.reused) == (1, 2)


runner = CliRunner()


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--classes", "5t,6t"], "--classes"),
        (["--classes", ""], "--classes"),
        (["--scale", "0.3"], "--scale"),
        (["--workers", "0"], "--workers"),
    ],
)
def test_cli_bad_input_exits_2(args, needle, tmp_path) -> None:
    r = runner.invoke(app, ["shovel", "table", "--material", str(ORE), *args, "--out", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    assert needle in r.output and "Traceback" not in r.output


def test_cli_measured_csv_missing_column(tmp_path) -> None:
    bad = tmp_path / "m.csv"
    bad.write_text("loader,shovel_force_kN,bucket_width_m\n5t,160,2.88\n")
    r = runner.invoke(
        app, ["shovel", "table", "--material", str(ORE), "--measured", str(bad), "--out", str(tmp_path / "o")]
    )
    assert r.exit_code == 2, r.output
    assert "m.csv" in r.output and "bucket_depth_m" in r.output
