"""Angle of repose by the lifted cylinder (a hollow cylinder lifted off a heap it holds).

A cylinder (a triangle mesh) standing on a steel plate is filled, the fill settles, the
cylinder is lifted at ``lift_speed_m_s`` and the pile spreads and comes to rest. The
cylinder diameter D follows from the particle count and the settled height/diameter
``aspect``; sizes scale with the particle's volume-equivalent diameter ``d`` [m]. The
bulk density of the settled fill is measured before the lift (2 d clear of wall, floor and
surface). The free-surface angle is measured by
:func:`~wheelloader.calibration.angle.measure_repose_angle` (sectors around the axis;
plateau and toe excluded).
"""

from __future__ import annotations

import math

import numpy as np

from ..constants import GRAVITY
from .lab import (
    ReposeRun,
    attach_vtk,
    insert_particles,
    new_simulation,
    run_until_rest,
    solid_fraction,
    surface_height,
    tube_mesh,
)
from .repose_result import ReposeTestResult, pile_result

__all__ = ["lifted_cylinder_test"]


def lifted_cylinder_test(s: ReposeRun) -> ReposeTestResult:
    """Fill the cylinder on the plate, let the fill settle, lift the cylinder at
    ``spec.lift_speed_m_s`` [m/s], let the pile come to rest and measure it (module docstring)."""
    sim, inserted, geometry, bulk, settled = _fill_and_lift(s)
    return pile_result(sim, s, 0.0, inserted, geometry, bulk, settled)


def _fill_and_lift(s: ReposeRun):
    from ..dem.insertion import CylinderRegion

    aspect, lift_speed = s.spec.aspect, s.spec.lift_speed_m_s
    d = s.p.d_eq
    radius = (s.bulk_volume / (2.0 * math.pi * aspect)) ** (1.0 / 3.0)  # V = pi R^2 (2 aspect R)
    settled_height = 2.0 * aspect * radius
    loose_height = settled_height * 0.58 / s.p.loose_fraction + 2 * d
    tube_height = loose_height + 2 * d
    spread = radius + 2.5 * settled_height + 4 * d  # a 20 deg pile of that volume fits inside
    top = tube_height + settled_height + 6 * d
    sim = new_simulation(
        (-spread, -spread, -d), (spread, spread, top + 2 * d + settled_height + 4 * d), s.seed, s.threads
    )
    sim.set_interaction(s.material, s.material, s.interaction)
    sim.set_interaction(s.material, s.wall_material, s.wall_interaction)
    inner = radius - 0.5 * d  # keep the packing clear of the polygonal tube
    region = CylinderRegion((0.0, 0.0, 0.0), inner, loose_height)
    inserted = insert_particles(sim, s.p, region, s.count, s.material, s.rng)
    sim.add_plane(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), material=s.wall_material, name="plate")
    verts, faces = tube_mesh(radius, tube_height)
    # the lift starts when the fill has settled: fall time of the loose column plus a settling allowance
    t_fall = math.sqrt(2.0 * loose_height / GRAVITY)
    t_lift = t_fall + 0.25
    lift = settled_height + 3 * d
    ts = t_lift + np.linspace(0.0, lift / lift_speed, 11)
    zs = (ts - t_lift) * lift_speed
    motion = s.dem.PrescribedMotion(
        ts,
        np.column_stack([np.zeros_like(zs), np.zeros_like(zs), zs]),
        np.tile([1.0, 0.0, 0.0, 0.0], (ts.size, 1)),
    )
    sim.add_mesh(verts, faces, s.wall_material, name="cylinder", motion=motion)
    attach_vtk(sim, s.vtk_dir, 0.05)
    sim.run(t_lift, progress=s.progress)
    # bulk density of the settled fill inside the cylinder (2 d clear of wall, floor and surface)
    pos, rad = sim.spheres.positions, sim.spheres.radii
    top_fill = surface_height(pos, rad, 0.5 * radius, d)
    r_s = radius - 2 * d
    bulk = math.nan
    if r_s > d and top_fill - 4 * d > d:
        half = r_s / math.sqrt(2.0)  # square sampling box inscribed in the sampling circle
        lo = np.array([-half, -half, 2 * d])
        hi = np.array([half, half, top_fill - 2 * d])
        bulk = solid_fraction(pos, rad, lo, hi, n=32) * s.material.density
    sim.run(lift / lift_speed, progress=s.progress)
    sim.run(s.rest_time, progress=s.progress)  # spreads for at least rest_time, then must come to rest
    settled = run_until_rest(sim, max(s.max_time - sim.time, 0.05), s.v_rest, s.progress)
    geometry = {
        "cylinder_radius_m": radius,
        "cylinder_height_m": tube_height,
        "lift_speed_m_s": lift_speed,
        "settled_fill_height_m": top_fill,
        "pile_top_limit_m": lift,
        "particle_diameter_m": d,
    }
    return sim, inserted, geometry, bulk, settled


