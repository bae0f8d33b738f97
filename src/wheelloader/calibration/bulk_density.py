"""Poured bulk density: a virtual laboratory test on the DEM engine, and the particle-density loop.

A square container of side ``container_diameters * d`` (>= 10 d, ``d`` the particle's
volume-equivalent diameter [m]) made of five plane walls is filled by random loose packing
and the particles are poured (fall and settle under gravity) until their mean speed drops
below ``0.01 sqrt(g d)``. The bulk density is measured in a central sampling box 2 d clear of
every wall and 2 d below the free surface, as the solid fraction of that box (the share of
48^3 sample points that lie inside a sphere) times the particle density (the loose bulk density as
EN 1097-3 defines it for aggregates). :func:`calibrate_particle_density`
closes the loop: rho_p <- rho_p * target / measured until within 1 %.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, SimulationError
from ..results import Result
from .lab import (
    LabObjects,
    attach_vtk,
    insert_particles,
    new_simulation,
    rest_speed,
    run_until_rest,
    solid_fraction,
    split_keywords,
    surface_height,
)
from .material import BulkDensityTestSpec, BulkMaterial

__all__ = [
    "BulkDensityResult",
    "bulk_density_test",
    "measure_bulk_density",
    "run_bulk_density_from_config",
    "calibrate_particle_density",
]


@dataclass(frozen=True)
class BulkDensityResult(Result):
    """Outcome of a bulk-density test: ``bulk_density_kg_m3`` [kg/m^3], ``solid_fraction`` [1],
    ``particle_density_kg_m3`` [kg/m^3], ``particles`` inserted, ``container_side_m`` and
    ``bed_height_m`` (settled free surface) [m], the sampling box ``sample_lo``/``sample_hi`` [m],
    ``runtime_s`` wall time [s], ``simulated_time_s`` [s], ``settled`` whether the bed came to rest,
    ``seed``, and the ``material`` and ``interaction`` as plain dicts."""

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


def measure_bulk_density(
    lab: LabObjects,
    spec: BulkDensityTestSpec,
    *,
    seed: int = 0,
    max_time: float = 3.0,
    threads: int | None = None,
    progress: bool = True,
    vtk_dir: str | Path | None = None,
) -> BulkDensityResult:
    """Poured bulk density [kg/m^3] of the particles of ``lab`` in the container of ``spec``
    (``container_diameters`` >= 10, ``fill_height_ratio`` settled bed height / side, which sets
    the particle count); ``max_time`` [s] simulated time limit of the settling. Method in the
    module docstring."""
    from ..dem.insertion import BoxRegion

    container_diameters = spec.container_diameters
    if container_diameters < 10:
        raise InputError(
            field="container_diameters",
            value=container_diameters,
            allowed=">= 10 particle diameters per side",
        )
    material, interaction = lab.material, lab.interaction
    wall_material, wall_interaction = lab.wall_material, lab.wall_interaction
    start = time.perf_counter()
    rng = np.random.default_rng(seed)
    p = lab.particle
    d = p.d_eq
    side = container_diameters * d
    bed = spec.fill_height_ratio * side
    count = max(20, int(round(0.58 * side * side * bed / p.volume)))  # solid fraction ~0.58 when settled
    loose_height = 0.58 * bed / p.loose_fraction + 2 * d
    half = side / 2
    sim = new_simulation(
        (-half - d, -half - d, -d), (half + d, half + d, loose_height + 4 * d), seed, threads
    )
    sim.set_interaction(material, material, interaction)
    sim.set_interaction(material, wall_material, wall_interaction)
    inserted = insert_particles(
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
    attach_vtk(sim, vtk_dir, 0.05)
    settled = run_until_rest(sim, max_time, rest_speed(d), progress)
    pos, rad = sim.spheres.positions, sim.spheres.radii
    # free surface: median over central columns of the highest sphere top
    top = surface_height(pos, rad, half - 2 * d, d)
    lo = np.array([-half + 2 * d, -half + 2 * d, 2 * d])
    hi = np.array([half - 2 * d, half - 2 * d, top - 2 * d])
    if hi[2] - lo[2] < d:
        raise SimulationError(
            f"the settled bed ({top:.3g} m) is too shallow for a sampling volume 2 d clear of "
            "the floor and the surface; raise fill_height_ratio"
        )
    phi = solid_fraction(pos, rad, lo, hi)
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




_SPEC_KEYWORDS = {"container_diameters": "container_diameters", "fill_height_ratio": "fill_height_ratio"}
_RUN_KEYWORDS = ("seed", "max_time", "threads", "progress", "vtk_dir")


def bulk_density_test(material: Any, interaction: Any, **keywords: Any) -> BulkDensityResult:
    """:func:`measure_bulk_density` from DEM objects: ``material`` (a ``dem.Material``) with
    ``interaction``. The particle: ``particle`` a ``dem.ClumpTemplate`` or None with ``radius``
    [m] for plain spheres, ``size_distribution`` scale factors (clumps) or radii (spheres); the
    walls: ``wall_material``, ``wall_interaction`` (default steel with ``interaction``); the
    container: side ``container_diameters`` x the particle's volume-equivalent diameter (10, >=
    10), ``fill_height_ratio`` settled bed height / side (0.8); the run: ``seed``, ``max_time``
    [s] (3.0), ``threads``, ``progress``, ``vtk_dir`` as :func:`measure_bulk_density`."""
    lab_kw, spec_kw, run_kw = split_keywords(keywords, _SPEC_KEYWORDS, _RUN_KEYWORDS, "bulk_density_test")
    spec = BulkDensityTestSpec.model_construct(**spec_kw)
    return measure_bulk_density(LabObjects.build(material, interaction, **lab_kw), spec, **run_kw)


def run_bulk_density_from_config(
    cfg: BulkMaterial, *, seed: int = 0, progress: bool = True, threads: int | None = None
) -> BulkDensityResult:
    """:func:`measure_bulk_density` with everything taken from a bulk-material file."""
    return measure_bulk_density(
        LabObjects.from_config(cfg), cfg.bulk_density_test, seed=seed, progress=progress, threads=threads
    )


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
    (relative, default 1 %) of ``target_bulk_density`` [kg/m^3] (the first step of
    a static calibration: the density before the friction coefficients).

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


