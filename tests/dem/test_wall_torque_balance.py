"""The wall sensor conserves angular momentum: a particle at rest on a wall loads it with its
weight through its centre of mass, whatever the contact's friction and rolling resistance.

Truth: the balance of the resting particle. Its contacts with the wall carry its weight W, and
their moment about any point equals the weight's, W (x_G - x_ref) about the y axis. A sphere
held on an incline by rolling resistance needs the rolling couple mu_r F_n R: unless the wall
receives that couple too, its sensor reads the moment of W at the contact point instead,
W (x_G - R sin(theta) - x_ref), 2 % off here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelloader import dem

ORE = dem.Material("ore", density=2500.0, poisson_ratio=0.25, shear_modulus=1e7)
STEEL = dem.Material("steel", density=7850.0, poisson_ratio=0.3, shear_modulus=7e10)
ANGLE = math.radians(20.0)
R = 0.03


def _incline(kind: str, model: str):
    sim = dem.Simulation(dem.Box((-2, -1, -1), (2, 1, 2)), failure_dir=None)
    inter = dem.Interaction(0.5, 0.9, rolling_friction=0.6, rolling_model=model)  # mu_r > tan(20 deg)
    sim.set_interaction(ORE, ORE, inter)
    sim.set_interaction(ORE, STEEL, inter)
    rot = np.array([[math.cos(ANGLE), 0, -math.sin(ANGLE)], [0, 1, 0], [math.sin(ANGLE), 0, math.cos(ANGLE)]])
    normal = rot @ np.array([0.0, 0.0, 1.0])
    centre = np.array([0.5, 0.0, 0.0])
    if kind == "mesh":
        half = 0.4
        v = np.array([[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]], float)
        wall = sim.add_mesh(v @ rot.T + centre, np.array([[0, 1, 2], [0, 2, 3]]), STEEL, name="plate",
                            reference_point=(0, 0, 0))
    else:
        wall = sim.add_plane(centre, normal, STEEL, name="plate", reference_point=(0, 0, 0))
    sim.add_spheres((centre + normal * R)[None, :], R, ORE)
    sim.dt = 0.1 * sim.rayleigh_time()
    sim.run(0.5, progress=False)
    wall.history.clear()
    sim.run(0.3, progress=False)
    weight = float(sim.particles.masses.sum()) * 9.81
    x_g = float(sim.particles.positions[0, 0])
    return wall.history.force.mean(axis=0), wall.history.torque.mean(axis=0), weight, x_g


@pytest.mark.parametrize("kind", ["mesh", "plane"])
@pytest.mark.parametrize("model", ["cdt", "edem_standard"])
def test_resting_sphere_loads_the_wall_with_the_moment_of_its_weight(kind, model):
    force, torque, weight, x_g = _incline(kind, model)
    assert force[2] == pytest.approx(-weight, rel=1e-3)
    # the sphere creeps at ~1 mm/s under the rolling torque's stick-slip: 0.1 % is its share
    assert torque[1] == pytest.approx(weight * x_g, rel=1e-3)
    # and not the moment of the weight at the contact point (what a missing couple would give)
    assert abs(torque[1] - weight * (x_g - R * math.sin(ANGLE))) > 0.01 * weight * x_g


def test_adding_particles_keeps_the_simulated_clock():
    """A run, then more particles (the automatic step may change): the clock goes on from where
    it was (conservation of time, so to speak: moving walls and writers are scheduled on it)."""
    sim = dem.Simulation(dem.Box((0, 0, 0), (0.2, 0.2, 0.4)), failure_dir=None)
    sim.set_interaction(ORE, ORE, dem.Interaction(0.5, 0.5))
    sim.add_spheres([[0.1, 0.1, 0.1]], 0.01, ORE)
    sim.run(0.01, progress=False)
    t = sim.time
    assert t == pytest.approx(sim.step_count * sim.dt, rel=1e-12)  # whole steps
    sim.add_spheres([[0.1, 0.1, 0.3]], 0.005, ORE)  # a smaller sphere: a smaller automatic step
    assert sim.time == pytest.approx(t, rel=1e-12)
    dt_new, steps = sim.dt, sim.step_count
    sim.run(0.01, progress=False)
    assert sim.time == pytest.approx(t + (sim.step_count - steps) * dt_new, rel=1e-12)
    assert sim.time == pytest.approx(0.02, abs=dt_new)
