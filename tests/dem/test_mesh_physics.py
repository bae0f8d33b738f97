"""Mesh walls inside the simulation: same physics as a plane, sensor = momentum balance.

Truths: a flat mesh must act exactly like the infinite plane it lies in (the plane contact is
validated against Hertz theory in the core tests); conservation of momentum (the impulse the
wall sensor records equals minus the momentum the particles receive from it); statics (a bed at
rest presses on its container with its weight); rigid-body restitution off an infinitely
massive moving wall, v = (1 + e) V with e the restitution of the damped Hertz impact; rolling
without slip down an incline, a = 5/7 g sin(theta).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelloader import dem
from wheelloader.dem.contact import damping_ratio, hertz_restitution
from wheelloader.dem.mesh import flat_grid_mesh

G = 9.81
R = 0.01  # sphere radius [m]


def _materials():
    glass = dem.Material("glass", density=2500.0, poisson_ratio=0.25, youngs_modulus=1e7)
    steel = dem.Material("steel", density=7850.0, poisson_ratio=0.3, youngs_modulus=2e11)
    return glass, steel


def _sim(
    e: float = 0.5,
    mu: float = 0.5,
    gravity=(0.0, 0.0, -G),
    dt: float = 2e-5,
    sensor_every: int = 10,
    half: float = 0.5,
):
    glass, steel = _materials()
    sim = dem.Simulation(
        domain=dem.Box(lo=(-half, -half, -half), hi=(half, half, half)),
        gravity=gravity,
        dt=dt,
        seed=0,
        sensor_every=sensor_every,
    )
    inter = dem.Interaction(restitution=e, static_friction=mu, rolling_friction=0.0)
    sim.set_interaction(glass, steel, inter)
    sim.set_interaction(glass, glass, inter)
    return sim, glass, steel


def _floor_mesh():
    # 0.2 m x 0.2 m at z = 0, 4 x 4 squares = 32 triangles; nodes every 0.05 m
    return flat_grid_mesh((0.0, 0.0), (0.2, 0.2), 0.0, 4, 4)


def _trajectory(sim, steps: int, every: int) -> np.ndarray:
    rows = []
    for _ in range(steps // every):
        sim.step(every)
        rows.append(
            np.concatenate(
                [sim.particles.positions[0], sim.particles.velocities[0], sim.particles.angular_velocities[0]]
            )
        )
    return np.array(rows)


def _plane_and_mesh_runs(start, velocity, steps, every, e=0.5, mu=0.5, gravity=(0.0, 0.0, -G)):
    out = []
    for kind in ("plane", "mesh"):
        sim, glass, steel = _sim(e=e, mu=mu, gravity=gravity)
        sim.add_spheres([start], [R], glass, velocities=[velocity])
        if kind == "plane":
            sim.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=steel, name="floor")
        else:
            v, f = _floor_mesh()
            sim.add_mesh(v, f, steel, name="floor")
        out.append((_trajectory(sim, steps, every), sim))
    return out


@pytest.mark.parametrize(
    "xy",
    [(0.1, 0.1), (0.1, 0.125), (0.125, 0.125), (0.11, 0.13)],
    ids=["vertex-of-6-triangles", "edge-between-squares", "diagonal-edge", "face"],
)
def test_drop_on_flat_mesh_rebounds_as_on_plane(xy) -> None:
    h0 = 0.06  # centre height at release: 5 cm free fall
    (tp, sim_p), (tm, sim_m) = _plane_and_mesh_runs((xy[0], xy[1], h0), (0, 0, 0), steps=13000, every=50)
    # first rebound: from the first upward sample to the next downward one
    i_up = int(np.argmax(tp[:, 5] > 0))
    i_down = i_up + int(np.argmax(tp[i_up:, 5] < 0))
    apex_p, apex_m = tp[i_up : i_down + 1, 2].max(), tm[i_up : i_down + 1, 2].max()
    # rebound apex and the whole trajectory (two bounces) agree to 1e-6 (relative)
    assert apex_m == pytest.approx(apex_p, rel=1e-6)
    np.testing.assert_allclose(tm[:, 2], tp[:, 2], rtol=1e-6)
    np.testing.assert_allclose(tm[:, 5], tp[:, 5], rtol=1e-6, atol=1e-6 * np.abs(tp[:, 5]).max())
    np.testing.assert_allclose(tm[:, :2], tp[:, :2], atol=1e-9)  # no sideways kick from edges or vertices
    # and both rebound with the input restitution 0.5 (the EDEM/LIGGGHTS damped Hertz impact,
    # checked by its ODE): e = sqrt(rebound height / drop height)
    v_in = math.sqrt(2 * G * (h0 - R))
    v_out = math.sqrt(2 * G * (apex_m - R))
    assert v_out / v_in == pytest.approx(hertz_restitution(damping_ratio(0.5)), rel=0.02)
    # the floor sensor: over the run (two bounces, in flight at both ends) its impulse minus the
    # weight's impulse equals the sphere's momentum change
    floor = sim_m.meshes[0]
    assert len(floor.history) * sim_m.sensor_every == 13000
    impulse_z = -floor.history.force[:, 2].sum() * sim_m.sensor_every * sim_m.dt
    mass = sim_m.particles.masses[0]
    assert impulse_z - mass * G * sim_m.time == pytest.approx(mass * tm[-1, 5], rel=1e-6)
    assert impulse_z > 2.5 * mass * v_in  # two impacts really were recorded


def test_rolling_down_an_incline_across_triangles_keeps_tangential_history() -> None:
    # tilted gravity: the sphere rolls without slip, its tangential spring loaded with the
    # static friction force 2/7 m g sin(theta) while it crosses grid lines and diagonals of
    # the mesh; with the history carried over it follows the plane run exactly
    theta = math.radians(20.0)
    gravity = (G * math.sin(theta), 0.0, -G * math.cos(theta))
    every, dt = 100, 2e-5
    (tp, _), (tm, _) = _plane_and_mesh_runs(
        (0.02, 0.11, R), (0, 0, 0), steps=17500, every=every, gravity=gravity
    )
    assert tm[-1, 0] > 0.16  # crossed the grid lines x = 0.05, 0.1, 0.15 and three diagonals
    np.testing.assert_allclose(tm[:, 0], tp[:, 0], rtol=1e-6)
    np.testing.assert_allclose(tm[:, 3], tp[:, 3], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(tm[:, 7], tp[:, 7], rtol=1e-6, atol=1e-6)
    # rolling without slip: a = 5/7 g sin(theta), omega_y = v / R
    t1, t2 = 30, len(tm) - 1
    accel = (tm[t2, 3] - tm[t1, 3]) / ((t2 - t1) * every * dt)
    assert accel == pytest.approx(5 / 7 * G * math.sin(theta), rel=0.01)
    assert tm[-1, 7] == pytest.approx(tm[-1, 3] / R, rel=0.01)


def _vertical_plate(size: float = 0.1, n: int = 2):
    """A square plate in the body y-z plane (x = 0), centred on the origin, 2 n^2 triangles."""
    v, f = flat_grid_mesh((-size / 2, -size / 2), (size / 2, size / 2), 0.0, n, n)
    return np.column_stack([v[:, 2], v[:, 0], v[:, 1]]), f


def test_plate_at_constant_velocity_kicks_a_sphere_momentum_balance() -> None:
    e, speed = 0.7, 0.5  # restitution, plate speed [m/s]
    sim, glass, steel = _sim(e=e, mu=0.5, gravity=(0, 0, 0), dt=1e-5)
    y0, z0 = 0.012, -0.007  # sphere off the plate centre: torque lever arm
    sim.add_spheres([[R + 2e-4, y0, z0]], [R], glass)
    v, f = _vertical_plate()
    motion = dem.PrescribedMotion([0.0, 1.0], [[0, 0, 0], [speed, 0, 0]], [[1, 0, 0, 0], [1, 0, 0, 0]])
    plate = sim.add_mesh(v, f, steel, name="plate", motion=motion, reference_point=(0, 0, 0))
    sim.step(4000)  # contact starts after 0.4 ms and lasts ~2 ms
    mass = sim.particles.masses[0]
    vel = sim.particles.velocities[0]
    impulse = plate.history.force.sum(axis=0) * sim.sensor_every * sim.dt
    # momentum: what the sphere gained is what the plate's sensor felt, with opposite sign
    np.testing.assert_allclose(-impulse, mass * vel, rtol=0.01, atol=1e-3 * mass * speed)
    # infinitely massive wall: separation speed e V relative to the plate (e = 0.7, the restitution
    # of the EDEM/LIGGGHTS damped Hertz impact by its ODE)
    assert vel[0] == pytest.approx((1 + hertz_restitution(damping_ratio(e))) * speed, rel=0.01)
    # torque about the plate origin: lever arm (0, y0, z0) x impulse along x
    ang_impulse = plate.history.torque.sum(axis=0) * sim.sensor_every * sim.dt
    np.testing.assert_allclose(
        ang_impulse, np.cross([0.0, y0, z0], impulse), rtol=0.01, atol=1e-3 * abs(impulse[0]) * R
    )
    assert len(plate.history) == 4000 // sim.sensor_every


def test_plate_pushed_through_a_bed_reports_force_history() -> None:
    sim, glass, steel = _sim(e=0.3, mu=0.5, dt=5e-5, sensor_every=20)
    # a small bed resting on a floor plane: 8 x 4 x 3 spheres in a lattice
    xs, ys, zs = np.meshgrid(
        np.arange(8) * 2.02 * R + 0.03,
        np.arange(4) * 2.02 * R - 0.03,
        np.arange(3) * 2.02 * R + R * 1.001,
        indexing="ij",
    )
    sim.add_spheres(np.column_stack([xs.ravel(), ys.ravel(), zs.ravel()]), np.full(xs.size, R), glass)
    floor = sim.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=steel, name="floor")
    v, f = _vertical_plate(size=0.1, n=4)
    speed = 0.2
    motion = dem.PrescribedMotion([0.0, 10.0], [[0, 0, 0.05], [10 * speed, 0, 0.05]], [[1, 0, 0, 0]] * 2)
    plate = sim.add_mesh(v, f, steel, name="plate", motion=motion, reference_point=(0, 0, 0.05))
    sim.step(2000)  # settle 0.1 s; the plate reaches the bed at x ~ 0.02 m after 0.1 s
    p0 = (sim.particles.masses[:, None] * sim.particles.velocities).sum(axis=0)
    n_before = len(plate.history)
    f_plate0 = len(floor.history)
    sim.step(4000)  # 0.2 s of pushing
    p1 = (sim.particles.masses[:, None] * sim.particles.velocities).sum(axis=0)
    fp = plate.history.force[n_before:]
    ff = floor.history.force[f_plate0:]
    assert fp.shape == (4000 // 20, 3)
    np.testing.assert_allclose(np.diff(plate.history.time[n_before:]), 20 * sim.dt, rtol=1e-9)
    # the bed resists the push: on the plate the particles' force points back along -x
    assert fp[:, 0].mean() < -0.05 * sim.particles.masses.sum() * G
    # momentum balance in x (gravity has no x part; particle-particle forces cancel)
    dt_s = 20 * sim.dt
    impulse_walls = (fp.sum(axis=0) + ff.sum(axis=0)) * dt_s
    assert p1[0] - p0[0] == pytest.approx(-impulse_walls[0], abs=0.01 * abs(fp[:, 0].sum() * dt_s))


@pytest.mark.slow
def test_bed_in_a_mesh_box_weighs_on_the_walls() -> None:
    # 2304 spheres (soft, E = 1 MPa, so the step is large) settle in an open box made of five
    # separate flat meshes (floor and four sides, 8 triangles each); at rest the walls carry
    # the weight: the vertical force summed over them (side walls by friction) equals M g
    soft = dem.Material("soft", density=2500.0, poisson_ratio=0.25, youngs_modulus=1e6)
    _glass, steel = _materials()
    sim = dem.Simulation(
        domain=dem.Box(lo=(-0.5,) * 3, hi=(0.5,) * 3), gravity=(0, 0, -G), seed=0, sensor_every=50
    )
    inter = dem.Interaction(restitution=0.2, static_friction=0.5)
    sim.set_interaction(soft, steel, inter)
    sim.set_interaction(soft, soft, inter)
    rng = np.random.default_rng(1)
    side, rmax = 0.14, 0.0028
    pitch = 2.05 * rmax
    n_side = int(side / pitch)  # 24 per row
    grid = (np.arange(n_side) + 0.5) * pitch + (side - n_side * pitch) / 2
    xs, ys, zs = np.meshgrid(grid, grid, np.arange(4) * pitch + rmax * 1.05, indexing="ij")
    pos = np.column_stack([xs.ravel(), ys.ravel(), zs.ravel()])
    pos[:, :2] += rng.uniform(-0.1, 0.1, (pos.shape[0], 2)) * (pitch - 2 * rmax)
    assert pos.shape[0] >= 2000
    sim.add_spheres(pos, rng.uniform(0.0022, rmax, pos.shape[0]), soft)
    height = 0.05
    walls = []
    for name, axis, value in [
        ("floor", 2, 0.0),
        ("x0", 0, 0.0),
        ("x1", 0, side),
        ("y0", 1, 0.0),
        ("y1", 1, side),
    ]:
        gv, gf = flat_grid_mesh((0, 0), (1, 1), 0.0, 2, 2)
        verts = np.zeros_like(gv)
        verts[:, axis] = value
        for col, other in zip((0, 1), [a for a in range(3) if a != axis], strict=True):
            verts[:, other] = gv[:, col] * (height if other == 2 else side)
        walls.append(sim.add_mesh(verts, gf, steel, name=name))
    sim.run(0.275, progress=False)
    n0 = len(walls[0].history)
    sim.run(0.025, progress=False)  # average the sensors over the last 25 ms
    mass = sim.particles.masses.sum()
    fz = sum(w.history.force[n0:, 2].mean() for w in walls)
    assert sim.removed_count == 0
    assert sim.kinetic_energy() < 1e-2 * mass * G * rmax  # at rest
    assert -fz == pytest.approx(mass * G, rel=0.01)
    assert -walls[0].history.force[n0:, 2].mean() > 0.5 * mass * G  # the floor carries most of it
