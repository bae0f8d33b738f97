"""Virtual laboratory tests on the DEM engine: bulk density and angle of repose.

Every size below is set from the particle size, so a test scales with the material:
``d`` is the volume-equivalent diameter of one (scaled) particle [m].

Bulk density (:func:`bulk_density_test`)
    A square container of side ``container_diameters * d`` (>= 10 d) made of five plane
    walls is filled by random loose packing and the particles are poured (fall and
    settle under gravity) until their mean speed drops below ``0.01 sqrt(g d)``. The
    bulk density is measured in a central sampling box 2 d clear of every wall and 2 d
    below the free surface, as the solid fraction of that box (the share of 48^3 sample
    points that lie inside a sphere) times the particle density. :func:`calibrate_particle_density`
    closes the loop: rho_p <- rho_p * target / measured until within 1 %.

Angle of repose (:func:`repose_angle_test`)
    ``lifted_cylinder``: a cylinder (triangle mesh) standing on a steel plate is filled,
    the fill settles, the cylinder is lifted at ``lift_speed`` and the pile spreads and
    comes to rest. The cylinder diameter D follows from the particle count and the
    settled height/diameter ``aspect``. ``pedestal_pour``: particles are poured in
    batches from a narrow zone above a circular pedestal of radius R (a mesh disc);
    the cone grows until its toe reaches the rim, the excess falls off the pedestal and
    leaves the domain. ``funnel_pour``: the same pour onto the plate itself (a free heap,
    the fixed-funnel method; the pour zone rises with the heap like a funnel outlet
    kept 2 d above it). All end with the free-surface angle measured by
    :func:`~wheelloader.calibration.angle.measure_repose_angle` (sectors around the
    known axis; plateau and toe excluded).

Angle of repose in a periodic slice (low seed scatter, for calibration)
    The domain is periodic along y with period ``L = slice_length_diameters * d``; a raised
    strip (a triangle mesh spanning the period) of width ``2 b`` stands 4 d above the domain
    floor, with a rim one diameter high along each edge (it pins the toe layer; on a bare
    edge the spheres roll off one by one and the ridge erodes for seconds). Strip and rims
    touch the particles with the particle-particle interaction (a base as rough as the
    material, as a lab fixed base with a glued particle layer). Material that leaves the
    strip falls out of the domain and is removed.
    ``slice_pedestal_pour``: ``count`` particles are poured in ``pour_batches`` batches from
    a line source (width 2 max(2 d, 0.2 b), the full period long) kept 2 d above the crest;
    b is set so the poured bulk volume is ``SLICE_POUR_EXCESS`` = 3.5 times that of a 35 deg
    ridge on the strip, so the retained ridge is limited by the friction, not by the supply
    (about 58 % of the soft spheres stay).
    ``slice_pedestal_drain``: a block of ``count`` particles (height 0.35 x width) settles on
    the strip between two frictionless retaining walls, which are then pulled outward at
    1 m/s; the excess drains off both edges.
    Both run ``rest_time`` [s] after the pour/release, then until rest (mean speed < 0.01
    sqrt(g d)) or ``max_time`` [s] of simulated time: the soft test spheres still creep at
    4 s (the ridge keeps shedding spheres over the rims), so a calibration fixes
    ``max_time`` and compares states at the same time. Measurement
    (:func:`~wheelloader.calibration.angle.measure_ridge_angle`): the free surface is
    traced by a probe sphere; per 2 d long y-segment and per flank a Theil-Sen line through
    the surface between 15 % and 85 % of the ridge height and above the toe layer (one
    diameter) gives a flank angle (mean ``geometry["flank_angle_deg"]``, spread
    ``angle_spread_deg`` over the fits). The reported ``angle_deg`` is the **fixed-base
    angle** atan(A / b^2) [deg], A [m^2] the cross-section under the sphere tops averaged
    along y: the angle of the triangular ridge of the same cross-section on the same base.
    It is an integral over the whole ridge and scattered 0.42 deg between seeds (3000
    poured soft spheres, L = 6 d) against 1.8 deg for the mean flank fit of the same runs
    (docs/validation-calibration.md, section 5.1). The ridge of spheres on a rimmed fixed
    base is a dome, not a triangle, so the fixed-base angle (57 deg there) lies well above
    the flank angle (38 deg): compare it only with a fixed-base measurement made the same way.

Both tests return a result object with the figures and the run metadata (material,
interaction, seed, particle count, removed particles, simulated time, steps, wall time),
show a progress bar (``progress``) and can write VTK frames (``vtk_dir``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, SimulationError
from .angle import measure_repose_angle
from .material import BulkMaterial

__all__ = [
    "replicate_seeds",
    "run_bulk_density_from_config",
    "ReposeTestResult",
    "BulkDensityResult",
    "repose_angle_test",
    "bulk_density_test",
    "calibrate_particle_density",
    "repose_simulation",
    "tube_mesh",
    "disc_mesh",
]

G = 9.81

#: repose-test variants: lifted cylinder (default), pour onto a pedestal disc, free heap poured on the
#: plate, and the low-noise slice: a block drained off a fixed-base strip, periodic along the ridge
REPOSE_METHODS = (
    "lifted_cylinder",
    "pedestal_pour",
    "funnel_pour",
    "slice_pedestal_drain",
    "slice_pedestal_pour",
)
#: the slice variants (periodic along a ridge, angle by :func:`~.angle.measure_ridge_angle`)
SLICE_METHODS = ("slice_pedestal_drain", "slice_pedestal_pour")


# ----------------------------------------------------------------------------- meshes
def tube_mesh(radius: float, height: float, segments: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """Open cylindrical tube, axis +z from z = 0 to ``height`` [m]: (vertices (2s,3), faces (2s,3)).

    The polygon is circumscribed (its flat faces touch the circle of ``radius``), so the
    tube is nowhere narrower than the nominal radius.
    """
    if not (radius > 0 and height > 0 and segments >= 8):
        raise InputError(
            field="tube", value=(radius, height, segments), allowed="radius, height > 0 m, >= 8 segments"
        )
    rc = radius / math.cos(math.pi / segments)
    phi = 2 * math.pi * np.arange(segments) / segments
    ring = np.column_stack([rc * np.cos(phi), rc * np.sin(phi)])
    verts = np.vstack(
        [np.column_stack([ring, np.zeros(segments)]), np.column_stack([ring, np.full(segments, height)])]
    )
    i = np.arange(segments)
    j = (i + 1) % segments
    faces = np.vstack(
        [np.column_stack([i, j, j + segments]), np.column_stack([i, j + segments, i + segments])]
    )
    return verts, faces.astype(np.int64)


def disc_mesh(radius: float, z: float = 0.0, segments: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """Flat disc of ``radius`` [m] at height ``z`` [m], a triangle fan: (vertices, faces)."""
    if not (radius > 0 and segments >= 8):
        raise InputError(field="disc", value=(radius, segments), allowed="radius > 0 m, >= 8 segments")
    phi = 2 * math.pi * np.arange(segments) / segments
    verts = np.vstack(
        [[0.0, 0.0, z], np.column_stack([radius * np.cos(phi), radius * np.sin(phi), np.full(segments, z)])]
    )
    i = np.arange(segments)
    faces = np.column_stack([np.zeros(segments, dtype=np.int64), 1 + i, 1 + (i + 1) % segments])
    return verts, faces.astype(np.int64)


# ----------------------------------------------------------------------------- results
@dataclass
class ReposeTestResult:
    """Outcome of a repose-angle test.

    ``angle_deg`` mean angle over sectors [deg], ``angle_spread_deg`` standard deviation
    over sectors [deg], ``sector_angles_deg``; ``pile_height_m`` [m];
    ``bulk_density_kg_m3`` of the settled fill before the lift (lifted cylinder; NaN
    otherwise); ``particles`` in the final pile, ``removed`` left the domain;
    ``runtime_s`` wall time [s]; ``simulated_time_s`` [s]; ``steps``; ``settled``
    whether the pile came to rest within ``max_time``. A result averaged over several
    realizations (``replicates`` > 1 in :func:`run_repose_from_config`) has ``angle_deg``
    the mean over them, ``angle_sem_deg`` its standard error [deg] (sample standard
    deviation / sqrt(n); NaN for one run), ``replicate_angles_deg`` and ``seeds`` the
    single runs; counts, ``runtime_s`` and ``steps`` are then totals, the rest is the
    first run's.
    """

    angle_deg: float
    angle_spread_deg: float
    sector_angles_deg: list[float]
    pile_height_m: float
    bulk_density_kg_m3: float
    particles: int
    inserted: int
    removed: int
    runtime_s: float
    simulated_time_s: float
    steps: int
    settled: bool
    method: str
    seed: int
    material: dict = field(default_factory=dict)
    interaction: dict = field(default_factory=dict)
    geometry: dict = field(default_factory=dict)
    positions: np.ndarray | None = field(default=None, repr=False)
    radii: np.ndarray | None = field(default=None, repr=False)
    angle_sem_deg: float = math.nan
    replicate_angles_deg: list[float] = field(default_factory=list)
    seeds: list[int] = field(default_factory=list)

    def as_dict(self) -> dict:
        """JSON-able summary (SI units; angles in degrees)."""
        out = {
            k: getattr(self, k)
            for k in (
                "angle_deg",
                "angle_spread_deg",
                "sector_angles_deg",
                "pile_height_m",
                "bulk_density_kg_m3",
                "particles",
                "inserted",
                "removed",
                "runtime_s",
                "simulated_time_s",
                "steps",
                "settled",
                "method",
                "seed",
                "material",
                "interaction",
                "geometry",
                "angle_sem_deg",
                "replicate_angles_deg",
                "seeds",
            )
        }
        return out


@dataclass
class BulkDensityResult:
    """Outcome of a bulk-density test: ``bulk_density_kg_m3``, ``solid_fraction``, sample box, metadata."""

    bulk_density_kg_m3: float
    solid_fraction: float
    particle_density_kg_m3: float
    particles: int
    container_side_m: float
    bed_height_m: float
    sample_lo: tuple[float, float, float]
    sample_hi: tuple[float, float, float]
    runtime_s: float
    simulated_time_s: float
    settled: bool
    seed: int
    material: dict = field(default_factory=dict)
    interaction: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {
            k: getattr(self, k)
            for k in (
                "bulk_density_kg_m3",
                "solid_fraction",
                "particle_density_kg_m3",
                "particles",
                "container_side_m",
                "bed_height_m",
                "sample_lo",
                "sample_hi",
                "runtime_s",
                "simulated_time_s",
                "settled",
                "seed",
                "material",
                "interaction",
            )
        }


# ----------------------------------------------------------------------------- helpers
class _Particle:
    """Size bookkeeping for plain spheres (template None) or clumps of a template."""

    def __init__(self, template: Any, radius: float | None, size_distribution: Any) -> None:
        if template is None:
            if radius is None or not radius > 0:
                raise InputError(
                    field="particle", value=radius, allowed="a dem.ClumpTemplate or a sphere radius > 0 m"
                )
            self.unit_volume = 4.0 / 3.0 * math.pi * radius**3
            self.unit_bounding = float(radius)
            self.unit_sphere_radius = float(radius)
        else:
            self.unit_volume = float(template.volume)
            self.unit_bounding = float(template.bounding_radius)
            self.unit_sphere_radius = float(np.mean(template.radii))
        self.template = template
        self.radius = radius
        self.dist = size_distribution
        # plain spheres: the distribution samples the radius itself; clumps: the scale factor
        mean_scale = 1.0 if size_distribution is None else float(size_distribution.mean())
        if template is None and size_distribution is not None:
            mean_scale = mean_scale / radius
        self.mean_scale = mean_scale
        self.volume = self.unit_volume * mean_scale**3
        self.d_eq = (6.0 * self.volume / math.pi) ** (1.0 / 3.0)
        self.bounding = self.unit_bounding * mean_scale
        # random sequential addition of the bounding spheres reliably reaches 20 % of space (its
        # jamming limit is 38 %); the particles fill the share volume/bounding volume of that
        self.loose_fraction = 0.2 * self.volume / (4.0 / 3.0 * math.pi * self.bounding**3)

    def sample_scales(self, n: int, rng: np.random.Generator) -> np.ndarray:
        if self.dist is None:
            return np.ones(n)
        s = self.dist.sample(n, rng)
        return s / self.radius if self.template is None else s

    def add(
        self, sim: Any, positions: np.ndarray, scales: np.ndarray, material: Any, rng: np.random.Generator
    ):
        from ..dem.insertion import random_quaternions

        if self.template is None:
            return sim.add_spheres(positions, self.radius * scales, material)
        return sim.add_clumps(
            self.template,
            positions,
            material,
            orientations=random_quaternions(len(positions), rng),
            scale=scales,
        )


def _insert(sim, particle: _Particle, region, count: int, material, rng) -> int:
    """Random loose packing of ``count`` particles in ``region`` (no overlap with existing spheres)."""
    from ..dem.insertion import random_loose_packing

    scales = particle.sample_scales(count, rng)
    existing = sim.spheres.positions if len(sim.spheres) else None
    ex_r = sim.spheres.radii if existing is not None else None
    pos, idx = random_loose_packing(
        region, particle.unit_bounding * scales, rng, existing_positions=existing, existing_radii=ex_r
    )
    if len(idx):
        particle.add(sim, pos, scales[idx], material, rng)
    return int(len(idx))


def _mean_speed(sim) -> float:
    v = sim.particles.velocities
    return float(np.mean(np.linalg.norm(v, axis=1))) if len(v) else 0.0


def _run_until_rest(sim, max_time: float, v_rest: float, progress: bool, chunk: float = 0.05) -> bool:
    """Run in chunks until the mean particle speed < ``v_rest`` [m/s] or ``max_time`` [s] passes."""
    t_end = sim.time + max_time
    # sim.run rounds to whole steps: a remainder under half a step would run no step, forever
    while sim.time < t_end - 0.5 * sim.dt:
        sim.run(max(min(chunk, t_end - sim.time), sim.dt), progress=progress)
        if _mean_speed(sim) < v_rest:
            return True
    return False


def _new_sim(domain_lo, domain_hi, seed: int, threads: int | None, periodic=(False, False, False)):
    from .. import dem

    kwargs = {} if threads is None else {"threads": int(threads)}
    return dem.Simulation(
        domain=dem.Box(lo=tuple(domain_lo), hi=tuple(domain_hi), periodic=tuple(periodic)),
        gravity=(0.0, 0.0, -G),
        dt=None,
        seed=int(seed),
        **kwargs,
    )


def _solid_fraction(
    positions: np.ndarray, radii: np.ndarray, lo: np.ndarray, hi: np.ndarray, n: int = 48
) -> float:
    """Share of an n^3 grid of points in the box [lo, hi] that lies inside at least one sphere."""
    from scipy.spatial import cKDTree

    axes = [lo[i] + (np.arange(n) + 0.5) / n * (hi[i] - lo[i]) for i in range(3)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    tree = cKDTree(positions)
    rmax = float(radii.max())
    inside = np.zeros(len(pts), dtype=bool)
    for i, nb in enumerate(tree.query_ball_point(pts, rmax)):
        if nb:
            d = np.linalg.norm(positions[nb] - pts[i], axis=1)
            inside[i] = bool(np.any(d <= radii[nb]))
    return float(inside.mean())


def _vtk_writer(sim, vtk_dir: str | Path | None, every_time: float):
    if vtk_dir is None:
        return
    from ..dem.vtk import VTKWriter

    sim.add_writer(VTKWriter(str(vtk_dir), every_time=every_time))


# ----------------------------------------------------------------------------- bulk density
def bulk_density_test(
    material: Any,
    interaction: Any,
    *,
    particle: Any = None,
    radius: float | None = None,
    size_distribution: Any = None,
    wall_material: Any = None,
    wall_interaction: Any = None,
    container_diameters: float = 10.0,
    fill_height_ratio: float = 0.8,
    seed: int = 0,
    max_time: float = 3.0,
    threads: int | None = None,
    progress: bool = True,
    vtk_dir: str | Path | None = None,
) -> BulkDensityResult:
    """Poured bulk density [kg/m^3] of ``material`` (a ``dem.Material``) with ``interaction``.

    ``particle`` a ``dem.ClumpTemplate`` or None with ``radius`` [m] for plain spheres;
    ``size_distribution`` scale factors (clumps) or radii (spheres); container side
    ``container_diameters`` x the particle's volume-equivalent diameter (>= 10);
    ``fill_height_ratio`` settled bed height / side (sets the particle count);
    ``max_time`` [s] simulated time limit of the settling. Method in the module docstring.
    """
    from .. import dem
    from ..dem.insertion import BoxRegion

    if container_diameters < 10:
        raise InputError(
            field="container_diameters",
            value=container_diameters,
            allowed=">= 10 particle diameters per side",
        )
    wall_material = wall_material or dem.Material(
        "steel", density=7850.0, poisson_ratio=0.3, shear_modulus=7e10
    )
    wall_interaction = wall_interaction or interaction
    start = time.perf_counter()
    rng = np.random.default_rng(seed)
    p = _Particle(particle, radius, size_distribution)
    d = p.d_eq
    side = container_diameters * d
    bed = fill_height_ratio * side
    count = max(20, int(round(0.58 * side * side * bed / p.volume)))  # solid fraction ~0.58 when settled
    loose_height = 0.58 * bed / p.loose_fraction + 2 * d
    half = side / 2
    sim = _new_sim((-half - d, -half - d, -d), (half + d, half + d, loose_height + 4 * d), seed, threads)
    sim.set_interaction(material, material, interaction)
    sim.set_interaction(material, wall_material, wall_interaction)
    inserted = _insert(
        sim, p, BoxRegion((-half, -half, 0.0), (half, half, loose_height)), count, material, rng
    )
    for point, normal in (
        ((0, 0, 0), (0, 0, 1)),
        ((-half, 0, 0), (1, 0, 0)),
        ((half, 0, 0), (-1, 0, 0)),
        ((0, -half, 0), (0, 1, 0)),
        ((0, half, 0), (0, -1, 0)),
    ):
        sim.add_plane(point=point, normal=normal, material=wall_material)
    _vtk_writer(sim, vtk_dir, 0.05)
    settled = _run_until_rest(sim, max_time, 0.01 * math.sqrt(G * d), progress)
    pos, rad = sim.spheres.positions, sim.spheres.radii
    # free surface: median over central columns of the highest sphere top
    top = _surface_height(pos, rad, half - 2 * d, d)
    lo = np.array([-half + 2 * d, -half + 2 * d, 2 * d])
    hi = np.array([half - 2 * d, half - 2 * d, top - 2 * d])
    if hi[2] - lo[2] < d:
        raise SimulationError(
            f"the settled bed ({top:.3g} m) is too shallow for a sampling volume 2 d clear of "
            "the floor and the surface; raise fill_height_ratio"
        )
    phi = _solid_fraction(pos, rad, lo, hi)
    return BulkDensityResult(
        bulk_density_kg_m3=phi * material.density,
        solid_fraction=phi,
        particle_density_kg_m3=material.density,
        particles=inserted,
        container_side_m=side,
        bed_height_m=top,
        sample_lo=tuple(map(float, lo)),
        sample_hi=tuple(map(float, hi)),
        runtime_s=time.perf_counter() - start,
        simulated_time_s=sim.time,
        settled=settled,
        seed=int(seed),
        material=material.to_dict(),
        interaction=interaction.to_dict(),
    )


def _surface_height(pos: np.ndarray, rad: np.ndarray, half: float, d: float) -> float:
    """Median, over square columns of width d inside |x|, |y| < half, of the highest sphere top [m]."""
    sel = (np.abs(pos[:, 0]) < half) & (np.abs(pos[:, 1]) < half)
    if not np.any(sel):
        return float((pos[:, 2] + rad).max())
    ix = np.floor((pos[sel, 0] + half) / d).astype(int)
    iy = np.floor((pos[sel, 1] + half) / d).astype(int)
    cell = ix * 100000 + iy
    tops = pos[sel, 2] + rad[sel]
    order = np.lexsort((-tops, cell))
    first = np.ones(order.size, bool)
    first[1:] = cell[order][1:] != cell[order][:-1]
    return float(np.median(tops[order][first]))


def calibrate_particle_density(
    config: BulkMaterial,
    target_bulk_density: float,
    *,
    tolerance: float = 0.01,
    max_iterations: int = 6,
    seed: int = 0,
    progress: bool = True,
    threads: int | None = None,
) -> tuple[BulkMaterial, list[BulkDensityResult]]:
    """Adjust the particle density until the simulated bulk density is within ``tolerance``
    (relative, default 1 %) of ``target_bulk_density`` [kg/m^3] (paper step 1).

    Update rho_p <- target / mean(phi): the solid fraction phi of a poured bed barely
    depends on the particle density (gravity compaction of stiff particles is small) but
    scatters from run to run, so the running mean of the measured solid fractions is
    used; this converges in one or two steps when the sampling volume is large enough
    for the scatter of phi to be well below the tolerance. Returns the material with the
    calibrated density and the history of tests. Raises SimulationError if it does not
    converge in ``max_iterations``.
    """
    if not (0 < target_bulk_density < 25000):
        raise InputError(
            field="bulk_density_kg_m3",
            value=target_bulk_density,
            allowed="must lie strictly between 0 and 25000 kg/m^3",
        )
    history: list[BulkDensityResult] = []
    cfg = config
    for _ in range(int(max_iterations)):
        res = run_bulk_density_from_config(cfg, seed=seed, progress=progress, threads=threads)
        history.append(res)
        if abs(res.bulk_density_kg_m3 - target_bulk_density) <= tolerance * target_bulk_density:
            return cfg, history
        # the solid fraction barely depends on the particle density but scatters from run to run
        # (the packing is chaotic); its running mean is the best estimate for the next density
        mean_phi = float(np.mean([h.solid_fraction for h in history]))
        new_rho = target_bulk_density / mean_phi
        if not new_rho < 25000:
            raise InputError(
                field="bulk_density_kg_m3",
                value=target_bulk_density,
                allowed=f"needs a particle density of {new_rho:.0f} kg/m^3 (> 25000); check the target",
            )
        cfg = cfg.with_factors({"particle_density": new_rho})
    raise SimulationError(
        f"bulk density did not converge to {target_bulk_density:g} kg/m^3 within "
        f"{max_iterations} iterations (last {history[-1].bulk_density_kg_m3:.1f})"
    )


def _dist_for(cfg: BulkMaterial, objs: dict) -> Any:
    """Size distribution for plain spheres samples radii (scale x radius); for clumps the scale."""
    dist = objs["size_distribution"]
    if dist is None or objs["template"] is not None:
        return dist
    from ..dem.distributions import Uniform

    r = cfg.particle.sphere_radius_m
    return Uniform(cfg.particle.scale_low * r, cfg.particle.scale_high * r)


# ----------------------------------------------------------------------------- repose angle
def repose_angle_test(
    material: Any,
    interaction: Any,
    *,
    particle: Any = None,
    radius: float | None = None,
    count: int = 600,
    method: str = "lifted_cylinder",
    size_distribution: Any = None,
    wall_material: Any = None,
    wall_interaction: Any = None,
    lift_speed: float = 0.05,
    aspect: float = 1.5,
    rest_time: float = 0.4,
    max_time: float = 6.0,
    n_sectors: int = 8,
    seed: int = 0,
    threads: int | None = None,
    progress: bool = True,
    vtk_dir: str | Path | None = None,
    keep_positions: bool = False,
    pour_batches: int = 20,
    slice_length_diameters: float = 12.0,
) -> ReposeTestResult:
    """Angle of repose [deg] of ``material`` (``dem.Material``) with ``interaction`` (``dem.Interaction``).

    ``particle`` a ``dem.ClumpTemplate`` (or None with ``radius`` [m] for spheres);
    ``count`` particles; ``method`` ``"lifted_cylinder"``, ``"pedestal_pour"`` or ``"funnel_pour"``;
    ``lift_speed`` [m/s]; ``aspect`` settled fill height / cylinder diameter;
    ``rest_time`` [s] the pile is left to spread after the lift (or the last pour), then
    the run continues until it is at rest (mean speed < 0.01 sqrt(g d)) or stops at
    ``max_time`` [s] of simulated time (``settled`` says which); ``n_sectors`` of the angle fit;
    ``pour_batches`` the pour variants insert the particles in that many batches, each when
    the previous one has fallen through the pour zone; ``slice_length_diameters`` the
    period of ``"slice_pedestal_drain"`` along the ridge, in particle diameters (>= 6; the
    angle is then fitted in one y-segment per 2 diameters, ``n_sectors`` is not used).
    Method in the module docstring; returns a :class:`ReposeTestResult`.
    """
    from .. import dem

    if method not in REPOSE_METHODS:
        raise InputError(field="method", value=method, allowed=f"one of {', '.join(REPOSE_METHODS)}")
    if int(count) < 50:
        raise InputError(field="count", value=count, allowed=">= 50 particles (a pile needs a flank)")
    if method in SLICE_METHODS and int(count) < SLICE_MIN_COUNT:
        raise InputError(
            field="count",
            value=count,
            allowed=f">= {SLICE_MIN_COUNT} particles for {method} (a ridge needs a flank)",
        )
    if not lift_speed > 0:
        raise InputError(field="lift_speed", value=lift_speed, allowed="must be > 0 m/s")
    if not (math.isfinite(slice_length_diameters) and slice_length_diameters >= 6):
        raise InputError(
            field="slice_length_diameters",
            value=slice_length_diameters,
            allowed=">= 6 particle diameters (at least three 2-diameter segments along the ridge)",
        )
    wall_material = wall_material or dem.Material(
        "steel", density=7850.0, poisson_ratio=0.3, shear_modulus=7e10
    )
    wall_interaction = wall_interaction or interaction
    start = time.perf_counter()
    rng = np.random.default_rng(seed)
    p = _Particle(particle, radius, size_distribution)
    d = p.d_eq
    v_rest = 0.01 * math.sqrt(G * d)
    bulk_volume = int(count) * p.volume / 0.58
    setup = _Setup(
        dem, material, interaction, wall_material, wall_interaction, p, int(count), bulk_volume, rest_time,
        max_time, v_rest, seed, threads, rng, progress, vtk_dir,
    )
    if method == "lifted_cylinder":
        out = _lifted_cylinder(setup, aspect, lift_speed)
    elif method == "slice_pedestal_drain":
        out = _slice_pedestal_drain(setup, slice_length_diameters)
    elif method == "slice_pedestal_pour":
        out = _slice_pedestal_pour(setup, slice_length_diameters, pour_batches)
    else:
        out = _pour(setup, pedestal=method == "pedestal_pour", pour_batches=pour_batches)
    sim, floor_z, inserted, geometry, bulk, settled = out
    pos, rad = sim.spheres.positions, sim.spheres.radii
    if method in SLICE_METHODS:
        return _ridge_result(sim, floor_z, inserted, geometry, settled, p, start, seed, material,
                             interaction, keep_positions, method)
    # the pile: what rests above the plate/pedestal and below the lifted cylinder's rim (a particle
    # wedged in the raised cylinder is not part of the pile)
    on_floor = (pos[:, 2] > floor_z - 1e-9) & (pos[:, 2] < geometry.get("pile_top_limit_m", np.inf))
    m = measure_repose_angle(
        pos[on_floor],
        rad[on_floor],
        n_sectors=n_sectors,
        center=(0.0, 0.0),
        floor_z=floor_z,
        bin_width=2.0 * p.unit_sphere_radius * p.mean_scale,
    )
    measured = {
        "angle_deg": m.angle_deg,
        "angle_spread_deg": m.spread_deg,
        "sector_angles_deg": [float(a) for a in m.sector_angles_deg],
        "pile_height_m": m.height_m,
        "bulk_density_kg_m3": bulk,
        "particles": int(len(sim.particles)),
    }
    return _packed_result(sim, measured, inserted, start, settled, method, seed, material, interaction,
                          geometry, keep_positions)


def _packed_result(
    sim, measured, inserted, start, settled, method, seed, material, interaction, geometry, keep
) -> ReposeTestResult:
    """A :class:`ReposeTestResult` from the ``measured`` figures and the run's own record."""
    pos, rad = sim.spheres.positions, sim.spheres.radii
    return ReposeTestResult(
        **measured,
        inserted=inserted,
        removed=int(sim.removed_count),
        runtime_s=time.perf_counter() - start,
        simulated_time_s=float(sim.time),
        steps=int(sim.step_count),
        settled=settled,
        method=method,
        seed=int(seed),
        material=material.to_dict(),
        interaction=interaction.to_dict(),
        geometry=geometry,
        positions=pos.copy() if keep else None,
        radii=rad.copy() if keep else None,
    )



@dataclass
class _Setup:
    """What every repose-test geometry needs: the DEM module, the two materials and their
    interactions, the particle, the count and bulk volume [m^3], the run control (times [s],
    rest speed [m/s]), the seed, threads, random generator, progress and VTK folder."""

    dem: Any
    material: Any
    interaction: Any
    wall_material: Any
    wall_interaction: Any
    p: _Particle
    count: int
    bulk_volume: float
    rest_time: float
    max_time: float
    v_rest: float
    seed: int
    threads: int | None
    rng: np.random.Generator
    progress: bool
    vtk_dir: str | Path | None


def _lifted_cylinder(s: _Setup, aspect, lift_speed):
    from ..dem.insertion import CylinderRegion

    d = s.p.d_eq
    radius = (s.bulk_volume / (2.0 * math.pi * aspect)) ** (1.0 / 3.0)  # V = pi R^2 (2 aspect R)
    settled_height = 2.0 * aspect * radius
    loose_height = settled_height * 0.58 / s.p.loose_fraction + 2 * d
    tube_height = loose_height + 2 * d
    spread = radius + 2.5 * settled_height + 4 * d  # a 20 deg pile of that volume fits inside
    top = tube_height + settled_height + 6 * d
    sim = _new_sim(
        (-spread, -spread, -d), (spread, spread, top + 2 * d + settled_height + 4 * d), s.seed, s.threads
    )
    sim.set_interaction(s.material, s.material, s.interaction)
    sim.set_interaction(s.material, s.wall_material, s.wall_interaction)
    inner = radius - 0.5 * d  # keep the packing clear of the polygonal tube
    region = CylinderRegion((0.0, 0.0, 0.0), inner, loose_height)
    inserted = _insert(sim, s.p, region, s.count, s.material, s.rng)
    sim.add_plane(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), material=s.wall_material, name="plate")
    verts, faces = tube_mesh(radius, tube_height)
    # the lift starts when the fill has settled: fall time of the loose column plus a settling allowance
    t_fall = math.sqrt(2.0 * loose_height / G)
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
    _vtk_writer(sim, s.vtk_dir, 0.05)
    sim.run(t_lift, progress=s.progress)
    # bulk density of the settled fill inside the cylinder (2 d clear of wall, floor and surface)
    pos, rad = sim.spheres.positions, sim.spheres.radii
    top_fill = _surface_height(pos, rad, 0.5 * radius, d)
    r_s = radius - 2 * d
    bulk = math.nan
    if r_s > d and top_fill - 4 * d > d:
        half = r_s / math.sqrt(2.0)  # square sampling box inscribed in the sampling circle
        lo = np.array([-half, -half, 2 * d])
        hi = np.array([half, half, top_fill - 2 * d])
        bulk = _solid_fraction(pos, rad, lo, hi, n=32) * s.material.density
    sim.run(lift / lift_speed, progress=s.progress)
    sim.run(s.rest_time, progress=s.progress)  # spreads for at least rest_time, then must come to rest
    settled = _run_until_rest(sim, max(s.max_time - sim.time, 0.05), s.v_rest, s.progress)
    geometry = {
        "cylinder_radius_m": radius,
        "cylinder_height_m": tube_height,
        "lift_speed_m_s": lift_speed,
        "settled_fill_height_m": top_fill,
        "pile_top_limit_m": lift,
        "particle_diameter_m": d,
    }
    return sim, 0.0, inserted, geometry, bulk, settled


def _pour(s: _Setup, pedestal: bool, pour_batches: int = 20):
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
    batch = max(10, math.ceil(s.count / max(int(pour_batches), 1)))
    zone_h = max(6 * d, batch * s.p.volume / (s.p.loose_fraction * math.pi * (zone_r - s.p.bounding) ** 2))

    # highest possible heap: all the material in a 55 deg cone
    cone = (3.0 * s.bulk_volume * math.tan(math.radians(55.0)) ** 2 / math.pi) ** (1.0 / 3.0) + 4 * d
    sim = _new_sim(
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
        return _insert(sim, s.p, region, min(batch, s.count - inserted), s.material, s.rng)

    inserted = 0
    inserted += pour_batch()  # walls after the first particles (the engine sizes wall history then)
    if pedestal:
        verts, faces = disc_mesh(radius, z0)
        sim.add_mesh(verts, faces, s.wall_material, name="pedestal")
    else:
        sim.add_plane(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), material=s.wall_material, name="plate")
    _vtk_writer(sim, s.vtk_dir, 0.05)
    fall = math.sqrt(2.0 * (zone_h + 2 * d) / G)
    sim.run(fall, progress=s.progress)
    while inserted < s.count and sim.time < s.max_time:
        added = pour_batch()
        inserted += added
        sim.run(fall, progress=s.progress)
    sim.run(s.rest_time, progress=s.progress)  # spreads for at least rest_time, then must come to rest
    settled = _run_until_rest(sim, max(s.max_time - sim.time, 0.05), s.v_rest, s.progress)
    key = "pedestal" if pedestal else "heap_room"
    geometry = {
        f"{key}_radius_m": radius,
        "base_height_m": z0,
        "particle_diameter_m": d,
        "pour_zone_radius_m": zone_r,
    }
    return sim, z0, inserted, geometry, math.nan, settled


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


def _slab_mesh(x0: float, x1: float, y0: float, y1: float, z: float, cell: float):
    """Horizontal rectangle [x0, x1] x [y0, y1] at height z [m] as a grid of triangles of about ``cell``."""
    nx = max(1, math.ceil((x1 - x0) / cell))
    ny = max(1, math.ceil((y1 - y0) / cell))
    xs, ys = np.linspace(x0, x1, nx + 1), np.linspace(y0, y1, ny + 1)
    verts = np.array([(x, y, z) for y in ys for x in xs])
    faces = []
    for j in range(ny):
        for i in range(nx):
            a, b = j * (nx + 1) + i, j * (nx + 1) + i + 1
            c, d = b + nx + 1, a + nx + 1
            faces += [(a, b, c), (a, c, d)]
    return verts, np.array(faces, dtype=np.int64)


def _wall_mesh(x: float, y0: float, y1: float, z0: float, z1: float, cell: float):
    """Vertical rectangle x = const, [y0, y1] x [z0, z1] [m] as a grid of triangles of about ``cell``."""
    verts, faces = _slab_mesh(z0, z1, y0, y1, 0.0, cell)
    return np.column_stack([np.full(len(verts), x), verts[:, 1], verts[:, 0]]), faces


def _slice_pedestal_drain(s: _Setup, slice_length_diameters):
    """Fill a block on a raised strip between two retaining walls, pull the walls away, let the
    excess drain off both edges of the strip; periodic along the strip (y)."""
    from ..dem.insertion import BoxRegion

    d = s.p.d_eq
    length = slice_length_diameters * d
    # bulk volume = width x fill height x length with fill height = aspect x width
    width = math.sqrt(s.bulk_volume / (SLICE_FILL_ASPECT * length))
    half = 0.5 * width
    fill_height = SLICE_FILL_ASPECT * width
    loose_height = fill_height * 0.58 / s.p.loose_fraction + 2 * d
    z0 = 4 * d  # the strip stands above the domain floor: what drains off falls out and is removed
    gap = 8 * d  # the walls move this far out, clear of the material falling past the edges
    wall_top = z0 + loose_height + 2 * d
    sim = _new_sim(
        (-half - gap - 2 * d, 0.0, 0.0),
        (half + gap + 2 * d, length, wall_top + 2 * d),
        s.seed,
        s.threads,
        periodic=(False, True, False),
    )
    sim.set_interaction(s.material, s.material, s.interaction)
    sim.set_interaction(s.material, s.wall_material, s.interaction)
    # the retaining walls are frictionless: their release must not drag the block's faces
    retainer = s.dem.Material("retainer", density=7850.0, poisson_ratio=0.3, shear_modulus=7e10)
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
    inserted = _insert(sim, s.p, region, s.count, s.material, s.rng)
    # walls after the first particles (the engine sizes the wall history then); the strip spans the
    # period exactly, so it needs no periodic image
    _strip_with_rims(sim, s.wall_material, half, length, z0, d)
    t_fall = math.sqrt(2.0 * loose_height / G)
    t_release = t_fall + 0.25
    release_speed = 1.0  # m/s, quick next to the drain (~sqrt(g h) ~ 0.3 m/s)
    ts = t_release + np.linspace(0.0, gap / release_speed, 11)
    for sign, name in ((-1.0, "wall_left"), (1.0, "wall_right")):
        wv, wf = _wall_mesh(sign * half, 0.0, length, z0 - d, wall_top, 4 * d)
        xs = sign * (ts - t_release) * release_speed
        motion = s.dem.PrescribedMotion(
            ts,
            np.column_stack([xs, np.zeros_like(xs), np.zeros_like(xs)]),
            np.tile([1.0, 0.0, 0.0, 0.0], (ts.size, 1)),
        )
        sim.add_mesh(wv, wf, retainer, name=name, motion=motion)
    _vtk_writer(sim, s.vtk_dir, 0.05)
    sim.run(t_release, progress=s.progress)
    pos, rad = sim.spheres.positions, sim.spheres.radii
    settled_fill = float(np.median(_column_tops(pos, rad, d)))
    sim.run(gap / release_speed, progress=s.progress)
    sim.run(s.rest_time, progress=s.progress)
    settled = _run_until_rest(sim, max(s.max_time - sim.time, 0.05), s.v_rest, s.progress)
    geometry = {
        "pedestal_width_m": width,
        "slice_length_m": length,
        "base_height_m": z0,
        "fill_height_m": settled_fill - z0,
        "particle_diameter_m": d,
        "release_speed_m_s": release_speed,
    }
    return sim, z0, inserted, geometry, math.nan, settled


def _strip_with_rims(sim, wall_material, half: float, length: float, z0: float, d: float) -> None:
    """The raised strip [-half, half] x [0, length] at z0 (spans the period exactly, so it needs no
    periodic image) and a rim of ``SLICE_RIM_DIAMETERS`` d along each edge."""
    verts, faces = _slab_mesh(-half, half, 0.0, length, z0, 4 * d)
    sim.add_mesh(verts, faces, wall_material, name="pedestal")
    # the rim pins the toe layer: on a bare edge the spheres roll off one by one and the ridge
    # erodes for seconds
    for sign in (-1.0, 1.0):
        rv, rf = _wall_mesh(sign * half, 0.0, length, z0 - d, z0 + SLICE_RIM_DIAMETERS * d, 4 * d)
        sim.add_mesh(rv, rf, wall_material, name=f"rim_{'left' if sign < 0 else 'right'}")


def _slice_pedestal_pour(s: _Setup, slice_length_diameters, pour_batches):
    """Pour in batches from a line source along the strip's axis, kept 2 d above the crest, onto a
    raised strip with rims; the excess spills over the rims and leaves the domain; periodic in y."""
    from ..dem.insertion import BoxRegion

    d = s.p.d_eq
    length = slice_length_diameters * d
    # strip half-width b: the poured bulk volume is SLICE_POUR_EXCESS x a 35 deg ridge on it
    # (b^2 tan 35 x length): a ridge of up to atan(3.5 tan 35) = 68 deg cross-section angle can
    # form, so what stays is set by the friction, not by the supply
    half = math.sqrt(s.bulk_volume / (SLICE_POUR_EXCESS * math.tan(math.radians(35.0)) * length))
    zone_half = max(2.0 * d, 0.2 * half)
    batch = max(10, math.ceil(s.count / max(int(pour_batches), 1)))
    zone_h = max(3 * d, batch * s.p.volume / (s.p.loose_fraction * 2 * (zone_half - s.p.bounding) * length))
    z0 = 4 * d
    ridge_max = half * math.tan(math.radians(60.0))
    sim = _new_sim(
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
        return _insert(sim, s.p, region, min(batch, s.count - inserted), s.material, s.rng)

    inserted += pour_batch()  # walls after the first particles (the engine sizes wall history then)
    _strip_with_rims(sim, s.wall_material, half, length, z0, d)
    _vtk_writer(sim, s.vtk_dir, 0.05)
    fall = math.sqrt(2.0 * (zone_h + 2 * d) / G)
    sim.run(fall, progress=s.progress)
    while inserted < s.count and sim.time < s.max_time:
        inserted += pour_batch()
        sim.run(fall, progress=s.progress)
    sim.run(s.rest_time, progress=s.progress)
    settled = _run_until_rest(sim, max(s.max_time - sim.time, 0.05), s.v_rest, s.progress)
    geometry = {
        "pedestal_width_m": 2 * half,
        "slice_length_m": length,
        "base_height_m": z0,
        "particle_diameter_m": d,
        "pour_zone_half_width_m": zone_half,
        "pour_batch": batch,
    }
    return sim, z0, inserted, geometry, math.nan, settled


def _column_tops(pos: np.ndarray, rad: np.ndarray, d: float) -> np.ndarray:
    """Highest sphere top [m] of every (x, y) column of width d."""
    ix = np.floor((pos[:, 0] - pos[:, 0].min()) / d).astype(np.int64)
    iy = np.floor((pos[:, 1] - pos[:, 1].min()) / d).astype(np.int64)
    cell = ix * (int(iy.max()) + 1) + iy
    tops = pos[:, 2] + rad
    order = np.lexsort((-tops, cell))
    first = np.ones(order.size, bool)
    first[1:] = cell[order][1:] != cell[order][:-1]
    return tops[order][first]


def _ridge_result(sim, z0, inserted, geometry, settled, p, start, seed, material, interaction, keep, method):
    """Measure the drained ridge (:func:`measure_ridge_angle`) and pack a :class:`ReposeTestResult`."""
    from .angle import measure_ridge_angle

    d = p.d_eq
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
    return _packed_result(sim, measured, inserted, start, settled, method, seed, material, interaction,
                          geometry, keep)


# ----------------------------------------------------------------------------- sweep simulator
def repose_simulation(params: dict) -> dict:
    """Sweep/calibration simulator: one repose-angle test from a complete job input.

    ``params``: ``material`` (a :class:`BulkMaterial` as a mapping), optional factor
    overrides by name (``restitution``, ``static_friction``, ``rolling_friction``,
    ``particle_density``, ``poisson_ratio``, ``shear_modulus``), ``seed``, and optional
    ``count``/``method``/``threads``/``replicates`` (realizations averaged, see
    :func:`run_repose_from_config`), and ``second_method`` (e.g. ``"pedestal_pour"``) to
    run a second test too, returned as ``pedestal_angle_deg``. Returns scalars: ``repose_angle_deg``,
    ``angle_spread_deg``, ``bulk_density_kg_m3``, ``particles``, ``removed``,
    ``runtime_s``, ``simulated_time_s``, ``settled`` and the ``sector_angles_deg`` array.
    """
    from ..config import validate_mapping
    from .designs import SCREENING_FACTORS

    cfg = validate_mapping(BulkMaterial, params["material"], "job input")
    cfg = cfg.with_factors({k: params[k] for k in SCREENING_FACTORS if k in params})
    res = run_repose_from_config(
        cfg,
        seed=int(params.get("seed", 0)),
        progress=False,
        count=params.get("count"),
        method=params.get("method"),
        threads=params.get("threads"),
        replicates=params.get("replicates"),
    )
    out = {
        "repose_angle_deg": res.angle_deg,
        "angle_sem_deg": res.angle_sem_deg,
        "angle_spread_deg": res.angle_spread_deg,
        "bulk_density_kg_m3": res.bulk_density_kg_m3,
        "particles": res.particles,
        "removed": res.removed,
        "runtime_s": res.runtime_s,
        "simulated_time_s": res.simulated_time_s,
        "settled": res.settled,
        "sector_angles_deg": np.asarray(res.sector_angles_deg),
    }
    second = params.get("second_method")
    if second:  # a second test narrows the parameter set the first one leaves open
        res2 = run_repose_from_config(
            cfg,
            seed=int(params.get("seed", 0)),
            progress=False,
            count=params.get("count"),
            method=second,
            threads=params.get("threads"),
            replicates=params.get("replicates"),
        )
        prefix = "pedestal" if second == "pedestal_pour" else second
        out[f"{prefix}_angle_deg"] = res2.angle_deg
        out["runtime_s"] += res2.runtime_s
    return out


def run_bulk_density_from_config(
    cfg: BulkMaterial, *, seed: int = 0, progress: bool = True, threads: int | None = None
) -> BulkDensityResult:
    """:func:`bulk_density_test` with everything taken from a bulk-material file."""
    objs = cfg.dem_objects()
    return bulk_density_test(
        objs["material"],
        objs["interaction"],
        particle=objs["template"],
        radius=cfg.particle.sphere_radius_m if objs["template"] is None else None,
        size_distribution=_dist_for(cfg, objs),
        wall_material=objs["wall_material"],
        wall_interaction=objs["wall_interaction"],
        container_diameters=cfg.bulk_density_test.container_diameters,
        fill_height_ratio=cfg.bulk_density_test.fill_height_ratio,
        seed=seed,
        progress=progress,
        threads=threads,
    )


def run_repose_from_config(
    cfg: BulkMaterial,
    *,
    seed: int = 0,
    progress: bool = True,
    count: int | None = None,
    method: str | None = None,
    threads: int | None = None,
    vtk_dir: str | Path | None = None,
    keep_positions: bool = False,
    replicates: int | None = None,
) -> ReposeTestResult:
    """:func:`repose_angle_test` with everything taken from a bulk-material file.

    ``replicates`` (default ``cfg.repose_test.replicates``) independent realizations are
    run with the seeds :func:`replicate_seeds` ``(seed, replicates)`` and averaged: the
    result's ``angle_deg`` is their mean, ``angle_sem_deg`` its standard error [deg]. The
    seed-to-seed scatter of one pile is the noise of a calibration; averaging n piles
    divides it by sqrt(n). One replicate is the plain test with ``seed``.
    """
    n = int(replicates or cfg.repose_test.replicates)
    if n < 1:
        raise InputError(field="replicates", value=replicates, allowed=">= 1 realization")
    runs = [
        _repose_from_config(
            cfg, s, progress, count, method, threads, vtk_dir if i == 0 else None, keep_positions and i == 0
        )
        for i, s in enumerate(replicate_seeds(seed, n))
    ]
    return _average_replicates(runs)


def replicate_seeds(seed: int, replicates: int) -> list[int]:
    """Seeds of the ``replicates`` realizations of base ``seed``: seed * n + i, i < n.

    One replicate keeps ``seed`` itself; different base seeds give disjoint seed sets for
    the same n, so "another seed" of an averaged result is another set of realizations.
    """
    n = int(replicates)
    return [int(seed) * n + i for i in range(n)] if n > 1 else [int(seed)]


def _average_replicates(runs: list[ReposeTestResult]) -> ReposeTestResult:
    first = runs[0]
    angles = np.array([r.angle_deg for r in runs], dtype=float)
    n = angles.size
    first.replicate_angles_deg = [float(a) for a in angles]
    first.seeds = [int(r.seed) for r in runs]
    if n == 1:
        return first
    first.angle_deg = float(angles.mean())
    first.angle_sem_deg = float(angles.std(ddof=1) / math.sqrt(n))
    first.angle_spread_deg = float(np.mean([r.angle_spread_deg for r in runs]))
    first.pile_height_m = float(np.mean([r.pile_height_m for r in runs]))
    bulk = [r.bulk_density_kg_m3 for r in runs if math.isfinite(r.bulk_density_kg_m3)]
    first.bulk_density_kg_m3 = float(np.mean(bulk)) if bulk else math.nan
    for name in ("particles", "inserted", "removed", "steps"):
        setattr(first, name, int(sum(getattr(r, name) for r in runs)))
    first.runtime_s = float(sum(r.runtime_s for r in runs))
    first.simulated_time_s = float(sum(r.simulated_time_s for r in runs))
    first.settled = all(r.settled for r in runs)
    return first


def _repose_from_config(cfg, seed, progress, count, method, threads, vtk_dir, keep_positions):
    objs = cfg.dem_objects()
    spec = cfg.repose_test
    return repose_angle_test(
        objs["material"],
        objs["interaction"],
        particle=objs["template"],
        radius=cfg.particle.sphere_radius_m if objs["template"] is None else None,
        count=int(count or spec.count),
        method=method or spec.method,
        size_distribution=_dist_for(cfg, objs),
        wall_material=objs["wall_material"],
        wall_interaction=objs["wall_interaction"],
        lift_speed=spec.lift_speed_m_s,
        aspect=spec.aspect,
        rest_time=spec.rest_time_s,
        max_time=spec.max_time_s,
        n_sectors=spec.n_sectors,
        seed=seed,
        threads=threads,
        progress=progress,
        vtk_dir=vtk_dir,
        keep_positions=keep_positions,
        slice_length_diameters=spec.slice_length_diameters,
    )
