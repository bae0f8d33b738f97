"""Statics of the bucket sensor: the bucket holding a settled payload, lifted slowly.

Truth: momentum balance. Lifted at constant speed, the payload is in equilibrium, so the
force of the material on the bucket is its weight, -m g z_hat, and the moment of that force
about the hinge pin is the weight times the centre-of-mass arm, M_y = m g (x_G - x_pin) (world
axes, M = r x F). The payload is whatever stays in the bucket after settling (particles that
fall off leave the domain and are removed), so m is the mass still in the simulation.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from wheelloader import dem
from wheelloader.bucket import load_class
from wheelloader.calibration.material import load_bulk_material
from wheelloader.constants import GRAVITY
from wheelloader.shovel.measure import payload_mass
from wheelloader.shovel.path import payload_polygon, slice_mesh
from wheelloader.shovel.pile import material_for_scale

pytestmark = [pytest.mark.slow, pytest.mark.validation]

SCALE = 6.0  # coarse-graining factor: 30 mm spheres, ~0.11 m particles
WIDTH = 0.5  # periodic slice [m], > 4 particle lengths
LIFT_SPEED = 0.05  # [m/s]: quasi-static (the payload's acceleration is zero)


@pytest.fixture(scope="module")
def lifted():
    from matplotlib.path import Path as MplPath

    machine = load_class("5t")
    bucket = machine.bucket
    ore = material_for_scale(load_bulk_material("examples/materials/ore.yaml"), SCALE)
    objs = ore.dem_objects()
    # carry pose: bucket racked back, hinge pin 1.0 m above the domain floor
    angle = math.radians(40.0)
    hinge = np.array([0.0, 0.0, 1.0])
    lo, hi = np.array([-1.0, -WIDTH / 2, 0.2]), np.array([2.0, WIDTH / 2, 4.5])
    sim = dem.Simulation(dem.Box(lo, hi, periodic=(False, True, False)), seed=3, failure_dir=None)
    ore_m, steel = objs["material"], objs["wall_material"]
    sim.set_interaction(ore_m, ore_m, objs["interaction"])
    sim.set_interaction(ore_m, steel, objs["wall_interaction"])
    length = 3.4 * ore.particle.sphere_radius_m * ore.particle.scale_high
    verts, faces = slice_mesh(bucket, -WIDTH / 2 - length, WIDTH / 2 + length)
    q = np.array([math.cos(angle / 2), 0.0, -math.sin(angle / 2), 0.0])
    t_settle, t_lift = 1.6, 1.4
    times = np.array([0.0, t_settle, t_settle + 0.2, t_settle + t_lift])
    # constant lift speed after a 0.2 s ramp (position of the ramp: half the speed's time)
    z = hinge[2] + np.array(
        [0.0, 0.0, 0.5 * LIFT_SPEED * 0.2, 0.5 * LIFT_SPEED * 0.2 + LIFT_SPEED * (t_lift - 0.2)]
    )
    pos = np.column_stack([np.full(4, hinge[0]), np.zeros(4), z])
    motion = dem.PrescribedMotion(times, pos, np.repeat(q[None, :], 4, axis=0))
    wall = sim.add_mesh(verts, faces, steel, name="bucket", motion=motion, reference_point=(0, 0, 0))
    # fill the struck region's bounding box above the bucket; what misses the bucket falls out
    poly = payload_polygon(bucket)
    c, s = math.cos(angle), math.sin(angle)
    wx = hinge[0] + c * poly[:, 0] - s * poly[:, 1]
    wz = hinge[2] + s * poly[:, 0] + c * poly[:, 1]
    # dropped from a box wholly above the bucket (sim.fill does not avoid mesh walls: a region
    # cutting the plate would place spheres inside it, where both surfaces squeeze them)
    x_open = wx[np.argsort(wz)[-2:]]  # the opening lies between the cutting edge and the top of the back
    region = dem.BoxRegion(
        (x_open.min() + 0.05, -WIDTH / 2, wz.max() + 0.05), (x_open.max() - 0.05, WIDTH / 2, wz.max() + 2.2)
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the region fills up: as many as fit
        sim.fill(
            region,
            count=900,
            template=objs["template"],
            material=ore_m,
            size_distribution=objs["size_distribution"],
            seed=5,
        )
    sim.run(t_settle, progress=False)
    wall.history.clear()
    probe = _CentreOfMass(every=100)
    sim.add_writer(probe)
    sim.run(t_lift, progress=False)
    h = wall.history
    steady = h.time > t_settle + 0.4  # the constant-speed part, after the ramp has passed
    samples = np.asarray(probe.samples)
    in_window = samples[:, 0] > t_settle + 0.4
    return {
        "machine": machine,
        "sim": sim,
        "force": h.force[steady].mean(axis=0),
        "torque": h.torque[steady].mean(axis=0),
        "hinge_z_end": z[-1],
        "angle": angle,
        "polygon": MplPath(poly),
        "x_pin": hinge[0],
        "mass": float(samples[in_window, 1].mean()),
        "x_g": float(samples[in_window, 2].mean()),
        "mass_change": float(np.ptp(samples[in_window, 1])),
        "x_g_drift": float(np.ptp(samples[in_window, 2])),
    }


class _CentreOfMass:
    """Samples (time, payload mass, centre-of-mass x) every ``every`` steps."""

    def __init__(self, every: int) -> None:
        self.every_steps = every
        self.samples: list[tuple[float, float, float]] = []

    def due(self, step: int, time: float) -> bool:
        return step % self.every_steps == 0

    def write(self, sim) -> None:
        m = sim.particles.masses
        x = sim.particles.positions[:, 0]
        self.samples.append((sim.time, float(m.sum()), float(np.sum(m * x) / m.sum())))


def test_vertical_force_is_the_payload_weight(lifted):
    mass = lifted["mass"]
    assert lifted["mass_change"] == 0.0  # nothing spilt while the force was averaged
    assert mass > 100.0  # a real payload stayed in the bucket
    assert lifted["force"][2] == pytest.approx(-mass * GRAVITY, rel=0.01)
    assert abs(lifted["force"][0]) < 0.01 * mass * GRAVITY


def test_hinge_torque_is_weight_times_centre_of_mass_arm(lifted):
    print("statics: payload", lifted["mass"], "kg, x_G", lifted["x_g"], "m, M_y", lifted["torque"][1],
          "N m, F_z", lifted["force"][2], "N")
    expected = lifted["mass"] * GRAVITY * (lifted["x_g"] - lifted["x_pin"])
    assert lifted["torque"][1] == pytest.approx(expected, rel=0.02)


def test_no_sphere_inside_the_plate(lifted):
    """The guard of the case: no sphere centre between the plate's inner and outer surfaces."""
    from wheelloader.shovel.measure import spheres_in_plate

    sim = lifted["sim"]
    n = spheres_in_plate(
        sim.spheres.positions,
        lifted["machine"].bucket,
        np.array([lifted["x_pin"], 0.0, lifted["hinge_z_end"]]),
        lifted["angle"],
    )
    assert n == 0


def test_payload_region_holds_the_payload(lifted):
    """Every particle still in the domain rests in the bucket: the heaped-region count finds it."""
    sim = lifted["sim"]
    m = sim.particles.masses
    inside = payload_mass(
        sim.particles.positions,
        m,
        np.array([lifted["x_pin"], 0.0, lifted["hinge_z_end"]]),
        lifted["angle"],
        lifted["polygon"],
    )
    assert inside == pytest.approx(float(m.sum()), rel=0.03)
