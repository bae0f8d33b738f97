"""Angle of repose in a periodic slice (low seed scatter, for calibration): pour and drain.

The domain is periodic along y with period ``L = slice_length_diameters * d`` (``d`` the
particle's volume-equivalent diameter [m]); a raised strip (a triangle mesh spanning the
period) of width ``2 b`` stands 4 d above the domain floor, with a rim one diameter high along
each edge (it pins the toe layer; on a bare edge the spheres roll off one by one and the ridge
erodes for seconds). Strip and rims touch the particles with the particle-particle
interaction (a base as rough as the material, as a lab fixed base with a glued particle
layer). Material that leaves the strip falls out of the domain and is removed.

``slice_pedestal_pour``: ``count`` particles are poured in ``pour_batches`` batches from a
line source (width 2 max(2 d, 0.2 b), the full period long) kept 2 d above the crest; b is
set so the poured bulk volume is ``SLICE_POUR_EXCESS`` = 3.5 times that of a 35 deg ridge on
the strip, so the retained ridge is limited by the friction, not by the supply (about 58 % of
the soft spheres stay). ``slice_pedestal_drain``: a block of ``count`` particles (height 0.35
x width) settles on the strip between two frictionless retaining walls, which are then pulled
outward at 1 m/s; the excess drains off both edges.

Both run ``rest_time_s`` after the pour/release, then until rest (mean speed < 0.01
sqrt(g d)) or ``max_time_s`` of simulated time: the soft test spheres still creep at 4 s (the
ridge keeps shedding spheres over the rims), so a calibration fixes ``max_time_s`` and
compares states at the same time. Measurement
(:func:`~wheelloader.calibration.angle.measure_ridge_angle`): the free surface is traced by a
probe sphere; per 2 d long y-segment and per flank a Theil-Sen line (Sen, J. Am. Stat. Assoc.
63 (1968) 1379) through the surface between 15 % and 85 % of the ridge height and above the
toe layer (one diameter) gives a flank angle (mean ``geometry["flank_angle_deg"]``, spread
``angle_spread_deg`` over the fits). The reported ``angle_deg`` is the **fixed-base angle**
atan(A / b^2) [deg], A [m^2] the cross-section under the sphere tops averaged along y: the
angle of the triangular ridge of the same cross-section on the same base. It is an integral
over the whole ridge and scattered 0.42 deg between seeds (3000 poured soft spheres, L = 6 d)
against 1.8 deg for the mean flank fit of the same runs (docs/validation-calibration.md,
section 5.1). The ridge of spheres on a rimmed fixed base is a dome, not a triangle, so the
fixed-base angle (57 deg there) lies well above the flank angle (38 deg): compare it only with
a fixed-base measurement made the same way.
"""

from __future__ import annotations

import math

import numpy as np

from ..constants import GRAVITY
from ..errors import SimulationError
from .angle import measure_ridge_angle
from .lab import (
    ReposeRun,
    attach_vtk,
    column_tops,
    insert_particles,
    new_simulation,
    run_until_rest,
    slab_mesh,
    steel,
    wall_mesh,
)
from .repose_result import ReposeTestResult, packed_result

__all__ = ["slice_test", "SLICE_FILL_ASPECT", "SLICE_RIM_DIAMETERS", "SLICE_POUR_EXCESS", "SLICE_MIN_COUNT"]

#: settled fill height / pedestal width of the slice drain: the block stands higher than a ridge of
#: up to atan(2 x 0.45) = 42 deg, so the ridge has its apex (steeper material leaves a plateau)
SLICE_FILL_ASPECT = 0.35
#: height of the rims along the strip edges, in particle diameters (one pinned layer)
SLICE_RIM_DIAMETERS = 1.0
#: the slice pour pours this many times the bulk volume of a 35 deg ridge on its strip. With 2.0
#: the soft spheres kept 85-88 % of the poured mass and the fixed-base angle (52-54 deg) sat at the
#: supply limit (54.5 deg), measuring the supply instead of the friction
SLICE_POUR_EXCESS = 3.5
#: fewest particles of a slice drain: a pedestal narrower than ~12 diameters leaves a ridge too
#: low (a few layers) for a flank fit
SLICE_MIN_COUNT = 300



def slice_test(s: ReposeRun) -> ReposeTestResult:
    """``slice_pedestal_pour`` or ``slice_pedestal_drain`` (``s.spec.method``): build the ridge, let
    it come to rest and measure it (module docstring)."""
    build = _slice_pedestal_pour if s.spec.method == "slice_pedestal_pour" else _slice_pedestal_drain
    sim, z0, inserted, geometry, settled = build(s)
    return _ridge_result(sim, s, z0, inserted, geometry, settled)


def _slice_pedestal_drain(s: ReposeRun):
    """Fill a block on a raised strip between two retaining walls, pull the walls away, let the
    excess drain off both edges of the strip; periodic along the strip (y)."""
    from ..dem.insertion import BoxRegion

    d = s.p.d_eq
    length = s.spec.slice_length_diameters * d
    # bulk volume = width x fill height x length with fill height = aspect x width
    width = math.sqrt(s.bulk_volume / (SLICE_FILL_ASPECT * length))
    half = 0.5 * width
    fill_height = SLICE_FILL_ASPECT * width
    loose_height = fill_height * 0.58 / s.p.loose_fraction + 2 * d
    z0 = 4 * d  # the strip stands above the domain floor: what drains off falls out and is removed
    gap = 8 * d  # the walls move this far out, clear of the material falling past the edges
    wall_top = z0 + loose_height + 2 * d
    sim = new_simulation(
        (-half - gap - 2 * d, 0.0, 0.0),
        (half + gap + 2 * d, length, wall_top + 2 * d),
        s.seed,
        s.threads,
        periodic=(False, True, False),
    )
    sim.set_interaction(s.material, s.material, s.interaction)
    sim.set_interaction(s.material, s.wall_material, s.interaction)
    # the retaining walls are frictionless: their release must not drag the block's faces
    retainer = steel("retainer")
    sim.set_interaction(
        s.material,
        retainer,
        s.dem.Interaction(
            restitution=s.interaction.restitution,
            static_friction=0.0,
            rolling_friction=0.0,
            rolling_model=s.interaction.rolling_model,
        ),
    )
    region = BoxRegion((-half, 0.0, z0), (half, length, z0 + loose_height))
    inserted = insert_particles(sim, s.p, region, s.count, s.material, s.rng)
    # walls after the first particles (the engine sizes the wall history then); the strip spans the
    # period exactly, so it needs no periodic image
    _strip_with_rims(sim, s.wall_material, half, length, z0, d)
    t_fall = math.sqrt(2.0 * loose_height / GRAVITY)
    t_release = t_fall + 0.25
    release_speed = 1.0  # m/s, quick next to the drain (~sqrt(g h) ~ 0.3 m/s)
    ts = t_release + np.linspace(0.0, gap / release_speed, 11)
    for sign, name in ((-1.0, "wall_left"), (1.0, "wall_right")):
        wv, wf = wall_mesh(sign * half, 0.0, length, z0 - d, wall_top, 4 * d)
        xs = sign * (ts - t_release) * release_speed
        motion = s.dem.PrescribedMotion(
            ts,
            np.column_stack([xs, np.zeros_like(xs), np.zeros_like(xs)]),
            np.tile([1.0, 0.0, 0.0, 0.0], (ts.size, 1)),
        )
        sim.add_mesh(wv, wf, retainer, name=name, motion=motion)
    attach_vtk(sim, s.vtk_dir, 0.05)
    sim.run(t_release, progress=s.progress)
    pos, rad = sim.spheres.positions, sim.spheres.radii
    settled_fill = float(np.median(column_tops(pos, rad, d)))
    sim.run(gap / release_speed, progress=s.progress)
    sim.run(s.rest_time, progress=s.progress)
    settled = run_until_rest(sim, max(s.max_time - sim.time, 0.05), s.v_rest, s.progress)
    geometry = {
        "pedestal_width_m": width,
        "slice_length_m": length,
        "base_height_m": z0,
        "fill_height_m": settled_fill - z0,
        "particle_diameter_m": d,
        "release_speed_m_s": release_speed,
    }
    return sim, z0, inserted, geometry, settled



def _strip_with_rims(sim, wall_material, half: float, length: float, z0: float, d: float) -> None:
    """The raised strip [-half, half] x [0, length] at z0 (spans the period exactly, so it needs no
    periodic image) and a rim of ``SLICE_RIM_DIAMETERS`` d along each edge."""
    verts, faces = slab_mesh(-half, half, 0.0, length, z0, 4 * d)
    sim.add_mesh(verts, faces, wall_material, name="pedestal")
    # the rim pins the toe layer: on a bare edge the spheres roll off one by one and the ridge
    # erodes for seconds
    for sign in (-1.0, 1.0):
        rv, rf = wall_mesh(sign * half, 0.0, length, z0 - d, z0 + SLICE_RIM_DIAMETERS * d, 4 * d)
        sim.add_mesh(rv, rf, wall_material, name=f"rim_{'left' if sign < 0 else 'right'}")



def _slice_pedestal_pour(s: ReposeRun):
    """Pour in batches from a line source along the strip's axis, kept 2 d above the crest, onto a
    raised strip with rims; the excess spills over the rims and leaves the domain; periodic in y."""
    from ..dem.insertion import BoxRegion

    d = s.p.d_eq
    length = s.spec.slice_length_diameters * d
    # strip half-width b: the poured bulk volume is SLICE_POUR_EXCESS x a 35 deg ridge on it
    # (b^2 tan 35 x length): a ridge of up to atan(3.5 tan 35) = 68 deg cross-section angle can
    # form, so what stays is set by the friction, not by the supply
    half = math.sqrt(s.bulk_volume / (SLICE_POUR_EXCESS * math.tan(math.radians(35.0)) * length))
    zone_half = max(2.0 * d, 0.2 * half)
    batch = max(10, math.ceil(s.count / max(int(s.pour_batches), 1)))
    zone_h = max(3 * d, batch * s.p.volume / (s.p.loose_fraction * 2 * (zone_half - s.p.bounding) * length))
    z0 = 4 * d
    ridge_max = half * math.tan(math.radians(60.0))
    sim = new_simulation(
        (-half - 6 * d, 0.0, 0.0),
        (half + 6 * d, length, z0 + ridge_max + zone_h + 8 * d),
        s.seed,
        s.threads,
        periodic=(False, True, False),
    )
    sim.set_interaction(s.material, s.material, s.interaction)
    sim.set_interaction(s.material, s.wall_material, s.interaction)
    inserted = 0

    def pour_batch() -> int:
        on = sim.spheres.positions[:, 2] > z0 if len(sim.spheres) else np.zeros(0, bool)
        top = float((sim.spheres.positions[on, 2] + sim.spheres.radii[on]).max()) if np.any(on) else z0
        lo = (-zone_half, 0.0, max(top, z0) + 2 * d)
        region = BoxRegion(lo, (zone_half, length, lo[2] + zone_h))
        return insert_particles(sim, s.p, region, min(batch, s.count - inserted), s.material, s.rng)

    inserted += pour_batch()  # walls after the first particles (the engine sizes wall history then)
    _strip_with_rims(sim, s.wall_material, half, length, z0, d)
    attach_vtk(sim, s.vtk_dir, 0.05)
    fall = math.sqrt(2.0 * (zone_h + 2 * d) / GRAVITY)
    sim.run(fall, progress=s.progress)
    while inserted < s.count and sim.time < s.max_time:
        inserted += pour_batch()
        sim.run(fall, progress=s.progress)
    sim.run(s.rest_time, progress=s.progress)
    settled = run_until_rest(sim, max(s.max_time - sim.time, 0.05), s.v_rest, s.progress)
    geometry = {
        "pedestal_width_m": 2 * half,
        "slice_length_m": length,
        "base_height_m": z0,
        "particle_diameter_m": d,
        "pour_zone_half_width_m": zone_half,
        "pour_batch": batch,
    }
    return sim, z0, inserted, geometry, settled



def _ridge_result(sim, s: ReposeRun, z0, inserted, geometry, settled) -> ReposeTestResult:
    """Measure the drained ridge (:func:`measure_ridge_angle`) and pack a :class:`ReposeTestResult`."""
    d = s.p.d_eq
    pos, rad = sim.spheres.positions, sim.spheres.radii
    half = 0.5 * geometry["pedestal_width_m"]
    length = geometry["slice_length_m"]
    on_base = (pos[:, 2] > z0) & (np.abs(pos[:, 0]) < half + d)
    if np.count_nonzero(on_base) < 10:
        raise SimulationError(
            f"only {int(np.count_nonzero(on_base))} particles stayed on the pedestal strip; the material "
            "drained off entirely (friction too low for a heap?)"
        )
    m = measure_ridge_angle(
        pos[on_base],
        rad[on_base],
        period_y=(0.0, length),
        n_segments=max(1, int(length / (2.0 * d))),
        axis_x=0.0,
        floor_z=z0,
        bin_width=d,
        base_half_width=half,
    )
    geometry = {
        **geometry,
        "flank_angle_deg": m.angle_deg,
        "flank_spread_deg": m.spread_deg,
        "left_flank_deg": m.left_deg,
        "right_flank_deg": m.right_deg,
        "flank_fits": m.fits,
        "fixed_base_angle_deg": m.fixed_base_angle_deg,
        "cross_section_m2": m.cross_section_m2,
    }
    measured = {
        # the fixed-base angle: an integral over the ridge, far less seed scatter than the flank fits
        "angle_deg": m.fixed_base_angle_deg,
        "angle_spread_deg": m.spread_deg,
        "sector_angles_deg": [float(a) for a in m.flank_angles_deg.ravel()],
        "pile_height_m": m.height_m,
        "bulk_density_kg_m3": math.nan,
        "particles": int(np.count_nonzero(on_base)),
    }
    return packed_result(sim, s, measured, inserted, s.started_at, settled, geometry)


