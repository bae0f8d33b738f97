"""Validation of the sphere/plane engine against analytic solutions (Hertz impact, Coulomb
sliding, rolling resistance, energy and momentum)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelloader import dem
from wheelloader.dem.contact import (
    damping_ratio,
    effective_youngs_modulus,
    hertz_contact_time,
    hertz_restitution,
    rayleigh_time,
)
from wheelloader.errors import InputError

R = 0.005  # sphere radius [m]
G = 9.81


def _impact(glass, e, pair: bool, v0=1.0, sensor=False):
    sim = dem.Simulation(
        dem.Box((-0.1, -0.1, -0.1), (0.1, 0.1, 0.1)), gravity=(0, 0, 0), threads=1, sensor_every=1
    )
    sim.set_interaction(glass, glass, dem.Interaction(e, 0.0))
    if pair:
        sim.add_spheres([[0, 0, 1.01 * R], [0, 0, -1.01 * R]], R, glass, velocities=[[0, 0, -v0], [0, 0, v0]])
    else:
        sim.add_spheres([[0, 0, 1.01 * R]], R, glass, velocities=[[0, 0, -v0]])
        sim.add_plane((0, 0, 0), (0, 0, 1), glass, name="floor")
    sim.dt = 2e-6
    sim.step(1500)
    return sim


@pytest.mark.parametrize("e", [0.2, 0.5, 0.9])
@pytest.mark.parametrize("pair", [False, True], ids=["sphere-plane", "sphere-sphere"])
def test_restitution(glass, e, pair):
    # EDEM/LIGGGHTS damping formula with the unclipped normal force: the rebound
    # restitution is the input e (within 2 %), and the independent ODE of the
    # damped Hertz spring says the same
    sim = _impact(glass, e, pair)
    vz = sim.particles.velocities[0, 2]
    assert vz == pytest.approx(e * 1.0, rel=0.02)
    assert hertz_restitution(damping_ratio(e)) == pytest.approx(e, rel=1e-6)
    assert vz == pytest.approx(hertz_restitution(damping_ratio(e)), rel=0.02)


def test_hertz_contact_time(glass):
    v = 1.0
    sim = _impact(glass, 0.99, pair=False, v0=v)
    f = sim.planes[0].history.force[:, 2]
    duration = np.count_nonzero(f < 0) * sim.dt  # the sphere pushes the floor down while in contact
    m = glass.density * 4 / 3 * math.pi * R**3
    e_star = effective_youngs_modulus(glass.youngs_modulus, glass.poisson_ratio)
    assert duration == pytest.approx(hertz_contact_time(m, R, e_star, v), rel=0.03)


def _incline(glass, theta_deg, mu, mu_r=0.0, model="cdt", v0=0.0, duration=0.15):
    th = math.radians(theta_deg)
    sim = dem.Simulation(
        dem.Box((-5, -1, -1), (5, 1, 1)),
        gravity=(G * math.sin(th), 0, -G * math.cos(th)),
        threads=1,
        sensor_every=1,
    )
    sim.set_interaction(glass, glass, dem.Interaction(0.5, mu, rolling_friction=mu_r, rolling_model=model))
    # start at the static Hertz overlap so there is no bounce
    m = glass.density * 4 / 3 * math.pi * R**3
    e_star = effective_youngs_modulus(glass.youngs_modulus, glass.poisson_ratio)
    d = (m * G * math.cos(th) / (4 / 3 * e_star * math.sqrt(R))) ** (2 / 3)
    sim.add_spheres([[0, 0, R - d]], R, glass, velocities=[[v0, 0, 0]], angular_velocities=[[0, v0 / R, 0]])
    sim.add_plane((0, 0, 0), (0, 0, 1), glass, name="floor")
    sim.step(200)
    t1, v1 = sim.time, sim.particles.velocities[0, 0]
    sim.run(duration, progress=False)
    return (sim.particles.velocities[0, 0] - v1) / (sim.time - t1), sim


def test_incline_rolling_without_slip(glass):
    a, _ = _incline(glass, 20.0, mu=0.5)
    assert a == pytest.approx(5 / 7 * G * math.sin(math.radians(20)), rel=0.01)


def test_incline_sliding(glass):
    th = math.radians(30.0)
    mu = 0.1  # < 2/7 tan(30 deg) = 0.165: the sphere slides
    a, _ = _incline(glass, 30.0, mu=mu)
    assert a == pytest.approx(G * (math.sin(th) - mu * math.cos(th)), rel=0.01)


@pytest.mark.parametrize("model", ["cdt", "edem_standard"])
def test_rolling_friction_deceleration(glass, model):
    # rolling on a flat wall: torque mu_r F_n R (R* = R for a wall) -> a = -5/7 mu_r g
    mu_r = 0.1
    a, sim = _incline(glass, 0.0, mu=0.5, mu_r=mu_r, model=model, v0=0.5, duration=0.1)
    assert sim.particles.velocities[0, 0] > 0.3  # still rolling
    assert a == pytest.approx(-5 / 7 * mu_r * G, rel=0.02)


def test_elastic_gas_energy_conservation(glass, lattice):
    L = 0.06
    sim = dem.Simulation(dem.Box((0, 0, 0), (L, L, L)), gravity=(0, 0, 0), threads=1)
    sim.set_interaction(glass, glass, dem.Interaction(1.0, 0.0))
    pos = lattice((0, 0, 0), (L, L, L), 2.4 * R, 100, 0.1 * R, seed=1)
    vel = np.random.default_rng(2).normal(0, 0.5, (100, 3))
    sim.add_spheres(pos, R, glass, velocities=vel)
    for k, (p, n) in enumerate(
        [
            ((0, 0, 0), (0, 0, 1)),
            ((0, 0, L), (0, 0, -1)),
            ((0, 0, 0), (1, 0, 0)),
            ((L, 0, 0), (-1, 0, 0)),
            ((0, 0, 0), (0, 1, 0)),
            ((0, L, 0), (0, -1, 0)),
        ]
    ):
        sim.add_plane(p, n, glass, name=f"w{k}")
    # the automatic 0.2 T_R step gives only ~3 steps per Hertz contact of these soft beads; resolve it
    sim.dt = 5e-6
    e0 = sim.kinetic_energy() + sim.elastic_energy()
    sim.step(10_000)
    e1 = sim.kinetic_energy() + sim.elastic_energy()
    assert sim.contact_statistics().particle_contacts >= 0
    assert sim.neighbour_rebuilds > 5  # the gas really moved
    assert abs(e1 - e0) / e0 < 0.005


def _bed(glass, lattice, width, periodic, n, seed=0, walls=True, mu=0.5):
    height = 0.3
    box = dem.Box((0, 0, -0.01), (width, width, height), periodic=(periodic, periodic, False))
    sim = dem.Simulation(box, gravity=(0, 0, -G), dt=2e-5, threads=1, seed=seed)
    sim.set_interaction(glass, glass, dem.Interaction(0.5, mu, rolling_friction=0.1, rolling_model="cdt"))
    pos = lattice((0, 0, 0), (width, width, height), 2.2 * R, n, 0.1 * R, seed=seed)
    sim.add_spheres(pos, R, glass)
    sim.add_plane((0, 0, 0), (0, 0, 1), glass, name="floor")
    if walls and not periodic:
        sim.add_plane((0, 0, 0), (1, 0, 0), glass, name="x0")
        sim.add_plane((width, 0, 0), (-1, 0, 0), glass, name="x1")
        sim.add_plane((0, 0, 0), (0, 1, 0), glass, name="y0")
        sim.add_plane((0, width, 0), (0, -1, 0), glass, name="y1")
    sim.settle(0.5, ke_threshold_per_particle=1e-9)
    return sim


def _bed_fraction(solid_fraction, sim, width, margin, period=None):
    z = sim.particles.positions[:, 2]
    top = np.percentile(z, 95)
    lo = (margin, margin, 4 * R)
    hi = (width - margin, width - margin, top - 4 * R)
    return solid_fraction(sim.particles.positions, R, lo, hi, period_xy=period)


@pytest.mark.slow
def test_periodic_bed_matches_wider_box(glass, lattice, solid_fraction):
    w = 6 * 2 * R
    per = _bed(glass, lattice, w, True, 300)
    wide = _bed(glass, lattice, 3 * w, False, 2700, seed=1)
    phi_per = _bed_fraction(solid_fraction, per, w, 0.0, period=w)
    phi_wide = _bed_fraction(solid_fraction, wide, 3 * w, w)  # central third, away from the side walls
    # both beds have the same height: the periodic slice behaves like the middle of the wide bed
    assert phi_per == pytest.approx(phi_wide, abs=0.01)
    assert per.removed_count == 0


@pytest.mark.slow
def test_poured_bed_solid_fraction_and_floor_load(glass, lattice, solid_fraction):
    w = 0.1
    sim = _bed(glass, lattice, w, False, 2000)
    phi = _bed_fraction(solid_fraction, sim, w, 4 * R)
    assert 0.55 <= phi <= 0.62
    weight = float(np.sum(sim.particles.masses)) * G
    # the bed pushes the floor down with its weight (side walls carry part of it by friction)
    f_walls = sum(p.force[2] for p in sim.planes)
    assert f_walls == pytest.approx(-weight, rel=0.01)


def test_time_step_auto_limit_and_rejection(glass):
    sim = dem.Simulation(dem.Box((0, 0, 0), (0.1, 0.1, 0.1)))
    sim.set_interaction(glass, glass, dem.Interaction(0.5, 0.5))
    sim.add_spheres([[0.05, 0.05, 0.05], [0.05, 0.05, 0.07]], [R, 2 * R], glass)
    tr = rayleigh_time(R, glass.density, glass.shear_modulus, glass.poisson_ratio)
    assert sim.dt == pytest.approx(0.2 * tr)
    report = sim.time_step_report(impact_speed=2.0)
    assert report.rayleigh_time == pytest.approx(tr)
    assert report["rayleigh_time"] == report.rayleigh_time  # item access of the former dict
    assert report.to_dict()["recommended_dt"] == pytest.approx(0.2 * tr)
    m = glass.density * 4 / 3 * math.pi * R**3
    e_star = effective_youngs_modulus(glass.youngs_modulus, glass.poisson_ratio)
    assert report.hertz_time == pytest.approx(2.87 * ((m / 2) ** 2 / (R / 2 * e_star**2 * 2.0)) ** 0.2)
    with pytest.raises(InputError, match="stability limit"):
        sim.dt = 1.5 * tr
    sim.dt = 0.5 * tr
    assert sim.dt == 0.5 * tr


def test_periodic_slice_on_a_mesh_floor_spanning_the_period(glass, lattice):
    """A slice model (periodic in y) standing on a triangle-mesh floor that spans exactly one
    period: spheres near y = 0 and y = w rest on the mesh like any other (the mesh needs no
    periodic image because it covers the whole period), so the floor carries the weight."""
    w = 6 * 2 * R
    length = 0.06
    box = dem.Box((0, 0, -0.01), (length, w, 0.3), periodic=(False, True, False))
    sim = dem.Simulation(box, gravity=(0, 0, -G), dt=2e-5, threads=1, seed=3)
    sim.set_interaction(glass, glass, dem.Interaction(0.5, 0.5, rolling_friction=0.1, rolling_model="cdt"))
    sim.add_spheres(lattice((0, 0, 0), (length, w, 0.3), 2.2 * R, 300, 0.1 * R, seed=3), R, glass)
    # floor: 4 x 3 squares split into 24 triangles over [0, length] x [0, w], the period in y
    xs, ys = np.linspace(0, length, 5), np.linspace(0, w, 4)
    verts = np.array([(x, y, 0.0) for y in ys for x in xs])
    faces = []
    for j in range(3):
        for i in range(4):
            a, b, c, d = j * 5 + i, j * 5 + i + 1, (j + 1) * 5 + i + 1, (j + 1) * 5 + i
            faces += [(a, b, c), (a, c, d)]
    floor = sim.add_mesh(verts, np.array(faces), glass, name="floor")
    sim.add_plane((0, 0, 0), (1, 0, 0), glass, name="x0")
    sim.add_plane((length, 0, 0), (-1, 0, 0), glass, name="x1")
    sim.settle(0.5, ke_threshold_per_particle=1e-9)
    assert sim.removed_count == 0
    y = sim.particles.positions[:, 1]
    assert np.any(y < R) and np.any(y > w - R)  # spheres sit across the periodic seam
    weight = float(np.sum(sim.particles.masses)) * G
    f_walls = floor.force[2] + sum(p.force[2] for p in sim.planes)
    assert f_walls == pytest.approx(-weight, rel=0.01)
    assert floor.force[2] < -0.8 * weight  # the mesh floor carries most of it


def test_results_are_dataclasses_with_to_dict_and_the_former_item_access(glass):
    from wheelloader.dem.diagnostics import ContactStatistics, SettleStatus

    sim = dem.Simulation(dem.Box((-0.05, -0.05, -0.01), (0.05, 0.05, 0.1)), threads=1)
    sim.set_interaction(glass, glass, dem.Interaction(0.3, 0.5))
    sim.add_plane((0, 0, 0), (0, 0, 1), glass, name="floor")
    sim.add_spheres([[0.0, 0.0, R + 1e-4]], R, glass)
    status = sim.settle(0.3, ke_threshold_per_particle=1e-12, check_interval=0.02)
    assert isinstance(status, SettleStatus) and status.settled and status["settled"]
    assert 0.0 < status.time <= 0.3 + sim.dt
    stats = sim.contact_statistics()
    assert isinstance(stats, ContactStatistics)
    # one sphere resting on the floor: one wall contact, no particle contact
    assert stats.to_dict() == {"particle_contacts": 0, "wall_contacts": 1, "coordination": 0.0}
    assert stats["wall_contacts"] == 1
    with pytest.raises(KeyError):
        stats["no such field"]


def test_material_time_step_without_a_simulation(glass):
    from wheelloader.dem.diagnostics import material_time_step

    rep = material_time_step(glass, R, impact_speed=2.0, fraction=0.2)
    tr = rayleigh_time(R, glass.density, glass.shear_modulus, glass.poisson_ratio)
    m = glass.density * 4 / 3 * math.pi * R**3
    e_star = effective_youngs_modulus(glass.youngs_modulus, glass.poisson_ratio)
    assert rep.rayleigh_time_s == pytest.approx(tr, rel=1e-12)
    assert rep.recommended_dt_s == pytest.approx(0.2 * tr, rel=1e-12)
    assert rep.hertz_time_s == pytest.approx(2.87 * ((m / 2) ** 2 / (R / 2 * e_star**2 * 2.0)) ** 0.2)
    with pytest.raises(InputError):
        material_time_step(glass, -1.0)
