"""Angle of repose of a poured heap: onto a pedestal disc, or onto the plate (fixed funnel).

``pedestal_pour``: particles are poured in batches from a narrow zone above a circular
pedestal of radius R (a mesh disc); the cone grows until its toe reaches the rim, the excess
falls off the pedestal and leaves the domain. ``funnel_pour``: the same pour onto the plate
itself (a free heap, the fixed-funnel method of ISO 4324; the pour zone rises with the heap
like a funnel outlet kept 2 d above it). Sizes scale with the particle's volume-equivalent
diameter ``d`` [m]; the free-surface angle is measured by
:func:`~wheelloader.calibration.angle.measure_repose_angle`.
"""

from __future__ import annotations

import math

from ..constants import GRAVITY
from .lab import ReposeRun, attach_vtk, disc_mesh, insert_particles, new_simulation, run_until_rest
from .repose_result import ReposeTestResult, pile_result

__all__ = ["pour_test"]


def pour_test(s: ReposeRun) -> ReposeTestResult:
    """``pedestal_pour`` or ``funnel_pour`` (``s.spec.method``): pour, let the heap come to rest and
    measure it (module docstring)."""
    sim, floor_z, inserted, geometry, settled = _pour(s, pedestal=s.spec.method == "pedestal_pour")
    return pile_result(sim, s, floor_z, inserted, geometry, math.nan, settled)


def _pour(s: ReposeRun, pedestal: bool):
    """Pour in batches from a narrow zone kept 2 d above the heap top (a funnel outlet that rises
    with the heap), onto a pedestal disc (``pedestal``) or onto the plate (free heap)."""
    from ..dem.insertion import CylinderRegion

    d = s.p.d_eq
    if pedestal:
        # pedestal sized so that about 70 % of the material forms a 35 deg cone on it
        radius = (3.0 * 0.7 * s.bulk_volume / (math.pi * math.tan(math.radians(35.0)))) ** (1.0 / 3.0)
        z0 = 6 * d  # the pedestal stands above the domain floor: what falls off leaves and is removed
        span = radius + 6 * d
    else:
        # a free heap: room for a 15 deg cone of all the material
        radius = (3.0 * s.bulk_volume / (math.pi * math.tan(math.radians(15.0)))) ** (1.0 / 3.0)
        z0 = 0.0
        span = radius + 4 * d
    zone_r = max(0.12 * radius, 2.5 * d)
    # a stream of small batches: one large batch falls as a column and collapses, spreading the heap
    # flat (measured: 3 deg for the ore with four batches); the next batch follows when the previous
    # one has fallen through the zone
    batch = max(10, math.ceil(s.count / max(int(s.pour_batches), 1)))
    zone_h = max(6 * d, batch * s.p.volume / (s.p.loose_fraction * math.pi * (zone_r - s.p.bounding) ** 2))

    # highest possible heap: all the material in a 55 deg cone
    cone = (3.0 * s.bulk_volume * math.tan(math.radians(55.0)) ** 2 / math.pi) ** (1.0 / 3.0) + 4 * d
    sim = new_simulation(
        (-span, -span, z0 - (6 * d if pedestal else d)),
        (span, span, z0 + cone + zone_h + 8 * d),
        s.seed,
        s.threads,
    )
    sim.set_interaction(s.material, s.material, s.interaction)
    sim.set_interaction(s.material, s.wall_material, s.wall_interaction)

    def pour_batch() -> int:
        top = float((sim.spheres.positions[:, 2] + sim.spheres.radii).max()) if len(sim.spheres) else z0
        region = CylinderRegion((0.0, 0.0, max(top, z0) + 2 * d), zone_r, zone_h)
        return insert_particles(sim, s.p, region, min(batch, s.count - inserted), s.material, s.rng)

    inserted = 0
    inserted += pour_batch()  # walls after the first particles (the engine sizes wall history then)
    if pedestal:
        verts, faces = disc_mesh(radius, z0)
        sim.add_mesh(verts, faces, s.wall_material, name="pedestal")
    else:
        sim.add_plane(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), material=s.wall_material, name="plate")
    attach_vtk(sim, s.vtk_dir, 0.05)
    fall = math.sqrt(2.0 * (zone_h + 2 * d) / GRAVITY)
    sim.run(fall, progress=s.progress)
    while inserted < s.count and sim.time < s.max_time:
        added = pour_batch()
        inserted += added
        sim.run(fall, progress=s.progress)
    sim.run(s.rest_time, progress=s.progress)  # spreads for at least rest_time, then must come to rest
    settled = run_until_rest(sim, max(s.max_time - sim.time, 0.05), s.v_rest, s.progress)
    key = "pedestal" if pedestal else "heap_room"
    geometry = {
        f"{key}_radius_m": radius,
        "base_height_m": z0,
        "particle_diameter_m": d,
        "pour_zone_radius_m": zone_r,
    }
    return sim, z0, inserted, geometry, settled


