"""Surrogates (BP network, Gaussian process, expected improvement) and the three calibrators.

The simulator here is an analytic stand-in (tests/calibration/calib_standins.py), so the
truth is known exactly; the DEM-based twin experiment is in test_calib_dem.py.
"""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import calib_standins as standins
import numpy as np
import pytest

from wheelloader.calibration.calibrate import DEFAULT_BOUNDS, calibrate, make_targets
from wheelloader.calibration.surrogates import BPNetwork, GPSurrogate, expected_improvement
from wheelloader.errors import InputError

FACTORS = list(DEFAULT_BOUNDS)
LO = np.array([b[0] for b in DEFAULT_BOUNDS.values()])
HI = np.array([b[1] for b in DEFAULT_BOUNDS.values()])


def standin_angle(x: np.ndarray) -> np.ndarray:
    return np.array([standins.repose_standin(dict(zip(FACTORS, row, strict=True)))["repose_angle_deg"]
                     for row in np.atleast_2d(x)])


def test_expected_improvement_matches_monte_carlo() -> None:
    rng = np.random.default_rng(0)
    mu = np.array([30.0, 37.0, 38.2, 45.0, 38.0])
    sd = np.array([2.0, 0.5, 1.5, 4.0, 1e-9])
    target, best = 38.0, 1.2
    draws = mu + sd * rng.standard_normal((400_000, mu.size))
    mc = np.mean(np.maximum(best - np.abs(draws - target), 0.0), axis=0)
    np.testing.assert_allclose(expected_improvement(mu, sd, target, best), mc, atol=2e-3)
    assert expected_improvement(np.array([38.0]), np.array([1e-12]), 38.0, 1.2)[0] == pytest.approx(1.2)


def test_bp_network_cross_validated_error_and_inversion() -> None:
    axes = [np.linspace(a, b, 4) for a, b in zip(LO, HI, strict=True)]
    x = np.array(list(itertools.product(*axes)))
    y = standin_angle(x)
    net = BPNetwork(seed=0).fit(x, y, LO, HI)
    cv = net.cross_validate(x, y, folds=5)
    assert cv["rmse"] < 0.6  # deg, on a 20-40 deg response: the smooth surface is learnt
    sols, preds = net.invert(38.0, LO, HI, n_starts=8, seed=0)
    assert abs(preds[0] - 38.0) < 0.01
    assert abs(standin_angle(sols[0])[0] - 38.0) < 0.6  # the true response at the inverted point
    assert np.all(sols >= LO - 1e-12) and np.all(sols <= HI + 1e-12)


def test_gp_interpolates_and_knows_where_it_is_uncertain() -> None:
    x = np.linspace(0.0, 1.0, 9)[:, None]
    y = np.sin(2 * np.pi * x[:, 0])
    gp = GPSurrogate(np.array([0.0]), np.array([2.0])).fit(x, y)
    mu, sd = gp.predict(np.array([[0.3], [0.55], [1.9]]))
    np.testing.assert_allclose(mu[:2], np.sin(2 * np.pi * np.array([0.3, 0.55])), atol=0.03)
    assert sd[2] > 10 * sd[0]  # far from the data the GP says so


def test_grid_method_picks_the_closest_of_the_64_runs(tmp_path: Path) -> None:
    r = calibrate(standins.repose_standin, {"repose_angle_deg": 38.0}, method="grid", store=tmp_path,
                  progress=False)
    assert r.dem_runs == 64
    axes = [np.linspace(a, b, 4) for a, b in zip(LO, HI, strict=True)]
    grid = np.array(list(itertools.product(*axes)))
    brute = grid[np.argmin(np.abs(standin_angle(grid) - 38.0))]
    np.testing.assert_allclose([r.params[f] for f in FACTORS], brute)
    assert r.simulated["repose_angle_deg"] == pytest.approx(standin_angle(brute)[0])
    assert "cannot identify 3 parameters" in r.note and 0 < r.consistent_fraction < 0.5


def test_bp_method_verifies_its_inversion(tmp_path: Path) -> None:
    r = calibrate(standins.repose_standin, {"repose_angle_deg": 38.0}, method="bp", store=tmp_path,
                  progress=False)
    assert r.dem_runs == 65 and r.converged
    assert abs(r.simulated["repose_angle_deg"] - 38.0) < 0.5
    # the verified value is the true response at the reported parameters
    assert r.simulated["repose_angle_deg"] == pytest.approx(standin_angle([r.params[f] for f in FACTORS])[0])
    assert r.surrogate_error["repose_angle_deg"]["rmse"] < 0.6


@pytest.mark.parametrize("target", [30.0, 38.0, 46.0])
def test_bayes_reaches_half_a_degree_within_16_runs(target: float, tmp_path: Path) -> None:
    r = calibrate(standins.repose_standin, {"repose_angle_deg": target}, method="bayes", budget=16,
                  n_initial=8, store=tmp_path, progress=False, seed=1)
    assert r.converged and r.dem_runs <= 16
    assert abs(standin_angle([r.params[f] for f in FACTORS])[0] - target) < 0.5
    assert (r.runs["phase"] == "initial").sum() == 8


def test_twin_experiment_and_a_second_target_narrows_the_set(tmp_path: Path) -> None:
    truth = {"restitution": 0.45, "static_friction": 0.55, "rolling_friction": 0.15}
    measured = standins.repose_standin({**truth, "noise_deg": 0.1, "seed": 7})
    fixed = {"noise_deg": 0.1}
    one = calibrate(standins.repose_standin, {"repose_angle_deg": measured["repose_angle_deg"]},
                    method="bayes",
                    fixed_params=fixed, store=tmp_path / "a", progress=False, seed=2)
    assert one.converged and one.contains(truth)
    replay = standins.repose_standin({**one.params, "noise_deg": 0.1, "seed": 99})  # a different seed
    assert abs(replay["repose_angle_deg"] - measured["repose_angle_deg"]) < 0.5
    two = calibrate(standins.repose_standin,
                    {"repose_angle_deg": measured["repose_angle_deg"],
                     "bulk_density_kg_m3": measured["bulk_density_kg_m3"]},
                    tolerances={"bulk_density_kg_m3": 3.0}, method="bayes", budget=24, fixed_params=fixed,
                    store=tmp_path / "b", progress=False, seed=2)
    assert two.contains(truth)
    assert two.consistent_fraction < 0.7 * one.consistent_fraction


def test_bad_targets_and_factors() -> None:
    for angle in (0.0, 95.0, float("nan")):
        with pytest.raises(InputError, match="repose_angle_deg"):
            make_targets({"repose_angle_deg": angle})
    with pytest.raises(InputError, match="factor = 'youngs'"):
        calibrate(standins.repose_standin, {"repose_angle_deg": 38.0}, bounds={"youngs": (1.0, 2.0)},
                  progress=False)
    with pytest.raises(InputError, match="restitution"):
        calibrate(standins.repose_standin, {"repose_angle_deg": 38.0}, bounds={"restitution": (0.2, 1.3)},
                  progress=False)
    with pytest.raises(InputError, match="method"):
        calibrate(standins.repose_standin, {"repose_angle_deg": 38.0}, method="newton", progress=False)


def test_bp_fast_forward_pass_equals_sklearn_predict() -> None:
    rng = np.random.default_rng(3)
    x = LO + rng.random((40, 3)) * (HI - LO)
    net = BPNetwork(hidden=(6, 5), ensemble=1).fit(x, standin_angle(x), LO, HI)
    u = (x - LO) / (HI - LO)
    ref = net.y_mean + net.y_std * net.models[0].predict(u)
    np.testing.assert_allclose(net.predict(x), ref, rtol=1e-12)


def test_calibrators_are_estimators_giving_what_calibrate_gives(tmp_path: Path) -> None:
    """fit(targets) returns the calibrator; the results are the attributes ending in _; the same
    seed and store give calibrate() the same parameters; a second fit gives a new result."""
    from wheelloader.calibration.calibrate import BayesCalibrator, GridCalibrator

    grid = GridCalibrator(standins.repose_standin, levels=3, store=tmp_path / "g", progress=False)
    assert grid.fit({"repose_angle_deg": 38.0}) is grid
    axes = [np.linspace(a, b, 3) for a, b in zip(LO, HI, strict=True)]
    pts = np.array(list(itertools.product(*axes)))
    brute = pts[np.argmin(np.abs(standin_angle(pts) - 38.0))]
    np.testing.assert_allclose([grid.params_[f] for f in FACTORS], brute)
    assert grid.dem_runs_ == 27 and len(grid.history_) == 27 and grid.result_.params == grid.params_
    first = grid.result_
    grid.fit({"repose_angle_deg": 42.0})
    assert grid.result_ is not first and first.targets[0].value == 38.0
    bayes = BayesCalibrator(standins.repose_standin, budget=12, n_initial=6, seed=1, store=tmp_path / "b",
                            progress=False).fit({"repose_angle_deg": 40.0})
    same = calibrate(standins.repose_standin, {"repose_angle_deg": 40.0}, method="bayes", budget=12,
                     n_initial=6, seed=1, store=tmp_path / "c", progress=False)
    assert bayes.params_ == same.params and bayes.consistent_set_.shape == same.consistent.shape
    with pytest.raises(dataclasses.FrozenInstanceError):
        same.params = {}  # type: ignore[misc]
