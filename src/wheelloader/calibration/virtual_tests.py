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

#: repose-test variants: lifted cylinder (default), pour onto a pedestal disc, free heap poured on the plate
REPOSE_METHODS = ("lifted_cylinder", "pedestal_pour", "funnel_pour")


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
    while sim.time < t_end - 1e-12:
        sim.run(min(chunk, t_end - sim.time), progress=progress)
        if _mean_speed(sim) < v_rest:
            return True
    return False


def _new_sim(domain_lo, domain_hi, seed: int, threads: int | None):
    from .. import dem

    kwargs = {} if threads is None else {"threads": int(threads)}
    return dem.Simulation(
        domain=dem.Box(lo=tuple(domain_lo), hi=tuple(domain_hi)),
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
) -> ReposeTestResult:
    """Angle of repose [deg] of ``material`` (``dem.Material``) with ``interaction`` (``dem.Interaction``).

    ``particle`` a ``dem.ClumpTemplate`` (or None with ``radius`` [m] for spheres);
    ``count`` particles; ``method`` ``"lifted_cylinder"``, ``"pedestal_pour"`` or ``"funnel_pour"``;
    ``lift_speed`` [m/s]; ``aspect`` settled fill height / cylinder diameter;
    ``rest_time`` [s] the pile is left to spread after the lift (or the last pour), then
    the run continues until it is at rest (mean speed < 0.01 sqrt(g d)) or stops at
    ``max_time`` [s] of simulated time (``settled`` says which); ``n_sectors`` of the angle fit;
    ``pour_batches`` the pour variants insert the particles in that many batches, each when
    the previous one has fallen through the pour zone.
    Method in the module docstring; returns a :class:`ReposeTestResult`.
    """
    from .. import dem

    if method not in REPOSE_METHODS:
        raise InputError(field="method", value=method, allowed=f"one of {', '.join(REPOSE_METHODS)}")
    if int(count) < 50:
        raise InputError(field="count", value=count, allowed=">= 50 particles (a pile needs a flank)")
    if not lift_speed > 0:
        raise InputError(field="lift_speed", value=lift_speed, allowed="must be > 0 m/s")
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
    if method == "lifted_cylinder":
        out = _lifted_cylinder(
            dem,
            material,
            interaction,
            wall_material,
            wall_interaction,
            p,
            int(count),
            bulk_volume,
            aspect,
            lift_speed,
            rest_time,
            max_time,
            v_rest,
            seed,
            threads,
            rng,
            progress,
            vtk_dir,
        )
    else:
        out = _pour(
            dem,
            material,
            interaction,
            wall_material,
            wall_interaction,
            p,
            int(count),
            bulk_volume,
            rest_time,
            max_time,
            v_rest,
            seed,
            threads,
            rng,
            progress,
            vtk_dir,
            pedestal=method == "pedestal_pour",
            pour_batches=pour_batches,
        )
    sim, floor_z, inserted, geometry, bulk, settled = out
    pos, rad = sim.spheres.positions, sim.spheres.radii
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
    return ReposeTestResult(
        angle_deg=m.angle_deg,
        angle_spread_deg=m.spread_deg,
        sector_angles_deg=[float(a) for a in m.sector_angles_deg],
        pile_height_m=m.height_m,
        bulk_density_kg_m3=bulk,
        particles=int(len(sim.particles)),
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
        positions=pos.copy() if keep_positions else None,
        radii=rad.copy() if keep_positions else None,
    )


def _lifted_cylinder(
    dem,
    material,
    interaction,
    wall_material,
    wall_interaction,
    p,
    count,
    bulk_volume,
    aspect,
    lift_speed,
    rest_time,
    max_time,
    v_rest,
    seed,
    threads,
    rng,
    progress,
    vtk_dir,
):
    from ..dem.insertion import CylinderRegion

    d = p.d_eq
    radius = (bulk_volume / (2.0 * math.pi * aspect)) ** (1.0 / 3.0)  # V = pi R^2 (2 aspect R)
    settled_height = 2.0 * aspect * radius
    loose_height = settled_height * 0.58 / p.loose_fraction + 2 * d
    tube_height = loose_height + 2 * d
    spread = radius + 2.5 * settled_height + 4 * d  # a 20 deg pile of that volume fits inside
    top = tube_height + settled_height + 6 * d
    sim = _new_sim(
        (-spread, -spread, -d), (spread, spread, top + 2 * d + settled_height + 4 * d), seed, threads
    )
    sim.set_interaction(material, material, interaction)
    sim.set_interaction(material, wall_material, wall_interaction)
    inner = radius - 0.5 * d  # keep the packing clear of the polygonal tube
    inserted = _insert(sim, p, CylinderRegion((0.0, 0.0, 0.0), inner, loose_height), count, material, rng)
    sim.add_plane(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), material=wall_material, name="plate")
    verts, faces = tube_mesh(radius, tube_height)
    # the lift starts when the fill has settled: fall time of the loose column plus a settling allowance
    t_fall = math.sqrt(2.0 * loose_height / G)
    t_lift = t_fall + 0.25
    lift = settled_height + 3 * d
    ts = t_lift + np.linspace(0.0, lift / lift_speed, 11)
    zs = (ts - t_lift) * lift_speed
    motion = dem.PrescribedMotion(
        ts,
        np.column_stack([np.zeros_like(zs), np.zeros_like(zs), zs]),
        np.tile([1.0, 0.0, 0.0, 0.0], (ts.size, 1)),
    )
    sim.add_mesh(verts, faces, wall_material, name="cylinder", motion=motion)
    _vtk_writer(sim, vtk_dir, 0.05)
    sim.run(t_lift, progress=progress)
    # bulk density of the settled fill inside the cylinder (2 d clear of wall, floor and surface)
    pos, rad = sim.spheres.positions, sim.spheres.radii
    top_fill = _surface_height(pos, rad, 0.5 * radius, d)
    r_s = radius - 2 * d
    bulk = math.nan
    if r_s > d and top_fill - 4 * d > d:
        half = r_s / math.sqrt(2.0)  # square sampling box inscribed in the sampling circle
        lo = np.array([-half, -half, 2 * d])
        hi = np.array([half, half, top_fill - 2 * d])
        bulk = _solid_fraction(pos, rad, lo, hi, n=32) * material.density
    sim.run(lift / lift_speed, progress=progress)
    sim.run(rest_time, progress=progress)  # the pile spreads for at least rest_time, then must come to rest
    settled = _run_until_rest(sim, max(max_time - sim.time, 0.05), v_rest, progress)
    geometry = {
        "cylinder_radius_m": radius,
        "cylinder_height_m": tube_height,
        "lift_speed_m_s": lift_speed,
        "settled_fill_height_m": top_fill,
        "pile_top_limit_m": lift,
        "particle_diameter_m": d,
    }
    return sim, 0.0, inserted, geometry, bulk, settled


def _pour(
    dem,
    material,
    interaction,
    wall_material,
    wall_interaction,
    p,
    count,
    bulk_volume,
    rest_time,
    max_time,
    v_rest,
    seed,
    threads,
    rng,
    progress,
    vtk_dir,
    pedestal: bool,
    pour_batches: int = 20,
):
    """Pour in batches from a narrow zone kept 2 d above the heap top (a funnel outlet that rises
    with the heap), onto a pedestal disc (``pedestal``) or onto the plate (free heap)."""
    from ..dem.insertion import CylinderRegion

    d = p.d_eq
    if pedestal:
        # pedestal sized so that about 70 % of the material forms a 35 deg cone on it
        radius = (3.0 * 0.7 * bulk_volume / (math.pi * math.tan(math.radians(35.0)))) ** (1.0 / 3.0)
        z0 = 6 * d  # the pedestal stands above the domain floor: what falls off leaves and is removed
        span = radius + 6 * d
    else:
        # a free heap: room for a 15 deg cone of all the material
        radius = (3.0 * bulk_volume / (math.pi * math.tan(math.radians(15.0)))) ** (1.0 / 3.0)
        z0 = 0.0
        span = radius + 4 * d
    zone_r = max(0.12 * radius, 2.5 * d)
    # a stream of small batches: one large batch falls as a column and collapses, spreading the heap
    # flat (measured: 3 deg for the ore with four batches); the next batch follows when the previous
    # one has fallen through the zone
    batch = max(10, math.ceil(count / max(int(pour_batches), 1)))
    zone_h = max(6 * d, batch * p.volume / (p.loose_fraction * math.pi * (zone_r - p.bounding) ** 2))

    # highest possible heap: all the material in a 55 deg cone
    cone = (3.0 * bulk_volume * math.tan(math.radians(55.0)) ** 2 / math.pi) ** (1.0 / 3.0) + 4 * d
    sim = _new_sim(
        (-span, -span, z0 - (6 * d if pedestal else d)),
        (span, span, z0 + cone + zone_h + 8 * d),
        seed,
        threads,
    )
    sim.set_interaction(material, material, interaction)
    sim.set_interaction(material, wall_material, wall_interaction)

    def pour_batch() -> int:
        top = float((sim.spheres.positions[:, 2] + sim.spheres.radii).max()) if len(sim.spheres) else z0
        region = CylinderRegion((0.0, 0.0, max(top, z0) + 2 * d), zone_r, zone_h)
        return _insert(sim, p, region, min(batch, count - inserted), material, rng)

    inserted = 0
    inserted += pour_batch()  # walls after the first particles (the engine sizes wall history then)
    if pedestal:
        verts, faces = disc_mesh(radius, z0)
        sim.add_mesh(verts, faces, wall_material, name="pedestal")
    else:
        sim.add_plane(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), material=wall_material, name="plate")
    _vtk_writer(sim, vtk_dir, 0.05)
    fall = math.sqrt(2.0 * (zone_h + 2 * d) / G)
    sim.run(fall, progress=progress)
    while inserted < count and sim.time < max_time:
        added = pour_batch()
        inserted += added
        sim.run(fall, progress=progress)
    sim.run(rest_time, progress=progress)  # the pile spreads for at least rest_time, then must come to rest
    settled = _run_until_rest(sim, max(max_time - sim.time, 0.05), v_rest, progress)
    key = "pedestal" if pedestal else "heap_room"
    geometry = {
        f"{key}_radius_m": radius,
        "base_height_m": z0,
        "particle_diameter_m": d,
        "pour_zone_radius_m": zone_r,
    }
    return sim, z0, inserted, geometry, math.nan, settled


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
    )
