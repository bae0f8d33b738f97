"""Refactoring guard: three reference cases must give the same bits as the engine they were recorded on.

Truth: the engine's own output before a structural change (a conservation law of a kind:
restructuring code must not change a single floating-point operation). The hashes below
were recorded on commit f38df9a (numba 0.6x, numpy 2.x, x86_64) before the State / walls /
estimator restructuring, and held through it; the wall torque histories changed once since,
on purpose (the walls now also take the rolling-resistance couple of each contact, which
conserves angular momentum): ``EXPECTED`` is re-recorded after that fix and
``EXPECTED_NO_TORQUE`` proves the rest unchanged. Run ``python tests/test_bit_identity.py``
to print the current hashes.

* ``settle``: 2,400 soft spheres falling onto a floor plane between side planes, EDEM
  rolling model, 5,000 steps, on 1 and 2 work chunks (threads);
* ``clumps``: 300 triple-sphere clumps (rigid bodies) with the EPSD rolling model;
* ``mesh``: a plate mesh pushed through a bed on a table motion and a second plate on a
  Python-callable motion, with spheres leaving the box (early returns of the compiled loop);
* ``calibration``: one DEM repose test of the calibration (lifted cylinder, 1,000 spheres).
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from wheelloader import dem

ROOT = Path(__file__).resolve().parents[1]

# recorded on f38df9a (before the restructuring); each value hashes positions, velocities,
# forces and the wall sensor histories of the case
EXPECTED = {
    "settle-1": "8071a0de970196e96f84b7ad",
    "settle-2": "1ff581922d9b12ce1b74c7b2",
    "clumps-1": "9d0c1596770569cf58f1bccb",
    "mesh-1": "fe712444e2483dc5e683d48d",
    "mesh-2": "bebae5757ba6484f8e2283ca",
    "calibration": "1dd541f8e713bc5e6261fabb",
}

# the same cases without the wall torque histories, recorded on ebbcb17, the engine before the
# wall-torque fix (the walls now take the rolling-resistance couple as well): with
# WL_BIT_IDENTITY_NO_TORQUE=1 the current engine must still give these, which shows that the
# fix changed the torque sensors and nothing else
EXPECTED_NO_TORQUE = {
    "settle-1": "30fcd5ffef1c88a8982bbdbc",
    "settle-2": "dcd66ebf7da5b462cbb19000",
    "clumps-1": "6ff34c1d9803c40f7eb7d4a8",
    "mesh-1": "5f6569812881d8dbdb00e376",
    "mesh-2": "ff6d2ceadfb873b4861f2d56",
    "calibration": "1dd541f8e713bc5e6261fabb",
}


def _digest(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()[:24]


def _glass() -> dem.Material:
    return dem.Material("glass", density=2500.0, poisson_ratio=0.3, youngs_modulus=5e6)


def _steel() -> dem.Material:
    return dem.Material("steel", density=7850.0, poisson_ratio=0.3, youngs_modulus=2e11)


def _lattice(lo, hi, spacing: float, count: int, jitter: float, seed: int) -> np.ndarray:
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    nx, ny = (np.floor((hi[:2] - lo[:2]) / spacing)).astype(int)
    k = np.arange(count)
    pts = np.stack(
        [
            lo[0] + (k % nx + 0.5) * spacing,
            lo[1] + ((k // nx) % ny + 0.5) * spacing,
            lo[2] + (k // (nx * ny) + 0.5) * spacing,
        ],
        axis=1,
    )
    return pts + np.random.default_rng(seed).uniform(-jitter, jitter, pts.shape)


def _walls(sim: dem.Simulation, steel: dem.Material, width: float) -> list:
    return [
        sim.add_plane((0, 0, 0), (0, 0, 1), steel, name="floor"),
        sim.add_plane((0, 0, 0), (1, 0, 0), steel, name="x0"),
        sim.add_plane((width, 0, 0), (-1, 0, 0), steel, name="x1"),
        sim.add_plane((0, 0, 0), (0, 1, 0), steel, name="y0"),
        sim.add_plane((0, width, 0), (0, -1, 0), steel, name="y1"),
    ]


#: WL_BIT_IDENTITY_NO_TORQUE=1 leaves the wall torque histories out of the hashes (to show that
#: a change of the torque sensor alone left everything else bit-identical)
_WITH_TORQUE = os.environ.get("WL_BIT_IDENTITY_NO_TORQUE", "") == ""


def _state_digest(sim: dem.Simulation, walls: list) -> str:
    p = sim.particles
    parts = [p.positions, p.velocities, p.angular_velocities, sim.spheres.forces]
    for w in walls:
        parts += [w.history.time, w.history.force] + ([w.history.torque] if _WITH_TORQUE else [])
    return _digest(*parts)


def settle_case(threads: int) -> str:
    glass, steel = _glass(), _steel()
    r, width = 0.0025, 0.06
    sim = dem.Simulation(dem.Box((0, 0, -0.01), (width, width, 0.2)), gravity=(0, 0, -9.81), seed=3,
                         threads=threads, failure_dir=None)
    sim.set_interaction(glass, glass, dem.Interaction(restitution=0.5, static_friction=0.5,
                                                      rolling_friction=0.1))
    sim.set_interaction(glass, steel, dem.Interaction(restitution=0.5, static_friction=0.4,
                                                      rolling_friction=0.05))
    walls = _walls(sim, steel, width)
    sim.add_spheres(_lattice((0, 0, 0), (width, width, 0.2), 2.1 * r, 2400, 0.04 * r, 1), r, glass)
    sim.dt = 4e-5
    sim.step(5000)
    return _state_digest(sim, walls)


def clump_case() -> str:
    glass, steel = _glass(), _steel()
    width = 0.08
    tpl = dem.ClumpTemplate.triple_sphere(radius=0.003)
    sim = dem.Simulation(dem.Box((0, 0, -0.01), (width, width, 0.2)), gravity=(0, 0, -9.81), seed=5,
                         threads=1, failure_dir=None)
    epsd = dem.Interaction(restitution=0.4, static_friction=0.5, rolling_friction=0.2, rolling_model="epsd")
    sim.set_interaction(glass, glass, epsd)
    sim.set_interaction(glass, steel, epsd)
    walls = _walls(sim, steel, width)
    pos = _lattice((0, 0, 0.005), (width, width, 0.2), 0.0125, 300, 0.001, 2)
    q = np.random.default_rng(4).normal(size=(300, 4))
    sim.add_clumps(tpl, pos, glass, orientations=q / np.linalg.norm(q, axis=1, keepdims=True))
    sim.dt = 3e-5
    sim.step(6000)
    return _state_digest(sim, walls)


def _plate(size: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """A square plate of n x n cells in the y-z plane, centred on the origin."""
    g = np.linspace(-size / 2, size / 2, n + 1)
    yy, zz = np.meshgrid(g, g, indexing="ij")
    v = np.column_stack([np.zeros(yy.size), yy.ravel(), zz.ravel()])
    f = []
    for i in range(n):
        for j in range(n):
            a, b = i * (n + 1) + j, (i + 1) * (n + 1) + j
            c, d = b + 1, a + 1
            f += [(a, b, c), (a, c, d)]
    return v, np.array(f)


def mesh_case(threads: int) -> str:
    glass, steel = _glass(), _steel()
    r, length, width = 0.003, 0.12, 0.06
    # open at x: spheres pushed past x = length leave the box and are removed
    sim = dem.Simulation(dem.Box((-0.02, 0, -0.01), (length, width, 0.1)), gravity=(0, 0, -9.81), seed=7,
                         threads=threads, failure_dir=None, sensor_every=5)
    sim.set_interaction(glass, glass, dem.Interaction(restitution=0.4, static_friction=0.5,
                                                      rolling_friction=0.1))
    sim.set_interaction(glass, steel, dem.Interaction(restitution=0.4, static_friction=0.3,
                                                      rolling_friction=0.05))
    floor = sim.add_plane((0, 0, 0), (0, 0, 1), steel, name="floor")
    sim.add_spheres(_lattice((0.01, 0, 0), (length, width, 0.05), 2.1 * r, 2100, 0.04 * r, 3), r, glass)
    v, f = _plate(0.04, 4)
    speed = 2.0
    table = dem.PrescribedMotion([0.0, 1.0], [[0.0, 0.025, 0.02], [speed, 0.025, 0.02]], [[1, 0, 0, 0]] * 2)
    plate = sim.add_mesh(v, f, steel, name="plate", motion=table, reference_point=(0, 0, 0))

    def pose(t: float):
        return np.array([0.01 + 0.5 * speed * t, 0.025, 0.045]), np.array([1.0, 0.0, 0.0, 0.0])

    upper = sim.add_mesh(v, f, steel, name="upper", motion=dem.PrescribedMotion.from_callable(pose),
                         reference_point=(0, 0, 0))
    sim.dt = 4e-5
    sim.step(1500)
    assert sim.removed_count > 0  # the case exercises the early returns
    return _state_digest(sim, [floor, plate, upper])


def calibration_case() -> str:
    from wheelloader.calibration.material import load_bulk_material
    from wheelloader.calibration.virtual_tests import run_repose_from_config

    cfg = load_bulk_material(ROOT / "examples" / "materials" / "soft_spheres.yaml")
    res = run_repose_from_config(cfg, count=1000, replicates=1, progress=False, threads=1,
                                 keep_positions=True, seed=1)
    return _digest(np.atleast_1d(res.angle_deg), np.asarray(res.positions))


CASES = {
    "settle-1": lambda: settle_case(1),
    "settle-2": lambda: settle_case(2),
    "clumps-1": clump_case,
    "mesh-1": lambda: mesh_case(1),
    "mesh-2": lambda: mesh_case(2),
    "calibration": calibration_case,
}


@pytest.mark.parametrize("name", list(CASES))
def test_bit_identical_to_the_recorded_engine(name: str) -> None:
    assert CASES[name]() == (EXPECTED if _WITH_TORQUE else EXPECTED_NO_TORQUE)[name]


if __name__ == "__main__":
    import time

    for key in sys.argv[1:] or CASES:
        t0 = time.perf_counter()
        value = CASES[key]()
        print(f'    "{key}": "{value}",  # {time.perf_counter() - t0:.1f} s', flush=True)
