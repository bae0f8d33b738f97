"""DEM demos and the small library runs behind ``wheelloader dem settle``.

Each demo is a function returning a frozen result dataclass (:class:`~wheelloader.results.Result`,
``to_dict()`` for JSON) and a ``*_stage`` wrapper with the demo-stage contract
``(out_dir, quick) -> dict`` that ``wheelloader demo`` chains:

* :func:`pour_clumps` / :func:`demo_stage`: triple-sphere ore clumps poured into a box;
* :func:`settle_spheres`: spheres filled into a box and settled (the CLI's ``dem settle``);
* :func:`mesh_drop` / :func:`mesh_demo_stage`: a sphere dropped on a triangle mesh and on a plane;
* :func:`insertion_fill` / :func:`insertion_demo_stage`: a cylinder filled with log-normal spheres.

Units: SI throughout. Walls are the default steel of :mod:`wheelloader.constants` (EDEM's
generic steel, G = 70 GPa).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..constants import GRAVITY, STEEL_DENSITY, STEEL_POISSON_RATIO, STEEL_SHEAR_MODULUS
from ..errors import InputError
from ..results import Result
from .clump import ClumpTemplate
from .contact import Interaction, Material, damping_ratio, hertz_restitution
from .distributions import LogNormal, Uniform
from .insertion import BoxRegion, CylinderRegion, count_for_volume, random_loose_packing, random_quaternions
from .simulation import Box, Simulation
from .walls import Plane

__all__ = [
    "PourResult",
    "SettledBed",
    "MeshDropResult",
    "InsertionResult",
    "steel",
    "add_box_walls",
    "bed_height",
    "pour_clumps",
    "settle_spheres",
    "mesh_drop",
    "insertion_fill",
    "demo_stage",
    "mesh_demo_stage",
    "insertion_demo_stage",
]


def steel() -> Material:
    """The default wall steel (:mod:`wheelloader.constants`: 7850 kg/m^3, nu 0.3, G 70 GPa)."""
    return Material(
        "steel", density=STEEL_DENSITY, poisson_ratio=STEEL_POISSON_RATIO, shear_modulus=STEEL_SHEAR_MODULUS
    )


def add_box_walls(sim: Simulation, width: float, material: Material) -> list[Plane]:
    """A floor at z = 0 and four side planes around ``[0, width]^2`` [m]; named ``floor``,
    ``side1`` .. ``side4``. Returns the planes."""
    walls = [
        ((0, 0, 0), (0, 0, 1)),
        ((0, 0, 0), (1, 0, 0)),
        ((width, 0, 0), (-1, 0, 0)),
        ((0, 0, 0), (0, 1, 0)),
        ((0, width, 0), (0, -1, 0)),
    ]
    names = ["floor"] + [f"side{k}" for k in range(1, len(walls))]
    return [sim.add_plane(p, n, material, name=name) for (p, n), name in zip(walls, names, strict=True)]


def bed_height(sim: Simulation) -> float:
    """Height of a settled bed [m]: the 95th percentile of the sphere tops (robust to a few
    particles resting on top)."""
    tops = sim.spheres.positions[:, 2] + sim.spheres.radii
    return float(np.percentile(tops, 95))


# ============================================================================ clump pour
@dataclass(frozen=True)
class PourResult(Result):
    """A settled clump pour: ``bed_height`` [m], ``solid_fraction`` (clump solid volume / box
    area x bed height), ``coordination`` (contacts per particle), ``simulated_time`` and
    ``wall_time`` [s]."""

    particles: int
    bed_height: float
    solid_fraction: float
    coordination: float
    simulated_time: float
    settled: bool
    removed: int
    wall_time: float
    output_dir: str


def pour_clumps(out_dir: Path, quick: bool = False) -> PourResult:
    """Pour triple-sphere ore clumps into a 0.12 m square box and let them settle.

    Writes VTK frames (particles, ``.pvd`` collection) under ``out_dir/dem/``. ``quick``
    pours 150 clumps instead of 500.
    """
    from .vtk import VTKWriter

    t0 = time.perf_counter()
    out = Path(out_dir) / "dem"
    out.mkdir(parents=True, exist_ok=True)
    ore = Material("ore", density=2700.0, poisson_ratio=0.25, shear_modulus=1e7)
    wall = steel()
    width = 0.12
    sim = Simulation(Box((0, 0, -0.01), (width, width, 0.4)), gravity=(0, 0, -GRAVITY), seed=0)
    rolling = "edem_standard"
    sim.set_interaction(ore, ore, Interaction(0.5, 0.5, rolling_friction=0.1, rolling_model=rolling))
    sim.set_interaction(ore, wall, Interaction(0.5, 0.4, rolling_friction=0.05, rolling_model=rolling))
    add_box_walls(sim, width, wall)
    sim.fill(
        BoxRegion((0.0, 0.0, 0.02), (width, width, 0.38)),
        count=150 if quick else 500,
        template=ClumpTemplate.triple_sphere(radius=0.005, spacing=0.7, name="ore"),
        material=ore,
        size_distribution=Uniform(0.9, 1.1),
        seed=1,
    )
    sim.dt = 0.1 * sim.rayleigh_time()
    sim.add_writer(VTKWriter(out, every_time=0.05))
    result = sim.settle(0.6 if quick else 1.0, ke_threshold_per_particle=1e-7, check_interval=0.05)
    sim.write_vtk(out, prefix="final")
    height = bed_height(sim)
    solid = float(np.sum(sim.particles.masses)) / ore.density
    return PourResult(
        particles=len(sim.particles),
        bed_height=height,
        solid_fraction=solid / (width * width * height),
        coordination=sim.contact_statistics().coordination,
        simulated_time=sim.time,
        settled=result.settled,
        removed=sim.removed_count,
        wall_time=time.perf_counter() - t0,
        output_dir=str(out),
    )


def demo_stage(out_dir: Path, quick: bool = False) -> dict[str, Any]:
    """Demo stage ``dem``: :func:`pour_clumps` as a plain dict (SI units)."""
    return pour_clumps(out_dir, quick).to_dict()


# ============================================================================ sphere settle (CLI)
@dataclass(frozen=True)
class SettledBed(Result):
    """A sphere bed settled in a box (the output of ``wheelloader dem settle``), SI units.

    ``simulation`` (left out of ``to_dict``) is the settled :class:`Simulation`.
    """

    particles: int
    placed_fraction: float
    dt_s: float
    simulated_time_s: float
    settled: bool
    kinetic_energy_per_particle_J: float
    bed_height_m: float
    bulk_solid_fraction: float
    coordination: float
    floor_force_N: float
    weight_N: float
    removed: int
    wall_time_s: float
    simulation: Simulation | None = field(default=None, repr=False, compare=False)

    _dict_exclude = ("simulation",)


def settle_spheres(
    material: Material,
    interaction: Interaction,
    *,
    count: int = 500,
    radius: float = 0.005,
    width: float = 0.1,
    height: float = 0.3,
    max_time: float = 0.5,
    dt: float | None = None,
    seed: int = 0,
    threads: int | None = None,
    ke_threshold_per_particle: float = 1e-8,
    progress: bool = False,
) -> SettledBed:
    """Fill ``count`` spheres of ``radius`` [m] into a ``width`` x ``width`` x ``height`` [m]
    box (floor and four side planes of the same ``material``) and settle them for at most
    ``max_time`` [s] (step ``dt`` [s], default 0.2 x the Rayleigh time)."""
    for name, value in (
        ("count", count),
        ("radius", radius),
        ("width", width),
        ("height", height),
        ("max_time", max_time),
    ):
        if not (value > 0 and math.isfinite(value)):
            raise InputError(field=name, value=value, allowed="must be > 0")
    from ..resources import check_particle_memory

    if not 2 * radius < min(width, height):
        raise InputError(field="radius", value=radius,
                         allowed=f"a sphere smaller than its box: diameter below the width ({width:g} m) "
                         f"and the fill height ({height:g} m)")
    check_particle_memory(int(count))
    t0 = time.perf_counter()
    sim = Simulation(
        Box((0, 0, -radius), (width, width, height + 4 * radius)), dt=dt, seed=seed, threads=threads
    )
    sim.set_interaction(material, material, interaction)
    add_box_walls(sim, width, material)
    sim.fill(BoxRegion((0, 0, 0), (width, width, height)), count=count, radius=radius, material=material)
    if dt is not None:
        sim.dt = dt
    result = sim.settle(max_time, ke_threshold_per_particle=ke_threshold_per_particle, progress=progress)
    bed = bed_height(sim)
    mass = float(sim.particles.masses.sum())
    return SettledBed(
        particles=len(sim.particles),
        placed_fraction=len(sim.particles) / count,
        dt_s=sim.dt,
        simulated_time_s=sim.time,
        settled=result.settled,
        kinetic_energy_per_particle_J=result.kinetic_energy_per_particle,
        bed_height_m=bed,
        bulk_solid_fraction=mass / material.density / (width * width * bed),
        coordination=sim.contact_statistics().coordination,
        floor_force_N=float(-sim.planes[0].force[2]),
        weight_N=mass * GRAVITY,
        removed=sim.removed_count,
        wall_time_s=time.perf_counter() - t0,
        simulation=sim,
    )


# ============================================================================ mesh drop
@dataclass(frozen=True)
class MeshDropResult(Result):
    """A glass sphere dropped on a flat 32-triangle mesh (onto a shared vertex) and on an
    infinite plane: rebound apex heights [m], restitution measured vs expected, the floor
    sensor's peak force [N] and the momentum balance over the run [N s].

    ``floor_impulse_minus_weight_impulse_Ns`` should equal ``sphere_momentum_at_end_Ns``
    (Newton's second law over the run).
    """

    stage: str
    drop_height_m: float
    time_step_s: float
    rebound_apex_plane_m: float
    rebound_apex_mesh_m: float
    rebound_relative_difference: float
    restitution_input: float
    restitution_expected_hertz_ode: float
    restitution_measured_mesh: float
    peak_floor_force_mesh_N: float
    floor_impulse_minus_weight_impulse_Ns: float
    sphere_momentum_at_end_Ns: float
    files: list[str]
    traces: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, repr=False, compare=False)

    _dict_exclude = ("traces",)


def _drop(kind: str, vertices: np.ndarray, faces: np.ndarray, dt: float, steps: int) -> dict[str, Any]:
    """One drop (radius 10 mm, from 60 mm, e = 0.5) on a ``"plane"`` or on the ``"mesh"``."""
    radius, h0, e = 0.01, 0.06, 0.5
    every = max(1, steps // 400)
    glass = Material("glass", density=2500.0, poisson_ratio=0.25, youngs_modulus=1e7)
    wall_material = steel()
    sim = Simulation(domain=Box(lo=(-0.5, -0.5, -0.5), hi=(0.5, 0.5, 0.5)), gravity=(0, 0, -GRAVITY), dt=dt)
    inter = Interaction(restitution=e, static_friction=0.5)
    sim.set_interaction(glass, wall_material, inter)
    sim.set_interaction(glass, glass, inter)
    sim.add_spheres([[0.1, 0.1, h0]], [radius], glass)  # (0.1, 0.1): a node shared by 6 triangles
    if kind == "plane":
        wall = sim.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=wall_material, name="floor")
    else:
        wall = sim.add_mesh(vertices, faces, wall_material, name="floor")
    t, z, vz = [], [], []
    for _ in range(steps // every):
        sim.step(every)
        t.append(sim.time)
        z.append(float(sim.particles.positions[0, 2]))
        vz.append(float(sim.particles.velocities[0, 2]))
    z_arr, vz_arr = np.array(z), np.array(vz)
    # first rebound: from the first upward sample to the next downward one
    i_up = int(np.argmax(vz_arr > 0))
    i_down = i_up + int(np.argmax(vz_arr[i_up:] < 0))
    apex = float(z_arr[i_up : i_down + 1].max())
    mass = float(sim.particles.masses[0])
    # momentum balance over the whole run: floor impulse - weight impulse = m v_end
    impulse = float(-wall.history.force[:, 2].sum() * sim.sensor_every * sim.dt)
    return {
        "t": np.array(t),
        "z": z_arr,
        "apex": apex,
        "restitution": math.sqrt(max(apex - radius, 0.0) / (h0 - radius)),
        "peak_force": float(np.max(np.abs(wall.history.force[:, 2]))),
        "impulse_minus_weight": impulse - mass * GRAVITY * sim.time,
        "momentum_end": mass * vz_arr[-1],
    }


def _plot_drop(runs: dict[str, dict[str, Any]], png: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(runs["plane"]["t"], runs["plane"]["z"] * 1e3, label="infinite plane", lw=3, alpha=0.5)
    ax.plot(runs["mesh"]["t"], runs["mesh"]["z"] * 1e3, "--", label="32-triangle mesh (on a vertex)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("sphere centre height [mm]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def mesh_drop(out_dir: Path, quick: bool = False) -> MeshDropResult:
    """Mesh-wall demo: a glass sphere (radius 10 mm, e = 0.5) dropped 50 mm onto a shared vertex
    of a 32-triangle flat mesh and, for reference, onto an infinite plane.

    Writes into ``out_dir``: ``mesh_demo_floor.stl`` (the mesh), ``mesh_demo_drop.png`` (height
    vs time for both walls). The expected restitution is that of the EDEM-damped Hertz impact.
    ``quick`` uses a 5x larger step.
    """
    from .mesh import flat_grid_mesh
    from .stl import write_stl

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    radius, h0, e = 0.01, 0.06, 0.5
    dt = 1e-4 if quick else 2e-5
    steps = int(round(0.28 / dt))
    vertices, faces = flat_grid_mesh((0.0, 0.0), (0.2, 0.2), 0.0, 4, 4)
    stl_path = write_stl(out / "mesh_demo_floor.stl", vertices, faces)
    runs = {kind: _drop(kind, vertices, faces, dt, steps) for kind in ("plane", "mesh")}
    png = out / "mesh_demo_drop.png"
    _plot_drop(runs, png)
    apex_p, apex_m = runs["plane"]["apex"], runs["mesh"]["apex"]
    return MeshDropResult(
        stage="dem-mesh",
        drop_height_m=h0 - radius,
        time_step_s=dt,
        rebound_apex_plane_m=apex_p,
        rebound_apex_mesh_m=apex_m,
        rebound_relative_difference=abs(apex_m - apex_p) / apex_p,
        restitution_input=e,
        restitution_expected_hertz_ode=hertz_restitution(damping_ratio(e)),
        restitution_measured_mesh=runs["mesh"]["restitution"],
        peak_floor_force_mesh_N=runs["mesh"]["peak_force"],
        floor_impulse_minus_weight_impulse_Ns=runs["mesh"]["impulse_minus_weight"],
        sphere_momentum_at_end_Ns=runs["mesh"]["momentum_end"],
        files=[str(stl_path), str(png)],
        traces={kind: (run["t"], run["z"]) for kind, run in runs.items()},
    )


def mesh_demo_stage(out_dir: Path, quick: bool = False) -> dict[str, Any]:
    """Demo stage ``dem_mesh``: :func:`mesh_drop` as a plain dict (SI units)."""
    return mesh_drop(out_dir, quick).to_dict()


# ============================================================================ insertion fill
@dataclass(frozen=True)
class InsertionResult(Result):
    """A cylinder filled by random sequential addition: requested and placed counts, the solid
    fraction reached, the sampled and analytic mean radius [m] and the packing time [s]."""

    region: str
    region_volume_m3: float
    requested_count: int
    placed_count: int
    target_solid_fraction: float
    solid_fraction: float
    mean_radius_sampled_m: float
    mean_radius_analytic_m: float
    packing_time_s: float
    files: list[str]


def insertion_fill(out_dir: Path, quick: bool = False) -> InsertionResult:
    """Insertion demo: fill an upright cylinder (radius 0.15 m, height 0.3 m) with log-normal
    spheres (median radius 4 mm, sigma 0.25, cut to 2.5-7 mm) to 30 % solids by volume, packed
    by random sequential addition, with random orientations; writes ``insertion_packing.vtu``
    (radius, orientation quaternion) and ``insertion.pvd`` into ``out_dir``. ``quick`` fills
    a quarter of the height.
    """
    from .vtk import PVDCollection, write_particles_vtk

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    region = CylinderRegion((0.0, 0.0, 0.0), 0.15, 0.075 if quick else 0.3)
    dist = LogNormal(0.004, 0.25, low=0.0025, high=0.007)
    rng = np.random.default_rng(2024)
    target = 0.30 * region.volume  # a loose fill: 30 % solids
    count, radii = count_for_volume(dist, 4.0 / 3.0 * math.pi, target, rng, return_sizes=True)
    t0 = time.perf_counter()
    pos, idx = random_loose_packing(region, radii, rng)
    elapsed = time.perf_counter() - t0
    quats = random_quaternions(idx.size, rng)
    vtu = write_particles_vtk(
        out / "insertion_packing",
        pos,
        radii[idx],
        {"orientation_w": quats[:, 0], "orientation_xyz": quats[:, 1:]},
    )
    pvd = PVDCollection(out / "insertion.pvd")
    pvd.add(0.0, vtu)
    pvd.save()
    solid = float(np.sum(4.0 / 3.0 * math.pi * radii[idx] ** 3))
    return InsertionResult(
        region=repr(region),
        region_volume_m3=region.volume,
        requested_count=int(count),
        placed_count=int(idx.size),
        target_solid_fraction=0.30,
        solid_fraction=solid / region.volume,
        mean_radius_sampled_m=float(radii.mean()),
        mean_radius_analytic_m=dist.mean(),
        packing_time_s=elapsed,
        files=[vtu, str(pvd.path)],
    )


def insertion_demo_stage(out_dir: Path, quick: bool = False) -> dict[str, Any]:
    """The insertion demo as a plain dict (SI units): :func:`insertion_fill`."""
    return insertion_fill(out_dir, quick).to_dict()
