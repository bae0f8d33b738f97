"""What the virtual laboratory tests share: particle sizes, insertion, run-until-rest, meshes.

Every size of a test is set from the particle size, so a test scales with the material:
``d`` is the volume-equivalent diameter of one (scaled) particle [m]. A test is at rest when
the mean particle speed drops below ``0.01 sqrt(g d)`` [m/s].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..constants import GRAVITY, STEEL_DENSITY, STEEL_POISSON_RATIO, STEEL_SHEAR_MODULUS
from ..errors import InputError

if TYPE_CHECKING:
    from .material import BulkMaterial, ReposeTestSpec

__all__ = [
    "ParticleSizes",
    "LabObjects",
    "ReposeRun",
    "LAB_KEYWORDS",
    "split_keywords",
    "steel",
    "rest_speed",
    "insert_particles",
    "mean_speed",
    "run_until_rest",
    "new_simulation",
    "solid_fraction",
    "attach_vtk",
    "surface_height",
    "column_tops",
    "tube_mesh",
    "disc_mesh",
    "slab_mesh",
    "wall_mesh",
]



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

def slab_mesh(x0: float, x1: float, y0: float, y1: float, z: float, cell: float):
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


def wall_mesh(x: float, y0: float, y1: float, z0: float, z1: float, cell: float):
    """Vertical rectangle x = const, [y0, y1] x [z0, z1] [m] as a grid of triangles of about ``cell``."""
    verts, faces = slab_mesh(z0, z1, y0, y1, 0.0, cell)
    return np.column_stack([np.full(len(verts), x), verts[:, 1], verts[:, 0]]), faces


class ParticleSizes:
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


def insert_particles(sim, particle: ParticleSizes, region, count: int, material, rng) -> int:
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


def steel(name: str = "steel") -> Any:
    """The default wall material: a ``dem.Material`` of structural steel (:mod:`wheelloader.constants`)."""
    from .. import dem

    return dem.Material(
        name, density=STEEL_DENSITY, poisson_ratio=STEEL_POISSON_RATIO, shear_modulus=STEEL_SHEAR_MODULUS
    )


def rest_speed(d: float) -> float:
    """Mean particle speed below which a test is at rest [m/s]: 0.01 sqrt(g d), ``d`` [m]."""
    return 0.01 * math.sqrt(GRAVITY * d)


def _size_distribution(cfg: BulkMaterial, objs: dict) -> Any:
    """Size distribution for plain spheres samples radii (scale x radius); for clumps the scale."""
    dist = objs["size_distribution"]
    if dist is None or objs["template"] is not None:
        return dist
    from ..dem.distributions import Uniform

    r = cfg.particle.sphere_radius_m
    return Uniform(cfg.particle.scale_low * r, cfg.particle.scale_high * r)


@dataclass(frozen=True)
class LabObjects:
    """The DEM objects a virtual test runs on: the particle ``dem.Material`` and ``dem.Interaction``,
    the wall material and particle-wall interaction, and the particle sizes."""

    material: Any
    interaction: Any
    wall_material: Any
    wall_interaction: Any
    particle: ParticleSizes

    @classmethod
    def build(
        cls,
        material: Any,
        interaction: Any,
        *,
        particle: Any = None,
        radius: float | None = None,
        size_distribution: Any = None,
        wall_material: Any = None,
        wall_interaction: Any = None,
    ) -> LabObjects:
        """From DEM objects: ``particle`` a ``dem.ClumpTemplate`` or None with ``radius`` [m] for
        spheres; walls default to steel with the particle-particle ``interaction``."""
        return cls(
            material,
            interaction,
            wall_material or steel(),
            wall_interaction or interaction,
            ParticleSizes(particle, radius, size_distribution),
        )

    @classmethod
    def from_config(cls, cfg: BulkMaterial) -> LabObjects:
        """From a bulk-material file (its particle, material, interaction and wall blocks)."""
        objs = cfg.dem_objects()
        return cls.build(
            objs["material"],
            objs["interaction"],
            particle=objs["template"],
            radius=cfg.particle.sphere_radius_m if objs["template"] is None else None,
            size_distribution=_size_distribution(cfg, objs),
            wall_material=objs["wall_material"],
            wall_interaction=objs["wall_interaction"],
        )


#: keyword names of a test's DEM objects, as :meth:`LabObjects.build` takes them
LAB_KEYWORDS = ("particle", "radius", "size_distribution", "wall_material", "wall_interaction")


def split_keywords(
    keywords: dict[str, Any], spec_names: dict[str, str], run_names: tuple[str, ...], entry: str
) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """Split the keywords of a keyword-form test entry into (DEM-object keywords, spec fields
    renamed by ``spec_names``, run options in ``run_names``); TypeError for any other name."""
    unknown = sorted(set(keywords) - set(LAB_KEYWORDS) - set(spec_names) - set(run_names))
    if unknown:
        raise TypeError(f"{entry}() got unexpected keyword argument(s): {', '.join(unknown)}")
    lab = {k: v for k, v in keywords.items() if k in LAB_KEYWORDS}
    spec = {spec_names[k]: v for k, v in keywords.items() if k in spec_names}
    run = {k: v for k, v in keywords.items() if k in run_names}
    return lab, spec, run


@dataclass(frozen=True)
class ReposeRun:
    """What every repose-test geometry needs: the DEM module, the lab objects, the test's
    validated ``spec`` (a :class:`~.material.ReposeTestSpec`: count, times [s], sizes), the bulk
    volume [m^3] of the particles, the rest speed [m/s], the seed, threads, random generator,
    progress, VTK folder, the number of pour batches, whether the result keeps the positions,
    and the wall-clock start [s] (``time.perf_counter``)."""

    dem: Any
    lab: LabObjects
    spec: ReposeTestSpec
    bulk_volume: float
    v_rest: float
    seed: int
    threads: int | None
    rng: np.random.Generator
    progress: bool
    vtk_dir: str | Path | None
    pour_batches: int
    keep_positions: bool
    started_at: float

    # short names the geometries read
    material = property(lambda self: self.lab.material)
    interaction = property(lambda self: self.lab.interaction)
    wall_material = property(lambda self: self.lab.wall_material)
    wall_interaction = property(lambda self: self.lab.wall_interaction)
    p = property(lambda self: self.lab.particle)
    count = property(lambda self: int(self.spec.count))
    rest_time = property(lambda self: self.spec.rest_time_s)
    max_time = property(lambda self: self.spec.max_time_s)


def mean_speed(sim) -> float:
    v = sim.particles.velocities
    return float(np.mean(np.linalg.norm(v, axis=1))) if len(v) else 0.0


def run_until_rest(sim, max_time: float, v_rest: float, progress: bool, chunk: float = 0.05) -> bool:
    """Run in chunks until the mean particle speed < ``v_rest`` [m/s] or ``max_time`` [s] passes."""
    t_end = sim.time + max_time
    # sim.run rounds to whole steps: a remainder under half a step would run no step, forever
    while sim.time < t_end - 0.5 * sim.dt:
        sim.run(max(min(chunk, t_end - sim.time), sim.dt), progress=progress)
        if mean_speed(sim) < v_rest:
            return True
    return False


def new_simulation(domain_lo, domain_hi, seed: int, threads: int | None, periodic=(False, False, False)):
    from .. import dem

    kwargs = {} if threads is None else {"threads": int(threads)}
    return dem.Simulation(
        domain=dem.Box(lo=tuple(domain_lo), hi=tuple(domain_hi), periodic=tuple(periodic)),
        gravity=(0.0, 0.0, -GRAVITY),
        dt=None,
        seed=int(seed),
        **kwargs,
    )


def solid_fraction(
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


def attach_vtk(sim, vtk_dir: str | Path | None, every_time: float):
    if vtk_dir is None:
        return
    from ..dem.vtk import VTKWriter

    sim.add_writer(VTKWriter(str(vtk_dir), every_time=every_time))

def surface_height(pos: np.ndarray, rad: np.ndarray, half: float, d: float) -> float:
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


def column_tops(pos: np.ndarray, rad: np.ndarray, d: float) -> np.ndarray:
    """Highest sphere top [m] of every (x, y) column of width d."""
    ix = np.floor((pos[:, 0] - pos[:, 0].min()) / d).astype(np.int64)
    iy = np.floor((pos[:, 1] - pos[:, 1].min()) / d).astype(np.int64)
    cell = ix * (int(iy.max()) + 1) + iy
    tops = pos[:, 2] + rad
    order = np.lexsort((-tops, cell))
    first = np.ones(order.size, bool)
    first[1:] = cell[order][1:] != cell[order][:-1]
    return tops[order][first]

