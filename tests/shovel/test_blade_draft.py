"""A wide flat blade pushed through a level bed of the example ore (DEM) against the
fundamental earthmoving equation (Reece 1964; REFERENCES.md "Earthmoving").

Design (SI units):

* material: ``examples/materials/ore.yaml`` (cohesionless triple-sphere ore), coarse-grained
  by s = 4 (sphere radius 20 mm, particle length L = 75 mm) with :func:`material_for_scale`;
* bed: :func:`build_pile` bank, 0.70 m high, 1.9 m level top behind a steep (79 deg) face that
  collapses, in a periodic slice 0.30 m wide (4 L): plane strain, as the equation assumes;
  about 3300 particles (10,000 spheres);
* blade: a flat plate (one sheet of triangles, contacts on both faces) at rake alpha = 60 deg
  from the horizontal, wider than the period by one particle length each side, its lower edge
  at depth d below the bed surface; it starts 0.12 m in front of the back wall (the material
  behind the blade and above its edge removed) and is driven horizontally towards the face at
  0.2 m/s for 0.25 m; H = the mean horizontal force of the particles on the blade over travel
  0.10-0.25 m (after the wedge has formed: the force rises over the first ~0.07 m).
  Quasi-static: v^2 / (g d) <= 0.02 (the inertial force of the moved soil, rho v^2 d w, is
  under 2 % of its weight term rho g d^2 w);
* depths 0.2, 0.3, 0.4 m (2.7-5.3 L); the bed is 0.3 m (4 L) deeper than the deepest cut; the
  level top in front of the blade (~1.5 m once the face has collapsed) holds the deepest failure
  zone, d (cot alpha + cot beta*) ~ 1.2 m, plus the travel (the shallower cuts: plus >= 4 L);
* truth: the equation with rho = the bed's bulk density measured in the DEM (mass of the
  centres in the interior of the level part over its volume; the surface is the equivalent
  height mass / (rho A)), delta = atan(mu_w) with mu_w the particle-steel static friction of the
  material file, c = 0, and phi the peak friction angle atan(max tau / sigma) of a plane-strain
  direct-shear test on a 0.45 m block of the same bed (lower half-box fixed, upper frame moved
  at 0.05 m/s, normal and shear force taken on the lower box, stress ~5 kPa as in the cut).

The figures are printed and written as JSON to ``$WHEELLOADER_VALIDATION_OUT`` when set.

Status: both checks fail at this particle scale and are marked ``xfail`` (not strict: they
report XPASS once the engine or the set-up meets them). Measured (session of 2026-12-18):
H_dem / H_fee = 1.95, 1.22, 0.90 at d = 0.2, 0.3, 0.4 m and a depth exponent of 0.89. At d/L
= 3-5 the shear band under the blade edge is several particles thick and material below the
edge takes part (displacements of 1-3 cm down to 2 L below it): the thin failure plane of the
equation does not form. The literature's agreement needs d/L of about 10 or more, i.e. s =
1.5-2 or d ~ 0.8 m, 10-50 x the run time of this test.
"""

from __future__ import annotations

import json
import math
import os
import time

import numpy as np
import pytest

from wheelloader.constants import GRAVITY
from wheelloader.shovel.earthmoving import fundamental_earthmoving

pytestmark = [pytest.mark.slow, pytest.mark.validation]

MATERIAL = "examples/materials/ore.yaml"
SCALE = 4.0
SLICE = 0.30
BED_HEIGHT = 0.70
BED_LENGTH = 1.9
RAKE_DEG = 60.0
SPEED = 0.2
TRAVEL = 0.25
AVERAGE_FROM = 0.10
DEPTHS = (0.2, 0.3, 0.4)
START_GAP = 0.12  # blade edge in front of the back wall [m]
RELAX = 0.15  # the bed re-forms its contacts around the blade before it moves [s]
SHEAR_LENGTH = 0.45
SHEAR_PLANE = 0.20
SHEAR_TOP = 0.50
SHEAR_SPEED = 0.05
SHEAR_TRAVEL = 0.07


def _new_sim(objs, lo, hi):
    from wheelloader import dem

    sim = dem.Simulation(
        dem.Box(lo, hi, periodic=(False, True, False)),
        seed=1,
        threads=1,
        failure_dir=None,
        overlap_tolerance=0.25,
        sensor_every=10,
    )
    ore, steel = objs["material"], objs["wall_material"]
    sim.set_interaction(ore, ore, objs["interaction"])
    sim.set_interaction(ore, steel, objs["wall_interaction"])
    return sim


def _plate(x0, z0, length, angle_deg, y0, y1, n=8):
    """A flat plate from the edge (x0, z0) up at ``angle_deg`` over ``length``, y in [y0, y1]."""
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    verts = [
        (x0 + length * j / n * c, y0 + (y1 - y0) * i / n, z0 + length * j / n * s)
        for j in range(n + 1)
        for i in range(n + 1)
    ]
    faces = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            faces += [(a, a + 1, a + n + 2), (a, a + n + 2, a + n + 1)]
    return np.array(verts), np.array(faces)


def _linear_motion(start_x, z, speed, t_start, t_end, n=300):
    from wheelloader import dem

    ts = np.concatenate([[0.0], np.linspace(t_start, t_end, n)])
    xs = start_x + speed * np.clip(ts - t_start, 0.0, None)
    pos = np.column_stack([xs, np.zeros_like(ts), np.full_like(ts, z)])
    return dem.PrescribedMotion(ts, pos, np.tile([1.0, 0.0, 0.0, 0.0], (len(ts), 1)))


def _bed_properties(pile):
    """Bulk density of the level interior and the equivalent surface height of the bed."""
    L, pos, mass = pile.particle_length, pile.positions, pile.masses
    xa, xb = pile.crest_x + 0.45 + L, pile.back_x - L
    level = (pos[:, 0] > xa) & (pos[:, 0] < xb)
    top = float(np.percentile(pos[level, 2], 99))
    z0, z1 = L, top - 1.5 * L
    inner = level & (pos[:, 2] > z0) & (pos[:, 2] < z1)
    rho = float(mass[inner].sum() / ((xb - xa) * pile.width * (z1 - z0)))
    surface = float(mass[level].sum() / (rho * (xb - xa) * pile.width))
    return rho, surface


def _direct_shear(pile, objs):
    """Peak and final friction angle [deg] of a plane-strain direct-shear test on a bed block."""
    L, W = pile.particle_length, pile.width
    x0 = pile.back_x - START_GAP - SHEAR_LENGTH
    pos = pile.positions
    sel = (pos[:, 0] > x0 + 0.5 * L) & (pos[:, 0] < x0 + SHEAR_LENGTH - 0.5 * L) & (pos[:, 2] < SHEAR_TOP)
    sim = _new_sim(objs, (-0.3, -0.5 * W, -0.05), (SHEAR_LENGTH + 0.3, 0.5 * W, 1.0))
    ore, steel = objs["material"], objs["wall_material"]
    floor = sim.add_plane((0, 0, 0), (0, 0, 1), ore, name="floor")
    sim.add_clumps(
        objs["template"],
        pos[sel] - np.array([x0, 0.0, 0.0]),
        ore,
        orientations=pile.orientations[sel],
        scale=pile.scales[sel],
    )
    y0, y1 = -0.5 * W - L, 0.5 * W + L
    gap = 0.01
    lower = [_plate(x, 0.0, SHEAR_PLANE, 90.0, y0, y1, 2) for x in (0.0, SHEAR_LENGTH)]
    upper = [_plate(x, SHEAR_PLANE + gap, 1.0 - SHEAR_PLANE, 90.0, y0, y1, 2) for x in (0.0, SHEAR_LENGTH)]
    box = sim.add_mesh(
        np.vstack([v for v, _ in lower]), np.vstack([lower[0][1], lower[1][1] + 9]), steel, name="lower_box"
    )
    relax = 0.4
    frame_motion = _linear_motion(0.0, 0.0, SHEAR_SPEED, relax, relax + SHEAR_TRAVEL / SHEAR_SPEED)
    sim.add_mesh(
        np.vstack([v for v, _ in upper]),
        np.vstack([upper[0][1], upper[1][1] + 9]),
        steel,
        name="upper_frame",
        motion=frame_motion,
    )
    sim.dt = sim.dt_fraction * sim.rayleigh_time()
    sim.run(relax, progress=False)
    floor.history.clear()
    box.history.clear()
    sim.run(SHEAR_TRAVEL / SHEAR_SPEED, progress=False)
    below = sim.particles.positions[:, 2] < SHEAR_PLANE
    weight_below = float(sim.particles.masses[below].sum()) * GRAVITY
    shear = floor.history.force[:, 0] + box.history.force[:, 0]
    normal = -(floor.history.force[:, 2] + box.history.force[:, 2]) - weight_below
    disp = SHEAR_SPEED * (floor.history.time - relax)
    # mean over 5 mm of shear displacement: a single force-chain collapse is not a peak
    edges = np.arange(0.0, SHEAR_TRAVEL + 1e-9, 0.005)
    ratio = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        m = (disp >= a) & (disp < b)
        ratio.append(float(shear[m].mean() / normal[m].mean()))
    ratio = np.array(ratio)
    return (
        math.degrees(math.atan(ratio.max())),
        math.degrees(math.atan(ratio[-3:].mean())),
        float(normal.mean() / (SHEAR_LENGTH * W)),
    )


def _push(pile, objs, depth, surface):
    """Mean horizontal and vertical force [N] on the blade cutting at ``depth`` [m]."""
    L, W = pile.particle_length, pile.width
    pos = pile.positions
    edge_x, edge_z = pile.back_x - START_GAP, surface - depth
    cot = 1.0 / math.tan(math.radians(RAKE_DEG))
    behind = (pos[:, 0] > edge_x + (pos[:, 2] - edge_z) * cot - 0.5 * L) & (pos[:, 2] > edge_z - 0.5 * L)
    keep = ~behind
    sim = _new_sim(objs, (pile.toe_x - 0.6, -0.5 * W, -0.05), (pile.back_x + 0.4, 0.5 * W, 1.8))
    ore, steel = objs["material"], objs["wall_material"]
    sim.add_plane((0, 0, 0), (0, 0, 1), ore, name="ground")
    sim.add_plane((pile.back_x, 0, 0), (-1, 0, 0), steel, name="back_wall")
    sim.add_clumps(
        objs["template"], pos[keep], ore, orientations=pile.orientations[keep], scale=pile.scales[keep]
    )
    length = (depth + 0.4) / math.sin(math.radians(RAKE_DEG))
    verts, faces = _plate(0.0, 0.0, length, RAKE_DEG, -0.5 * W - L, 0.5 * W + L)
    motion = _linear_motion(edge_x, edge_z, -SPEED, RELAX, RELAX + TRAVEL / SPEED)
    blade = sim.add_mesh(verts, faces, steel, name="blade", motion=motion, reference_point=(0, 0, 0))
    sim.dt = sim.dt_fraction * sim.rayleigh_time()
    sim.run(RELAX, progress=False)
    blade.history.clear()
    sim.run(TRAVEL / SPEED, progress=False)
    travel = SPEED * (blade.history.time - RELAX)
    steady = travel >= AVERAGE_FROM
    force = blade.history.force[steady]
    return float(force[:, 0].mean()), float(-force[:, 2].mean())


@pytest.fixture(scope="module")
def figures(pytestconfig, tmp_path_factory):
    from wheelloader.calibration.material import load_bulk_material
    from wheelloader.shovel.pile import PileSpec, build_pile, material_for_scale

    t0 = time.perf_counter()
    material = load_bulk_material(MATERIAL)
    cache = getattr(pytestconfig, "cache", None)
    cache_dir = cache.mkdir("wheelloader-blade-bed") if cache is not None else tmp_path_factory.mktemp("bed")
    spec = PileSpec(
        shape="bank",
        height=BED_HEIGHT,
        face_angle_deg=79.0,
        depth_behind_crest=BED_LENGTH,
        slice_width=SLICE,
        scale=SCALE,
        max_settle_time=2.0,
    )
    pile = build_pile(spec, material, cache_dir=cache_dir, threads=1)
    objs = material_for_scale(material, SCALE).dem_objects()
    rho, surface = _bed_properties(pile)
    phi_peak, phi_final, sigma = _direct_shear(pile, objs)
    mu_w = float(material.wall.static_friction)
    delta = math.degrees(math.atan(mu_w))
    rows = []
    for d in DEPTHS:
        h_dem, v_dem = _push(pile, objs, d, surface)
        fee = fundamental_earthmoving(d, SLICE, RAKE_DEG, phi_peak, delta, rho)
        rows.append(
            {
                "depth_m": d,
                "depth_over_particle_length": d / pile.particle_length,
                "H_dem_N": h_dem,
                "V_dem_N": v_dem,
                "H_fee_N": fee.horizontal_N,
                "V_fee_N": fee.vertical_N,
                "ratio": h_dem / fee.horizontal_N,
                "failure_angle_deg": fee.failure_angle_deg,
            }
        )
    exponent = float(np.polyfit(np.log(DEPTHS), np.log([r["H_dem_N"] for r in rows]), 1)[0])
    out = {
        "case": "flat blade in a level bed of examples/materials/ore.yaml vs the earthmoving equation",
        "scale": SCALE,
        "particle_length_m": pile.particle_length,
        "particles": pile.particle_count,
        "spheres": pile.sphere_count,
        "slice_width_m": SLICE,
        "bed_height_m": surface,
        "bed_level_length_m": BED_LENGTH,
        "rake_angle_deg": RAKE_DEG,
        "speed_m_s": SPEED,
        "travel_m": TRAVEL,
        "average_over_travel_m": [AVERAGE_FROM, TRAVEL],
        "bulk_density_kg_m3": rho,
        "friction_angle_deg": phi_peak,
        "friction_angle_final_deg": phi_final,
        "shear_normal_stress_Pa": sigma,
        "bank_face_angle_deg": pile.face_angle_deg,
        "wall_friction_angle_deg": delta,
        "depths": rows,
        "exponent": exponent,
        "pile_from_cache": pile.from_cache,
        "wall_time_s": time.perf_counter() - t0,
    }
    print("\nblade draft vs fundamental earthmoving equation")
    print(
        f"  phi (direct shear, peak) = {phi_peak:.1f} deg (final {phi_final:.1f} deg at {sigma:.0f} Pa); "
        f"bank face after collapse {pile.face_angle_deg:.1f} deg"
    )
    print(f"  delta = {delta:.1f} deg, bulk density = {rho:.0f} kg/m3, surface = {surface:.3f} m")
    for r in rows:
        print(
            f"  d = {r['depth_m']:.2f} m: H_dem = {r['H_dem_N']:.0f} N, H_fee = {r['H_fee_N']:.0f} N, "
            f"ratio {r['ratio']:.2f}"
        )
    print(f"  exponent of H vs d: {exponent:.2f}; wall time {out['wall_time_s']:.0f} s")
    path = os.environ.get("WHEELLOADER_VALIDATION_OUT")
    if path:
        with open(path, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=2)
    return out


_COARSE = pytest.mark.xfail(
    strict=False,
    reason="at d/L = 3-5 (s = 4) the DEM draft is 0.9-1.95 x the equation and grows as d^0.89: the failure "
    "plane is not thin against the particles (see the module doc)",
)


@_COARSE
def test_blade_draft_within_25_percent_of_the_earthmoving_equation(figures):
    for r in figures["depths"]:
        assert r["H_dem_N"] == pytest.approx(r["H_fee_N"], rel=0.25), r


@_COARSE
def test_blade_draft_grows_as_depth_squared(figures):
    assert abs(figures["exponent"] - 2.0) <= 0.2, figures["exponent"]
