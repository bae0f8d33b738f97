"""The twin experiment's replay check, statistically: how often does a calibrated material
reproduce the "measured" angle within 0.5 deg under another seed, at a given seed scatter?

Truth: an analytic repose surface (calib_standins) with independent Gaussian seed noise per
(point, seed), so the answer is known exactly. Both the target and the replay carry the noise:
the replay error is e = c + n, with c = (noise-free angle at the result) - target the
calibrator's own error and n ~ N(0, sigma^2) the replay's fresh draw, independent of c (the
replay seed is never used in the calibration). So E[e^2] = E[c^2] + sigma^2 whatever the
calibrator does. At the DEM slice test's scatter (0.23 deg, docs/validation-calibration.md
5.1b) the Bayesian calibrator with the GP noise floor and its verification run at the GP
inversion passes 0.5 deg in 92-98 % of 60 trials (benchmarks/twin_replay_mc.py on a DEM-like
surface); here 60 trials on the stand-in.

The noise is keyed on the parameters to 1e-9, so any round-off that moves a result redraws
its n: the count of replays within 0.5 deg is a binomial draw at every change of numpy,
scipy or scikit-learn. With 20 trials and a >= 0.9 gate that was a coin flip (true rate
about 0.91 here: 16 of the first 20 passed, 91 of 100; without the noise floor 18 of 20, 90 of
100), so the gates below are derived, not fitted.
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
    errors, own, runs, inside = [], [], [], 0
    trials = 60  # about 1 s each on one idle core
    for t in range(trials):
        target = _angle(TRUTH, 1000 + t)
        r = calibrate(standins.noisy_repose_standin, {"repose_angle_deg": target}, method="bayes",
                      budget=16, fixed_params={"noise_deg": SIGMA}, seed=t, store=tmp_path / str(t),
                      progress=False, seed_scatter={"repose_angle_deg": SIGMA})
        errors.append(_angle(r.params, 2000 + t) - target)
        own.append(standins.repose_standin({k: r.params[k] for k in TRUTH})["repose_angle_deg"] - target)
        runs.append(r.dem_runs)
        inside += bool(r.contains(TRUTH))
    passed = int(np.sum(np.abs(errors) <= 0.5))
    # 1) the replays themselves: with the documented rate p = 0.92, 50 of 60 is the largest gate
    #    with P(Binomial(60, 0.92) < 50) <= 1 % (0.75 %; 1.7 % at p = 0.91, the rate measured
    #    here). A method at 0.75 (the 0.35 deg scatter of the 6 d slice) fails it 91 % of the time;
    #    it cannot tell 0.88-0.92 apart (no verification run, no noise floor), nothing at 60 can.
    assert passed >= 50, (passed, np.round(errors, 3))
    # 2) the calibrator's own error, free of the replay's draw: expected replay RMS
    #    sqrt(sigma^2 + mean c^2) <= sqrt(2) sigma = 0.325 deg, which is what a calibrator gets
    #    that matches one noisy run to the target exactly (c = -its draw, E[c^2] = sigma^2). The
    #    noise floor and the verification run at the GP inversion exist to average the runs'
    #    scatter, so the method must beat it. Measured (100 trials): rms c = 0.19 deg (expected
    #    replay RMS 0.30); resampling those, mean c^2 over 60 trials exceeds sigma^2 in 3 % of
    #    draws. Without the verification run rms c = 0.25 (replay RMS 0.34-0.35): it fails this
    #    gate in about 80 % of 60-trial draws (and fails it here: 0.335); 8 LHS runs only: 1.52.
    #    Without the noise floor (seed_scatter not given) rms c = 0.17 here: not worse on this
    #    stand-in, and it passes (52 of 60, 0.289). Figures: numpy 2.4.6, scipy 1.17.1, sklearn 1.9.1.
    expected_rms = float(np.sqrt(SIGMA**2 + np.mean(np.square(own))))
    assert expected_rms <= np.sqrt(2.0) * SIGMA, (expected_rms, np.round(own, 3))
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
