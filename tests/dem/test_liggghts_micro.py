"""Our contact kernels step by step against LIGGGHTS 3.8 on three-sphere impacts.

Truth: ``tests/data/liggghts/micro_impacts.npz``, LIGGGHTS-PUBLIC 3.8.0 runs of
``benchmarks/liggghts_micro/in.micro`` (made by ``benchmarks/make_liggghts_micro_reference.py``):
sphere 1 hits the floor obliquely while spinning about (0, 5, 1) rad/s (part of the spin is
torsion about the contact normal); spheres 2 and 3 collide obliquely, both spinning.
Hertz-Mindlin with history, e = 0.5, mu_s = 0.5, ``cdt`` rolling friction 0.1 and 0; every
one of the 400 steps is compared. This pins down the conventions a bulk comparison cannot
separate: the torsion part of the CDT torque, the contact point of a wall (middle of the
overlap), the unclipped damped normal force that ends each contact.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wheelloader import dem

DATA = Path(__file__).resolve().parents[1] / "data" / "liggghts" / "micro_impacts.npz"
POSITIONS = np.array([[0.0, 0.0, 0.0052], [0.05, 0.0, 0.05], [0.0605, 0.002, 0.0502]])
VELOCITIES = np.array([[0.3, 0.0, -0.5], [0.5, 0.1, 0.0], [-0.4, -0.05, 0.02]])
SPINS = np.array([[0.0, 5.0, 1.0], [3.0, -2.0, 1.0], [-1.0, 4.0, 0.5]])


def _replay(rolling_friction: float, steps: int) -> np.ndarray:
    """Our states (steps + 1, 3, 9): x, v, w of the three spheres after every step [SI]."""
    glass = dem.Material("settle", density=2500.0, poisson_ratio=0.3, youngs_modulus=5e6)
    sim = dem.Simulation(dem.Box((-0.11, -0.11, -0.01), (0.11, 0.11, 0.3)), gravity=(0, 0, -9.81), dt=1e-5,
                         threads=1, overlap_tolerance=0.5)
    sim.set_interaction(glass, glass, dem.Interaction(0.5, 0.5, rolling_friction=rolling_friction,
                                                      rolling_model="cdt"))
    sim.add_spheres(POSITIONS, 0.005, glass, velocities=VELOCITIES, angular_velocities=SPINS)
    sim.add_plane((0, 0, 0), (0, 0, 1), glass, name="floor")
    out = [np.hstack([sim.spheres.positions, sim.spheres.velocities, sim.spheres.angular_velocities])]
    for _ in range(steps):
        sim.step(1)
        out.append(np.hstack([sim.spheres.positions, sim.spheres.velocities, sim.spheres.angular_velocities]))
    return np.array(out)


@pytest.mark.parametrize("tag", ["cdt", "nr"])
def test_impacts_follow_liggghts_step_by_step(tag: str) -> None:
    ref = np.load(DATA)
    assert "3.8" in str(ref["version"])
    lig = ref[f"states_{tag}"]
    mu_r = float(ref["rolling_friction"][list(ref["tags"]).index(tag)])
    ours = _replay(mu_r, lig.shape[0] - 1)
    # both contacts happen: sphere 1 bounces (v_z changes sign), spheres 2 and 3 exchange momentum
    assert lig[0, 0, 5] < 0 < lig[-1, 0, 5]
    assert abs(lig[-1, 1, 3] - lig[0, 1, 3]) > 0.1
    # the same arithmetic: positions to 1e-14 m, velocities to 1e-12 m/s, spins to 1e-11 rad/s
    # (max spin ~60 rad/s) -- round-off -- over the whole run
    np.testing.assert_allclose(ours[:, :, :3], lig[:, :, :3], rtol=0, atol=1e-14)
    np.testing.assert_allclose(ours[:, :, 3:6], lig[:, :, 3:6], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ours[:, :, 6:], lig[:, :, 6:], rtol=0, atol=1e-11)
