"""How often does the twin experiment's 0.5 deg replay check pass at a given seed scatter?

The DEM twin test (tests/calibration/test_calib_twin_dem.py) hands one simulated angle to the
Bayesian calibrator and simulates the result again with another seed. Both the "measured"
angle and the replay carry the seed-to-seed scatter sigma of one evaluation, so whether a
0.5 deg gate is a fair test depends on sigma. This script runs the same calibrator
(`calibrate(..., method="bayes", budget=16, tolerance 0.5 deg)`) many times on a cheap
synthetic repose response with Gaussian seed noise and counts the passes::

    python benchmarks/twin_replay_mc.py --sigma 0.23 --trials 60 [--no-floor] [--json]

The response is smooth and spans the same range as the slice test over the calibration box
of ``soft_spheres.yaml`` (about 47-63 deg: static friction dominant, rolling friction
second, restitution weak). Each trial draws a new target, calibrates with its own seed and
replays with another; noise is a deterministic function of (parameters, seed) so a re-run
of the same point with the same seed returns the same value, as in the DEM.
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile

import numpy as np

from wheelloader.calibration.calibrate import calibrate

TRUTH = {"restitution": 0.5, "static_friction": 0.6, "rolling_friction": 0.15}
BOUNDS = {"restitution": (0.2, 0.8), "static_friction": (0.2, 1.0), "rolling_friction": (0.02, 0.4)}


def mean_angle(p: dict) -> float:
    """Synthetic mean repose angle [deg] (shape only: friction-dominated, monotonic)."""
    return (
        47.0
        + 10.0 * math.sqrt((p["static_friction"] - 0.2) / 0.8)
        + 6.0 * (p["rolling_friction"] - 0.02) / 0.38
        - (p["restitution"] - 0.2) / 0.6
    )


class NoisyResponse:
    """Picklable simulator: mean_angle + sigma x N(0, 1), the draw fixed by (parameters, seed)."""

    def __init__(self, sigma: float) -> None:
        self.sigma = float(sigma)

    def value(self, p: dict, seed: int) -> float:
        key = [int(round(p[f] * 1e9)) for f in ("restitution", "static_friction", "rolling_friction")]
        rng = np.random.default_rng([*key, int(seed)])
        return mean_angle(p) + self.sigma * float(rng.normal())

    def __call__(self, params: dict) -> dict:
        return {"repose_angle_deg": self.value(params, int(params["seed"]))}


def run(sigma: float, trials: int, floor: bool) -> dict:
    sim = NoisyResponse(sigma)
    errors, runs, inside = [], [], 0
    for t in range(trials):
        target = sim.value(TRUTH, 10_000 + t)
        res = calibrate(
            sim, {"repose_angle_deg": target}, method="bayes", bounds=BOUNDS, budget=16,
            tolerances={"repose_angle_deg": 0.5}, seed=t, store=tempfile.mkdtemp(), workers=1,
            progress=False, seed_scatter={"repose_angle_deg": sigma} if floor else None,
        )
        errors.append(sim.value(res.params, 20_000 + t) - target)
        runs.append(res.dem_runs)
        inside += bool(res.contains(TRUTH))
    err = np.abs(np.array(errors))
    return {
        "sigma_deg": sigma, "trials": trials, "gp_noise_floor": floor,
        "p_replay_within_0_5_deg": float(np.mean(err <= 0.5)),
        "rms_replay_error_deg": float(np.sqrt(np.mean(err**2))),
        "runs_mean": float(np.mean(runs)), "runs_max": int(np.max(runs)),
        "truth_in_set": inside / trials,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sigma", type=float, default=0.23, help="seed scatter of one evaluation [deg]")
    ap.add_argument("--trials", type=int, default=60)
    ap.add_argument("--no-floor", action="store_true", help="do not give the scatter to the GP")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    out = run(a.sigma, a.trials, not a.no_floor)
    print(json.dumps(out, indent=None if a.json else 2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
