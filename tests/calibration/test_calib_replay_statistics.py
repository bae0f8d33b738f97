"""The twin experiment's replay check, statistically: how often does a calibrated material
reproduce the "measured" angle within 0.5 deg under another seed, at a given seed scatter?

Truth: an analytic repose surface (calib_standins) with independent Gaussian seed noise per
(point, seed), so the answer is known exactly. Both the target and the replay carry the noise,
so their difference scatters by at least sqrt(2) x sigma whatever the calibrator does; the
calibrator adds its own error. At the DEM slice test's scatter (0.23 deg,
docs/validation-calibration.md 5.1b) the Bayesian calibrator with the GP noise floor and its
verification run at the GP inversion passes 0.5 deg in 92-98 % of 60 trials
(benchmarks/twin_replay_mc.py on a DEM-like surface); here 20 trials on the stand-in.
"""

from __future__ import annotations

from pathlib import Path

import calib_standins as standins
import numpy as np

from wheelloader.calibration.calibrate import calibrate
from wheelloader.calibration.surrogates import GPSurrogate

TRUTH = {"restitution": 0.45, "static_friction": 0.55, "rolling_friction": 0.15}
SIGMA = 0.23


def _angle(params: dict, seed: int) -> float:
    return standins.noisy_repose_standin({**params, "noise_deg": SIGMA, "seed": seed})["repose_angle_deg"]


def test_replay_within_half_a_degree_in_most_realizations(tmp_path: Path) -> None:
    errors, runs, inside = [], [], 0
    trials = 20
    for t in range(trials):
        target = _angle(TRUTH, 1000 + t)
        r = calibrate(standins.noisy_repose_standin, {"repose_angle_deg": target}, method="bayes",
                      budget=16, fixed_params={"noise_deg": SIGMA}, seed=t, store=tmp_path / str(t),
                      progress=False, seed_scatter={"repose_angle_deg": SIGMA})
        errors.append(_angle(r.params, 2000 + t) - target)
        runs.append(r.dem_runs)
        inside += bool(r.contains(TRUTH))
    err = np.abs(errors)
    # measured: 19 of 20 within 0.5 deg, RMS 0.255 deg (without the noise floor: 17 of 20, RMS
    # 0.328). The RMS cannot go below about sigma (the replay's own draw plus the target's,
    # partly averaged out by the GP): 0.30 leaves room for round-off, not for a worse method
    assert np.mean(err <= 0.5) >= 0.9, np.round(errors, 3)
    assert np.sqrt(np.mean(err**2)) <= 0.30, np.round(errors, 3)
    assert max(runs) <= 16 and inside == trials


def test_gp_noise_floor_keeps_the_fitted_scatter_honest() -> None:
    rng = np.random.default_rng(3)
    lo, hi = np.array([0.2, 0.2, 0.02]), np.array([0.8, 1.0, 0.4])
    x = lo + (hi - lo) * rng.random((10, 3))
    names = ("restitution", "static_friction", "rolling_friction")
    y = np.array([standins.noisy_repose_standin({**dict(zip(names, row, strict=True)), "noise_deg": 0.35,
                                                 "seed": 5})["repose_angle_deg"] for row in x])
    free = GPSurrogate(lo, hi, seed=0).fit(x, y)
    floored = GPSurrogate(lo, hi, seed=0, noise_floor=0.35).fit(x, y)
    assert floored.noise_std >= 0.35 * np.sqrt(0.5) - 1e-9
    # with the floor the GP no longer passes through every noisy run
    mu_free, _ = free.predict(x)
    mu_floor, _ = floored.predict(x)
    assert np.sqrt(np.mean((mu_floor - y) ** 2)) > np.sqrt(np.mean((mu_free - y) ** 2))


def test_explore_runs_refine_the_set_within_the_budget(tmp_path: Path) -> None:
    target = _angle(TRUTH, 1000)
    common = dict(method="bayes", fixed_params={"noise_deg": SIGMA}, seed=0, progress=False,
                  seed_scatter={"repose_angle_deg": SIGMA})
    plain = calibrate(standins.noisy_repose_standin, {"repose_angle_deg": target}, budget=16,
                      store=tmp_path / "a", **common)
    refined = calibrate(standins.noisy_repose_standin, {"repose_angle_deg": target}, budget=16,
                        store=tmp_path / "b", explore_runs=4, **common)
    capped = calibrate(standins.noisy_repose_standin, {"repose_angle_deg": target}, budget=plain.dem_runs + 1,
                       store=tmp_path / "c", explore_runs=10, **common)
    assert (refined.runs["phase"] == "explore").sum() == 4 and refined.dem_runs == plain.dem_runs + 4
    assert capped.dem_runs == plain.dem_runs + 1  # the budget caps the exploration
    # same calibration up to the exploration; the truth stays inside the refined set
    assert refined.params == plain.params and refined.contains(TRUTH)
    # the exploration runs sit near the boundary of the tolerance band: |angle - target| within
    # a few tolerances, not in the far corners of the box (the surface spans ~30 deg)
    explore = refined.runs[refined.runs["phase"] == "explore"]
    assert np.all(np.abs(explore["repose_angle_deg"] - target) < 4.0), explore["repose_angle_deg"].tolist()
