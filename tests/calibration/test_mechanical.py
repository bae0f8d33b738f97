"""The mechanical calibration on an analytic stand-in of the shoveling pass, its files and CLI errors.

The stand-in maps the three particle-bucket factors to half-sine cylinder-force curves whose
amplitudes are known linear functions of the factors, so the calibrated factors, the
targets and the factorial's winner can be checked against a closed-form truth; the DEM
version of the same check is the twin experiment (``test_mechanical_twin.py``).
"""

from __future__ import annotations

import csv
import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from wheelloader.calibration.curves import read_curves
from wheelloader.calibration.material import load_bulk_material
from wheelloader.calibration.mechanical import (
    CURVE_TARGETS,
    MECHANICAL_BOUNDS,
    calibrate_mechanical,
    curve_targets,
    mechanical_bounds,
)
from wheelloader.cli import app
from wheelloader.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
ORE = ROOT / "examples" / "materials" / "ore.yaml"
CALIBRATED = ROOT / "examples" / "materials" / "ore-calibrated.yaml"
TRUTH = {"bucket_restitution": 0.5, "bucket_static_friction": 0.45, "bucket_rolling_friction": 0.12}
DURATION = 4.0
CALLS = {"n": 0}


def amplitudes(p: dict) -> tuple[float, float, float]:
    """Lift, tilt and shovel-force amplitudes [N] of the stand-in (linear in the factors)."""
    mu, e, rr = p["bucket_static_friction"], p["bucket_restitution"], p["bucket_rolling_friction"]
    lift = 400e3 * (1.0 + 0.6 * mu + 0.04 * e + 0.3 * rr)
    tilt = 200e3 * (1.0 + 0.2 * mu + 0.02 * e + 0.9 * rr)
    shovel = 100e3 * (1.0 + 0.8 * mu + 0.02 * e + 0.2 * rr)
    return lift, tilt, shovel


def standin(params: dict) -> dict:
    """Half-sine curves F(t) = A sin(pi t / T) sampled every 0.02 s (peak A, mean 2A/pi)."""
    from wheelloader.calibration.curves import curve_features

    CALLS["n"] += 1
    a_lift, a_tilt, a_shovel = amplitudes(params)
    t = np.arange(0.0, DURATION + 1e-9, 0.02)
    s = np.sin(math.pi * t / DURATION)
    feats = curve_features(t, a_lift * s, a_tilt * s, window=float(params.get("window", 0.1)))
    return {
        "peak_shovel_force_N": a_shovel,
        "peak_lift_force_N": a_lift,
        "peak_tilt_force_N": a_tilt,
        **feats,
        "curve_time_s": t,
        "curve_lift_force_N": a_lift * s,
        "curve_tilt_force_N": a_tilt * s,
        "curve_shovel_force_N": a_shovel * s,
    }


def write_repeats(folder: Path, offsets: list[float]) -> list[Path]:
    """Repeats of the stand-in's curves at TRUTH, each scaled by (1 + offset)."""
    from wheelloader.bucket import load_class
    from wheelloader.shovel import PassSpec, standard_pass

    machine = load_class("5t")
    t = np.arange(0.0, DURATION + 1e-9, 0.02)
    at = standard_pass(machine, PassSpec()).at(t)
    a_lift, a_tilt, _ = amplitudes(TRUTH)
    s = np.sin(math.pi * t / DURATION)
    paths = []
    folder.mkdir(parents=True, exist_ok=True)
    for k, off in enumerate(offsets):
        p = folder / f"repeat{k}.csv"
        with p.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(
                ["time_s", "travel_m", "lift_stroke_m", "tilt_stroke_m", "lift_force_N", "tilt_force_N"]
            )
            for i in range(t.size):
                w.writerow(
                    [
                        f"{t[i]:.6f}",
                        f"{at['travel'][i]:.6f}",
                        f"{at['lift_stroke'][i]:.6f}",
                        f"{at['tilt_stroke'][i]:.6f}",
                        f"{(1 + off) * a_lift * s[i]:.4f}",
                        f"{(1 + off) * a_tilt * s[i]:.4f}",
                    ]
                )
        paths.append(p)
    return paths


@pytest.fixture(scope="module")
def curves(tmp_path_factory):
    from wheelloader.bucket import load_class

    folder = tmp_path_factory.mktemp("curves")
    return read_curves(write_repeats(folder, [-0.02, -0.01, 0.0, 0.01, 0.02]), load_class("5t"))


def test_curve_targets_are_the_mean_features_with_the_repeat_spread(curves) -> None:
    values, tol = curve_targets(curves)
    a_lift, a_tilt, _ = amplitudes(TRUTH)
    # the mean of offsets symmetric about 0 is the truth; the smoothed half-sine peak is
    # A sinc-averaged over the 0.1 s window: A (1 - (pi w / T)^2 / 24) to second order
    w = 0.1
    assert values["lift_peak_N"] == pytest.approx(a_lift * (1 - (math.pi * w / DURATION) ** 2 / 24), rel=1e-4)
    assert values["tilt_mean_N"] == pytest.approx(2 * a_tilt / math.pi, rel=2e-3)
    # spread: sample std of the offsets times the peak; tolerance max(2 s / sqrt(5), 2 %)
    s = np.std([-0.02, -0.01, 0.0, 0.01, 0.02], ddof=1) * values["lift_peak_N"]
    assert tol["lift_peak_N"] == pytest.approx(
        max(2 * s / math.sqrt(5), 0.02 * values["lift_peak_N"]), rel=1e-3
    )
    assert set(values) == set(CURVE_TARGETS)


def test_factorial_is_the_paper_27_runs_and_picks_the_closest(curves, tmp_path) -> None:
    material = load_bulk_material(ORE)
    s = calibrate_mechanical(
        material, "5t", curves=curves, method="factorial", out_dir=tmp_path, progress=False, simulator=standin
    )
    assert s["dem_runs"] == 27
    values, tol = curve_targets(curves)
    # the winner by brute force over the 3^3 grid, computed here from the closed form
    levels = {f: np.linspace(lo, hi, 3) for f, (lo, hi) in MECHANICAL_BOUNDS.items()}
    best, best_m = None, math.inf
    for combo in itertools.product(*levels.values()):
        p = dict(zip(levels, combo, strict=True))
        feats = standin(p)
        m = max(abs(feats[k] - values[k]) / tol[k] for k in CURVE_TARGETS)
        if m < best_m:
            best, best_m = p, m
    for f in MECHANICAL_BOUNDS:
        assert s["params"][f] == pytest.approx(best[f])
    files = s["files"]
    for key in ("material", "runs_csv", "match_plot", "consistent_set_plot", "summary"):
        assert Path(files[key]).is_file(), key
    cal = load_bulk_material(files["material"])
    assert cal.bucket.static_friction == pytest.approx(best["bucket_static_friction"])
    assert cal.bucket_calibrated.method == "factorial" and cal.bucket_calibrated.dem_runs == 27
    # the particle-particle coefficients are untouched
    assert cal.interaction == material.interaction


def test_bayes_hits_the_curves_and_resumes_from_its_store(curves, tmp_path) -> None:
    material = load_bulk_material(ORE)
    kw = dict(
        curves=curves,
        method="bayes",
        budget=12,
        out_dir=tmp_path,
        progress=False,
        simulator=standin,
        truth=TRUTH,
    )
    s = calibrate_mechanical(material, "5t", **kw)
    assert s["dem_runs"] <= 13
    values, tol = curve_targets(curves)
    for k in ("lift_peak_N", "tilt_peak_N"):
        assert abs(s["simulated"][k] - values[k]) <= 1.5 * tol[k]
    assert s["contains_truth"]
    assert s["match"]["lift_rms_N"] < 0.03 * values["lift_peak_N"]
    n = CALLS["n"]
    again = calibrate_mechanical(material, "5t", **kw)
    assert CALLS["n"] == n  # every run comes from the store
    assert again["params"] == s["params"]


def test_shovel_force_target_fixes_friction_not_restitution(tmp_path) -> None:
    material = load_bulk_material(ORE)
    s = calibrate_mechanical(
        material,
        "5t",
        shovel_force=160e3,
        method="bayes",
        budget=12,
        out_dir=tmp_path,
        progress=False,
        simulator=standin,
    )
    # the stand-in hits 160 kN where 0.8 mu + 0.02 e + 0.2 rr = 0.6
    p = s["params"]
    lhs = (
        0.8 * p["bucket_static_friction"]
        + 0.02 * p["bucket_restitution"]
        + 0.2 * p["bucket_rolling_friction"]
    )
    assert lhs == pytest.approx(0.6, abs=0.03 * 1.6 / 1.0)
    # restitution barely acts: the consistent set spans most of its range
    lo, hi = s["consistent_ranges"]["bucket_restitution"]
    assert hi - lo > 0.5 * (0.8 - 0.2)


def test_static_calibration_refuses_bucket_factors() -> None:
    data = load_bulk_material(ORE).model_dump()
    data["calibration"]["bounds"]["bucket_static_friction"] = (0.2, 1.0)
    from wheelloader.calibration.material import BulkMaterial
    from wheelloader.config import validate_mapping

    with pytest.raises(InputError, match="calibrate mechanical"):
        validate_mapping(BulkMaterial, data)


def test_particle_factors_come_from_the_static_consistent_set() -> None:
    cal = load_bulk_material(CALIBRATED)
    box = mechanical_bounds(cal, particle_factors=["static_friction"])
    assert box["static_friction"] == tuple(cal.calibrated.consistent_ranges["static_friction"])
    with pytest.raises(InputError, match="calibrate bulk"):
        mechanical_bounds(load_bulk_material(ORE), particle_factors=["static_friction"])
    with pytest.raises(InputError, match="--particle-factor"):
        mechanical_bounds(cal, particle_factors=["shear_modulus"])


def test_bad_requests_are_refused_before_any_run(curves, tmp_path) -> None:
    material = load_bulk_material(ORE)
    n = CALLS["n"]
    with pytest.raises(InputError, match="exactly one"):
        calibrate_mechanical(material, "5t", out_dir=tmp_path, simulator=standin)
    with pytest.raises(InputError, match="exactly one"):
        calibrate_mechanical(
            material, "5t", curves=curves, shovel_force=1e5, out_dir=tmp_path, simulator=standin
        )
    with pytest.raises(InputError, match="--method"):
        calibrate_mechanical(
            material, "5t", shovel_force=1e5, method="grid", out_dir=tmp_path, simulator=standin
        )
    with pytest.raises(InputError, match="class"):
        calibrate_mechanical(material, "6t", shovel_force=1e5, out_dir=tmp_path, simulator=standin)
    with pytest.raises(InputError, match="--budget"):
        calibrate_mechanical(
            material, "5t", shovel_force=1e5, method="factorial", budget=9, out_dir=tmp_path,
            simulator=standin,
        )
    with pytest.raises(InputError, match="--workers"):
        calibrate_mechanical(material, "5t", shovel_force=1e5, workers=0, out_dir=tmp_path, simulator=standin)
    assert CALLS["n"] == n  # refused before any simulator run


runner = CliRunner()


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--class", "6t", "--shovel-force-kn", "160"], "class"),
        (["--class", "5t"], "exactly one"),
        (["--class", "5t", "--shovel-force-kn", "160", "--method", "grid"], "--method"),
        (["--class", "5t", "--shovel-force-kn", "-3"], "--shovel-force"),
        (["--class", "5t", "--shovel-force-kn", "160", "--scale", "0.5"], "--scale"),
    ],
)
def test_cli_bad_input_exits_2(args, needle, tmp_path) -> None:
    r = runner.invoke(app, ["calibrate", "mechanical", str(ORE), *args, "--out", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    assert needle in r.output
    assert "Traceback" not in r.output


def test_cli_measured_file_missing_column_names_file(tmp_path) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text(
        "time_s,travel_m,lift_stroke_m,tilt_stroke_m,lift_force_N\n0,0,0.1,0.1,1\n0.1,0,0.1,0.1,1\n"
        "0.2,0,0.1,0.1,1\n"
    )
    r = runner.invoke(
        app,
        [
            "calibrate",
            "mechanical",
            str(ORE),
            "--class",
            "5t",
            "--measured",
            str(bad),
            "--out",
            str(tmp_path / "o"),
        ],
    )
    assert r.exit_code == 2, r.output
    assert "bad.csv" in r.output and "tilt" in r.output


def rolling_standin(params: dict) -> dict:
    """:func:`standin` with a shovel force that also rises with the particle rolling friction."""
    out = standin(params)
    out["peak_shovel_force_N"] *= 1.0 + 2.0 * (float(params["rolling_friction"]) - 0.1)
    return out


@pytest.fixture(scope="module")
def statically_calibrated(tmp_path_factory) -> Path:
    """The bundled ore calibrated to a 38 deg repose angle on the analytic repose surface."""
    import calib_standins as standins

    from wheelloader.calibration.calibrate import calibrate
    from wheelloader.calibration.workflow import write_calibration_outputs

    cfg = load_bulk_material(ORE)
    result = calibrate(
        standins.repose_standin,
        {"repose_angle_deg": 38.0},
        method="bayes",
        bounds=cfg.calibration.bounds,
        budget=10,
        tolerances={"repose_angle_deg": 1.0},
        seed=1,
        progress=False,
    )
    out = tmp_path_factory.mktemp("static")
    return Path(write_calibration_outputs(cfg, result, out)["material"])


def test_static_record_keeps_its_runs_bounds_and_tolerances(statically_calibrated) -> None:
    import calib_standins as standins

    rec = load_bulk_material(statically_calibrated).calibrated
    assert rec.tolerances == {"repose_angle_deg": 1.0}
    assert rec.bounds["rolling_friction"] == (0.02, 0.4)
    assert len(rec.runs) == rec.dem_runs >= 8
    for run in rec.runs:  # every recorded output is what the simulator gave at that point
        assert run["repose_angle_deg"] == pytest.approx(standins.repose_standin(run)["repose_angle_deg"])


def test_particle_factor_is_held_to_the_joint_repose_consistent_set(statically_calibrated, tmp_path) -> None:
    """Truth: the analytic repose surface. The marginal range of the rolling friction spans the
    whole box, but with static friction and restitution fixed only a narrow band of it gives
    38 deg; the calibration must land in that band and fit the force with the bucket friction."""
    import calib_standins as standins

    cal = load_bulk_material(statically_calibrated)
    fixed = {k: cal.factor_values()[k] for k in ("restitution", "static_friction")}

    def repose(mu_r: float) -> float:
        return standins.repose_standin({**fixed, "rolling_friction": mu_r})["repose_angle_deg"]

    s = calibrate_mechanical(
        cal,
        "5t",
        shovel_force=160e3,
        method="bayes",
        budget=16,
        particle_factors=["rolling_friction"],
        out_dir=tmp_path,
        progress=False,
        simulator=rolling_standin,
    )
    p = s["params"]
    assert s["targets"]["repose_angle_deg"] == pytest.approx(cal.calibrated.targets["repose_angle_deg"])
    assert abs(repose(p["rolling_friction"]) - 38.0) < 1.5  # tolerance 1 deg + the surrogate's error
    force = rolling_standin({**p, "window": 0.1})["peak_shovel_force_N"]
    assert force == pytest.approx(160e3, rel=0.03)
    # the joint set is a band of the rolling friction, far narrower than its marginal range
    lo, hi = s["consistent_ranges"]["rolling_friction"]
    marginal = cal.calibrated.consistent_ranges["rolling_friction"]
    assert hi - lo < 0.5 * (marginal[1] - marginal[0])
    assert all(abs(repose(m) - 38.0) < 2.0 for m in (lo, hi))


def test_particle_factor_needs_the_static_runs(tmp_path) -> None:
    cal = load_bulk_material(CALIBRATED)
    old = cal.model_copy(update={"calibrated": cal.calibrated.model_copy(update={"runs": []})})
    with pytest.raises(InputError, match="calibrated.runs"):
        calibrate_mechanical(
            old, "5t", shovel_force=1e5, particle_factors=["rolling_friction"], out_dir=tmp_path,
            progress=False, simulator=rolling_standin,
        )


def test_run_settings_stay_out_of_the_job_input(monkeypatch) -> None:
    from wheelloader.calibration import mechanical

    seen = {}
    monkeypatch.setattr(mechanical, "shovel_simulation", lambda params: seen.update(params) or {"x": 1.0})
    runner = mechanical.ShovelRunner("/tmp/piles", 2)
    assert runner({"machine": "5t"}) == {"x": 1.0}
    assert seen == {"machine": "5t", "pile_cache": "/tmp/piles", "threads": 2}
    from wheelloader.bucket import load_class
    from wheelloader.shovel import default_pile_spec

    material = load_bulk_material(ORE)
    spec = default_pile_spec(load_class("5t"), material, scale=5.0)
    job = mechanical._job_input(material, "5t", spec, None, 0.1)
    assert not {"pile_cache", "threads"} & set(job)
