"""The result of a repose-angle test, its packing from a finished run, and seed averaging."""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..results import Result

__all__ = ["ReposeTestResult", "packed_result", "pile_result", "replicate_seeds", "average_replicates"]


@dataclass(frozen=True)
class ReposeTestResult(Result):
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
    first run's. ``positions`` and ``radii`` [m] of the final pile (``keep_positions``) stay out
    of :meth:`to_dict`.
    """

    _dict_exclude = ("positions", "radii")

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


def packed_result(
    sim: Any, run: Any, measured: dict, inserted: int, start: float, settled: bool, geometry: dict
) -> ReposeTestResult:
    """A :class:`ReposeTestResult` from the ``measured`` figures and the record of the finished
    ``sim`` of ``run`` (a :class:`~.lab.ReposeRun`); ``start`` the wall-clock start [s]."""
    pos, rad = sim.spheres.positions, sim.spheres.radii
    keep = run.keep_positions
    return ReposeTestResult(
        **measured,
        inserted=inserted,
        removed=int(sim.removed_count),
        runtime_s=time.perf_counter() - start,
        simulated_time_s=float(sim.time),
        steps=int(sim.step_count),
        settled=settled,
        method=run.spec.method,
        seed=int(run.seed),
        material=run.material.to_dict(),
        interaction=run.interaction.to_dict(),
        geometry=geometry,
        positions=pos.copy() if keep else None,
        radii=rad.copy() if keep else None,
    )


def pile_result(
    sim: Any, run: Any, floor_z: float, inserted: int, geometry: dict, bulk: float, settled: bool
) -> ReposeTestResult:
    """Measure the pile of a finished conical test (:func:`~.angle.measure_repose_angle` in
    ``run.spec.n_sectors`` sectors around the z axis, above ``floor_z`` [m]) and pack the result;
    ``bulk`` the fill's bulk density [kg/m^3] (NaN when not measured)."""
    from .angle import measure_repose_angle

    pos, rad = sim.spheres.positions, sim.spheres.radii
    # the pile: what rests above the plate/pedestal and below the lifted cylinder's rim (a particle
    # wedged in the raised cylinder is not part of the pile)
    on_floor = (pos[:, 2] > floor_z - 1e-9) & (pos[:, 2] < geometry.get("pile_top_limit_m", np.inf))
    m = measure_repose_angle(
        pos[on_floor],
        rad[on_floor],
        n_sectors=run.spec.n_sectors,
        center=(0.0, 0.0),
        floor_z=floor_z,
        bin_width=2.0 * run.p.unit_sphere_radius * run.p.mean_scale,
    )
    measured = {
        "angle_deg": m.angle_deg,
        "angle_spread_deg": m.spread_deg,
        "sector_angles_deg": [float(a) for a in m.sector_angles_deg],
        "pile_height_m": m.height_m,
        "bulk_density_kg_m3": bulk,
        "particles": int(len(sim.particles)),
    }
    return packed_result(sim, run, measured, inserted, run.started_at, settled, geometry)


def replicate_seeds(seed: int, replicates: int) -> list[int]:
    """Seeds of the ``replicates`` realizations of base ``seed``: seed * n + i, i < n.

    One replicate keeps ``seed`` itself; different base seeds give disjoint seed sets for
    the same n, so "another seed" of an averaged result is another set of realizations.
    """
    n = int(replicates)
    return [int(seed) * n + i for i in range(n)] if n > 1 else [int(seed)]




_SUMMED_COUNTS = ("particles", "inserted", "removed", "steps")


def average_replicates(runs: list[ReposeTestResult]) -> ReposeTestResult:
    """One result from independent realizations: ``angle_deg`` their mean, ``angle_sem_deg`` its
    standard error [deg], counts and times summed; a new object (the runs are left as they are)."""
    first = runs[0]
    angles = np.array([r.angle_deg for r in runs], dtype=float)
    n = angles.size
    record = {"replicate_angles_deg": [float(a) for a in angles], "seeds": [int(r.seed) for r in runs]}
    if n == 1:
        return dataclasses.replace(first, **record)
    bulk = [r.bulk_density_kg_m3 for r in runs if math.isfinite(r.bulk_density_kg_m3)]
    return dataclasses.replace(
        first,
        **record,
        angle_deg=float(angles.mean()),
        angle_sem_deg=float(angles.std(ddof=1) / math.sqrt(n)),
        angle_spread_deg=float(np.mean([r.angle_spread_deg for r in runs])),
        pile_height_m=float(np.mean([r.pile_height_m for r in runs])),
        bulk_density_kg_m3=float(np.mean(bulk)) if bulk else math.nan,
        **{name: int(sum(getattr(r, name) for r in runs)) for name in _SUMMED_COUNTS},
        runtime_s=float(sum(r.runtime_s for r in runs)),
        simulated_time_s=float(sum(r.simulated_time_s for r in runs)),
        settled=all(r.settled for r in runs),
    )
