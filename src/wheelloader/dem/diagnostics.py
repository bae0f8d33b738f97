"""Diagnostics of a :class:`~wheelloader.dem.Simulation` and the results it returns.

* :func:`time_step_report`: the Rayleigh time (the stability limit of the explicit step as
  the EDEM Theory Reference Guide gives it, with EDEM's recommended fraction 0.2) and the
  Hertz duration of an impact at the largest impact speed (K. L. Johnson, *Contact
  Mechanics*, Cambridge University Press, 1985, ch. 11);
* :func:`contact_statistics`: contacts with geometric overlap, counted as LIGGGHTS'
  ``compute contact/atom`` does (LIGGGHTS-PUBLIC documentation);
* :func:`elastic_energy`: the Hertz normal energy 8/15 E* sqrt(R*) d^2.5 in the contacts.

Results are frozen :class:`~wheelloader.results.Result` dataclasses (``to_dict()``); item
access (``report["dt"]``) keeps working for scripts written when they were dicts.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ..results import Result
from .contact import (
    Material,
    effective_mass,
    effective_radius,
    effective_youngs_modulus,
    hertz_contact_time,
    rayleigh_time,
)

if TYPE_CHECKING:
    from .simulation import Simulation

__all__ = [
    "TimeStepReport",
    "ContactStatistics",
    "SettleStatus",
    "MaterialTimeStep",
    "material_time_step",
    "time_step_report",
    "contact_statistics",
    "elastic_energy",
]


class _ItemAccess:
    """``result["field"]`` as ``result.field``: the access of the dicts these results replace."""

    def __getitem__(self, key: str) -> Any:
        if key not in {f.name for f in dataclasses.fields(self)}:  # type: ignore[arg-type]
            raise KeyError(key)
        return getattr(self, key)


@dataclass(frozen=True)
class TimeStepReport(_ItemAccess, Result):
    """Time-step figures [s]: ``rayleigh_time`` of the smallest sphere, ``recommended_dt``
    (``dt_fraction`` x Rayleigh time), the current ``dt``, ``hertz_time`` (duration of a
    Hertz impact at ``impact_speed`` [m/s]) and ``steps_per_hertz_time`` [-]."""

    rayleigh_time: float
    recommended_dt: float
    dt: float
    hertz_time: float
    impact_speed: float
    steps_per_hertz_time: float


@dataclass(frozen=True)
class ContactStatistics(_ItemAccess, Result):
    """``particle_contacts`` (pairs of different particles; several sphere contacts between
    the same two clumps count once), ``wall_contacts`` and ``coordination`` = 2
    particle_contacts / number of particles [-]."""

    particle_contacts: int
    wall_contacts: int
    coordination: float


@dataclass(frozen=True)
class SettleStatus(_ItemAccess, Result):
    """Outcome of ``Simulation.settle``: simulated ``time`` spent [s], the final
    ``kinetic_energy_per_particle`` [J] and whether it fell below the threshold."""

    time: float
    kinetic_energy_per_particle: float
    settled: bool


def periodic_coordinates(
    sim: Simulation, pos: np.ndarray, rmax: float
) -> tuple[np.ndarray, np.ndarray | None]:
    """Positions wrapped for a periodic cKDTree and its box size (None without periodic axes)."""
    per = np.array(sim.domain.periodic)
    if not np.any(per) or pos.shape[0] == 0:
        return pos.copy(), None
    # cKDTree periodic boxes need every axis; use a period far larger than the span on open ones
    span = (pos.max(axis=0) - pos.min(axis=0)) + 10.0 * rmax + 1.0
    lengths = np.where(per, sim.domain.lengths, span * 4.0)
    shift = np.where(per, sim.domain.lo, pos.min(axis=0) - span)
    return (pos - shift) % lengths, lengths


def pair_overlaps(
    sim: Simulation, tab: dict[str, np.ndarray]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Overlapping sphere pairs of different bodies from the current positions."""
    from scipy.spatial import cKDTree

    s = sim._s
    n = s["uid"].shape[0]
    if n < 2:
        z = np.zeros(0)
        return np.zeros((0, 2), dtype=np.int64), z, z, z
    pos, boxsize = periodic_coordinates(sim, s["pos"], float(s["rad"].max()))
    tree = cKDTree(pos, boxsize=boxsize)
    pairs = tree.query_pairs(2.0 * float(s["rad"].max()), output_type="ndarray")
    if pairs.size == 0:
        z = np.zeros(0)
        return np.zeros((0, 2), dtype=np.int64), z, z, z
    pairs = pairs[s["body"][pairs[:, 0]] != s["body"][pairs[:, 1]]]
    d = pos[pairs[:, 0]] - pos[pairs[:, 1]]
    if boxsize is not None:
        d -= boxsize * np.round(d / boxsize)
    dist = np.linalg.norm(d, axis=1)
    ri, rj = s["rad"][pairs[:, 0]], s["rad"][pairs[:, 1]]
    overlap = ri + rj - dist
    sel = overlap > 0
    pairs, overlap, ri, rj = pairs[sel], overlap[sel], ri[sel], rj[sel]
    return (
        pairs,
        overlap,
        ri * rj / (ri + rj),
        tab["e_star"][s["mat"][pairs[:, 0]], s["mat"][pairs[:, 1]]],
    )


def contact_statistics(sim: Simulation) -> ContactStatistics:
    """Contacts with geometric overlap > 0 (as LIGGGHTS ``contact/atom`` counts them).

    Returns ``particle_contacts`` (pairs of different particles; several sphere
    contacts between the same two clumps count once), ``wall_contacts`` and
    ``coordination`` = 2 particle_contacts / number of particles.
    """
    tab = sim._get_tables()
    pairs, _, _, _ = pair_overlaps(sim, tab)
    nb = sim._b["uid"].shape[0]
    if pairs.shape[0]:
        bp = np.sort(sim._s["body"][pairs], axis=1)
        n_pc = int(np.unique(bp[:, 0] * (nb + 1) + bp[:, 1]).size)
    else:
        n_pc = 0
    n_wc = 0
    for plane in sim.planes:
        h = (sim._s["pos"] - plane.point) @ plane.normal
        n_wc += int(np.sum(sim._s["rad"] - h > 0))
    n_wc += sim._mesh_contacts
    return ContactStatistics(
        particle_contacts=n_pc,
        wall_contacts=n_wc,
        coordination=2.0 * n_pc / nb if nb else 0.0,
    )


def elastic_energy(sim: Simulation) -> float:
    """Elastic Hertz normal energy 8/15 E* sqrt(R*) d^2.5 stored in the current contacts [J]."""
    tab = sim._get_tables()
    pairs, overlap, r_star, e_star = pair_overlaps(sim, tab)
    energy = float(np.sum(8.0 / 15.0 * e_star * np.sqrt(r_star) * overlap**2.5))
    for plane in sim.planes:
        h = (sim._s["pos"] - plane.point) @ plane.normal
        d = sim._s["rad"] - h
        sel = d > 0
        kw = sim._material_index(plane.material)
        es = tab["e_star"][sim._s["mat"][sel], kw]
        energy += float(np.sum(8.0 / 15.0 * es * np.sqrt(sim._s["rad"][sel]) * d[sel] ** 2.5))
    return energy


def time_step_report(sim: Simulation, impact_speed: float | None = None) -> TimeStepReport:
    """Rayleigh time, recommended and current step, Hertz time at the largest impact speed [s]."""
    v = sim.max_impact_speed if impact_speed is None else float(impact_speed)
    tr = sim.rayleigh_time()
    sel = int(np.argmin(sim._s["rad"]))
    m = sim.materials[int(sim._s["mat"][sel])]
    r = float(sim._s["rad"][sel])
    mass = m.density * 4.0 / 3.0 * math.pi * r**3
    tab = sim._get_tables()
    k = int(sim._s["mat"][sel])
    th = hertz_contact_time(
        effective_mass(mass, mass), effective_radius(r, r), float(tab["e_star"][k, k]), v
    )
    return TimeStepReport(
        rayleigh_time=tr,
        recommended_dt=sim.dt_fraction * tr,
        dt=sim.dt,
        hertz_time=th,
        impact_speed=v,
        steps_per_hertz_time=th / sim.dt,
    )


@dataclass(frozen=True)
class MaterialTimeStep(Result):
    """Time step for spheres of one material (``wheelloader dem info``): the Rayleigh time of
    the smallest radius ``radius_m`` [m], the step ``fraction`` x Rayleigh time, and the Hertz
    duration of an impact of two such spheres at ``impact_speed_m_per_s`` [m/s]; times [s]."""

    radius_m: float
    rayleigh_time_s: float
    recommended_dt_s: float
    fraction: float
    impact_speed_m_per_s: float
    hertz_time_s: float
    steps_per_hertz_time: float


def material_time_step(
    material: Material, radius: float, impact_speed: float = 2.0, fraction: float = 0.2
) -> MaterialTimeStep:
    """Time-step figures of spheres of ``material`` with smallest ``radius`` [m], without a
    simulation (see :class:`MaterialTimeStep`)."""
    if not (radius > 0 and math.isfinite(radius)):
        raise InputError(field="radius", value=radius, allowed="must be > 0 m")
    if not (0.0 < fraction <= 1.0):
        raise InputError(field="fraction", value=fraction, allowed="must be in (0, 1]")
    tr = rayleigh_time(radius, material.density, material.shear_modulus, material.poisson_ratio)
    mass = material.density * 4.0 / 3.0 * math.pi * radius**3
    e_star = effective_youngs_modulus(material.youngs_modulus, material.poisson_ratio)
    th = hertz_contact_time(mass / 2, radius / 2, e_star, impact_speed)
    dt = fraction * tr
    return MaterialTimeStep(
        radius_m=radius,
        rayleigh_time_s=tr,
        recommended_dt_s=dt,
        fraction=fraction,
        impact_speed_m_per_s=impact_speed,
        hertz_time_s=th,
        steps_per_hertz_time=th / dt,
    )
