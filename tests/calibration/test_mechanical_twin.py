"""Twin experiment of the mechanical calibration: known particle-bucket coefficients, noisy
repeats of the cylinder-force curves, a blind calibration, and the replay.

The truth pass (5 t class, the standard S1 pass in the default pile at s = 6) is simulated
with known bucket coefficients. Five "measured" repeats are made of it the way a machine's
repeats differ: each repeat's forces scaled by a factor N(1, 0.03) (operator and pile
variation from pass to pass) plus white noise of 5 % of the peak on every sample (sensor
noise); its strokes and travel are the truth's. The Bayesian calibrator (12 DEM runs) fits
the three bucket coefficients from them, blind. Asserted, on two seed sets (noise seed,
design seed):

* replay: the calibrated run's peak lift- and tilt-cylinder forces within 3 % of the
  noise-free truth's (the check the paper's calibration is for);
* the true coefficients lie inside the reported consistent set.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

pytestmark = [pytest.mark.slow, pytest.mark.validation]

TRUTH = {"bucket_restitution": 0.45, "bucket_static_friction": 0.35, "bucket_rolling_friction": 0.08}
SCALE = 6.0
REPEATS = 5


@pytest.fixture(scope="module")
def truth_pass(tmp_path_factory):
    from wheelloader.bucket import load_class
    from wheelloader.calibration.material import load_bulk_material
    from wheelloader.calibration.mechanical import shovel_simulation
    from wheelloader.shovel import default_pile_spec

    root = tmp_path_factory.mktemp("mech_twin")
    material = load_bulk_material(Path(__file__).parents[2] / "examples" / "materials" / "ore.yaml")
    machine = load_class("5t")
    spec = default_pile_spec(machine, material, scale=SCALE)
    params = {
        "material": material.model_dump(mode="json", exclude={"description"}),
        "machine": "5t",
        "pile": spec.model_dump(mode="json"),
        "pile_cache": str(root / "piles"),
        "trajectory": None,
        "window": 0.1,
        **TRUTH,
    }
    truth = shovel_simulation(params)
    return root, material, machine, truth


def _write_repeats(root: Path, machine, truth: dict, seed: int) -> list[Path]:
    """Five noisy repeats of the truth's cylinder forces on its strokes and travel."""
    rng = np.random.default_rng(seed)
    t = np.asarray(truth["curve_time_s"])
    at = {k: np.asarray(truth[f"curve_{k}_m"]) for k in ("travel", "lift_stroke", "tilt_stroke")}
    lift, tilt = np.asarray(truth["curve_lift_force_N"]), np.asarray(truth["curve_tilt_force_N"])
    paths = []
    for k in range(REPEATS):
        scale = rng.normal(1.0, 0.03)
        noisy_lift = scale * lift + rng.normal(0.0, 0.05 * np.abs(lift).max(), t.size)
        noisy_tilt = scale * tilt + rng.normal(0.0, 0.05 * np.abs(tilt).max(), t.size)
        path = root / f"seed{seed}" / f"repeat{k + 1}.csv"
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="") as fh:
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
                        f"{noisy_lift[i]:.3f}",
                        f"{noisy_tilt[i]:.3f}",
                    ]
                )
        paths.append(path)
    return paths


@pytest.mark.parametrize("noise_seed,design_seed", [(1, 0), (2, 1)])
def test_mechanical_twin(truth_pass, noise_seed, design_seed):
    from wheelloader.calibration.curves import read_curves
    from wheelloader.calibration.mechanical import calibrate_mechanical

    root, material, machine, truth = truth_pass
    curves = read_curves(_write_repeats(root, machine, truth, noise_seed), machine)
    assert curves.repeats == REPEATS
    out = root / f"calib{noise_seed}"
    summary = calibrate_mechanical(
        material,
        "5t",
        curves=curves,
        method="bayes",
        budget=12,
        scale=SCALE,
        out_dir=out,
        pile_cache=root / "piles",
        seed=design_seed,
        progress=False,
        truth=TRUTH,
    )
    assert summary["dem_runs"] <= 12 + 1
    sim = summary["simulated"]
    for cyl in ("lift", "tilt"):
        err = sim[f"{cyl}_peak_N"] / truth[f"{cyl}_peak_N"] - 1.0
        assert abs(err) < 0.03, f"{cyl} peak {err:+.2%} off the truth"
    assert summary["contains_truth"], (summary["params"], summary["consistent_ranges"])
    # the bucket coefficients reach the DEM: the runs' peaks differ (bucket friction 0.2 against
    # 1.0 moves the 5 t peak lift force by ~15 % at s = 6)
    import pandas as pd

    runs = pd.read_csv(summary["files"]["runs_csv"])
    assert runs["lift_peak_N"].max() / runs["lift_peak_N"].min() - 1.0 > 0.05
    # the calibrated YAML reads back with its bucket section
    from wheelloader.calibration.material import load_bulk_material

    cal = load_bulk_material(summary["files"]["material"])
    assert cal.bucket is not None and cal.bucket_calibrated is not None
    assert cal.bucket.static_friction == pytest.approx(summary["params"]["bucket_static_friction"])
