"""Twin experiment on the DEM engine, slow.

Truth: a repose angle simulated with known (restitution, static friction, rolling friction);
only that angle is handed to the Bayesian calibrator (budget 16 DEM runs). The calibrated
material must reproduce the angle within 0.5 deg when simulated with another seed, and the
known parameters must lie inside the reported consistent set.

The repose test is the low-noise slice geometry ``slice_pedestal_pour`` (a ridge poured onto a
raised strip in a slice periodic along the ridge; the fixed-base angle of the retained ridge,
see ``repose_slice``), here with a 12-diameter period (6000 spheres poured). Its
seed-to-seed scatter is 0.23 deg (8 seeds; 0.35 deg at the 6-diameter period the test used
before, docs/validation-calibration.md 5.1b). The replay differs from the target by the
calibration's own error plus the scatter of two evaluations, so the scatter decides whether a
0.5 deg gate is fair: a Monte-Carlo of this calibrator on a synthetic response with the same
scatter (docs/validation-calibration.md 5.2) passes 0.5 deg in 92-98 % of 60 trials at 0.23 deg
(with the verification run at the GP inversion), 67-75 % at 0.35 deg. Four refinement
runs (`explore_runs=4`) make the consistent set reliable enough to contain the truth (5.2).
Every DEM run uses one thread (``threads=1``), so the result does not depend on the core
count; the jobs go through the sweep runner with two local processes. The seeds
(100 / 0 / 200) were not tuned.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from wheelloader.calibration.calibrate import calibrate
from wheelloader.calibration.material import load_bulk_material
from wheelloader.calibration.repose import repose_simulation

ROOT = Path(__file__).resolve().parents[2]
SOFT = ROOT / "examples" / "materials" / "soft_spheres.yaml"

TRUTH = {"restitution": 0.5, "static_friction": 0.6, "rolling_friction": 0.15}
TARGET_SEED = 100  # the "measurement"
CALIBRATION_SEED = 0  # every calibration run (and the Latin hypercube)
REPLAY_SEED = 200  # the independent check
# seed-to-seed standard deviation of one slice evaluation at this size (validation-calibration 5.1b)
SLICE_SCATTER_DEG = 0.23


def slice_material():
    """The soft spheres in the slice pour: 6000 spheres poured, 12 d period, 4 s simulated at most."""
    cfg = load_bulk_material(SOFT)
    data = cfg.model_dump()
    data["repose_test"].update(
        method="slice_pedestal_pour", count=6000, slice_length_diameters=12.0, rest_time_s=0.25,
        max_time_s=4.0,
    )
    return type(cfg).model_validate(data)


@pytest.mark.slow
@pytest.mark.validation  # about 10 minutes on 2 cores: in `make validate`, which CI runs after `make test`
def test_twin_experiment_on_the_dem(tmp_path: Path) -> None:
    cfg = slice_material()
    fixed = {"material": cfg.model_dump(mode="json", exclude={"calibrated"}), "threads": 1}
    start = time.perf_counter()
    target = repose_simulation({**fixed, **TRUTH, "seed": TARGET_SEED})["repose_angle_deg"]
    result = calibrate(
        repose_simulation,
        {"repose_angle_deg": target},
        method="bayes",
        bounds=cfg.calibration.bounds,
        budget=16,
        tolerances={"repose_angle_deg": 0.5},
        fixed_params=fixed,
        seed=CALIBRATION_SEED,
        seed_scatter={"repose_angle_deg": SLICE_SCATTER_DEG},
        explore_runs=4,
        store=tmp_path / "store",
        workers=2,
        progress=False,
    )
    replay = repose_simulation({**fixed, **result.params, "seed": REPLAY_SEED})["repose_angle_deg"]
    wall = time.perf_counter() - start
    best = result.simulated["repose_angle_deg"]
    print(
        f"twin: target {target:.3f} deg (seed {TARGET_SEED}); {result.dem_runs} runs, best {best:.3f} at "
        f"{result.params}; replay (seed {REPLAY_SEED}) {replay:.3f} ({replay - target:+.3f}); truth in set "
        f"{result.contains(TRUTH)}; set {result.consistent_fraction:.0%} of the box; wall {wall:.0f} s; "
        f"{result.note}"
    )
    assert result.dem_runs <= 16
    assert result.converged
    assert abs(replay - target) <= 0.5, (replay, target)
    assert result.contains(TRUTH), result.consistent_ranges


def test_slice_methods_reject_bad_sizes() -> None:
    """Bad sizes fail before any DEM work, naming field, value and what is allowed."""
    from wheelloader import dem
    from wheelloader.calibration.repose import repose_angle_test
    from wheelloader.errors import InputError

    mat = dem.Material("soft", density=2500.0, poisson_ratio=0.25, shear_modulus=1e6)
    inter = dem.Interaction(restitution=0.5, static_friction=0.5, rolling_friction=0.1)
    for method in ("slice_pedestal_pour", "slice_pedestal_drain"):
        with pytest.raises(InputError, match="count = 100 .*>= 300 particles"):
            repose_angle_test(mat, inter, radius=0.005, count=100, method=method, progress=False)
        with pytest.raises(InputError, match="slice_length_diameters = 3.0 .*>= 6 particle diameters"):
            repose_angle_test(
                mat, inter, radius=0.005, count=1000, method=method, slice_length_diameters=3.0,
                progress=False,
            )
    with pytest.raises(InputError, match="particle"):
        repose_angle_test(mat, inter, radius=-0.005, count=1000, method="slice_pedestal_pour", progress=False)
