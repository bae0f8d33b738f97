"""Angle of repose: one entry for the five test geometries, from the material file's spec.

``lifted_cylinder`` (:mod:`.repose_cylinder`), ``pedestal_pour`` and ``funnel_pour``
(:mod:`.repose_pour`), ``slice_pedestal_pour`` and ``slice_pedestal_drain`` (:mod:`.repose_slice`).
:func:`repose_test` runs one of them on the DEM objects of a material (:class:`~.lab.LabObjects`)
with the validated :class:`~.material.ReposeTestSpec` of its file; :func:`run_repose_from_config`
takes everything from a :class:`~.material.BulkMaterial` and averages seed replicates;
:func:`repose_simulation` is the picklable simulator the sweeps and calibrators call.
Every test shows a progress bar (``progress``) and can write VTK frames (``vtk_dir``).
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..config import validate_mapping
from ..errors import InputError
from .lab import LabObjects, ReposeRun, rest_speed, split_keywords
from .material import BulkMaterial, ReposeTestSpec
from .repose_cylinder import lifted_cylinder_test
from .repose_pour import pour_test
from .repose_result import ReposeTestResult, average_replicates, replicate_seeds
from .repose_slice import SLICE_MIN_COUNT, slice_test

__all__ = [
    "REPOSE_METHODS",
    "SLICE_METHODS",
    "repose_test",
    "check_repose_method",
    "check_repose_spec",
    "repose_angle_test",
    "run_repose_from_config",
    "repose_simulation",
]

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


_GEOMETRIES = {
    "lifted_cylinder": lifted_cylinder_test,
    "pedestal_pour": pour_test,
    "funnel_pour": pour_test,
    "slice_pedestal_drain": slice_test,
    "slice_pedestal_pour": slice_test,
}


def check_repose_method(method: str | None) -> None:
    """InputError unless ``method`` is None (the file's) or one of :data:`REPOSE_METHODS`."""
    if method is not None and method not in REPOSE_METHODS:
        raise InputError(field="--method", value=method, allowed=f"one of {', '.join(REPOSE_METHODS)}")


def check_repose_spec(spec: ReposeTestSpec) -> None:
    """InputError naming the field unless ``spec`` describes a test that can run."""
    method, count = spec.method, spec.count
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
    if not spec.lift_speed_m_s > 0:
        raise InputError(field="lift_speed", value=spec.lift_speed_m_s, allowed="must be > 0 m/s")
    length = spec.slice_length_diameters
    if not (math.isfinite(length) and length >= 6):
        raise InputError(
            field="slice_length_diameters",
            value=length,
            allowed=">= 6 particle diameters (at least three 2-diameter segments along the ridge)",
        )


def repose_test(
    lab: LabObjects,
    spec: ReposeTestSpec,
    *,
    seed: int = 0,
    threads: int | None = None,
    progress: bool = True,
    vtk_dir: str | Path | None = None,
    keep_positions: bool = False,
    pour_batches: int = 20,
) -> ReposeTestResult:
    """Angle of repose [deg] of the particles of ``lab`` by the test ``spec`` describes (method,
    count, times [s], sizes; ``replicates`` is :func:`run_repose_from_config`'s). ``pour_batches``
    the pour variants insert the particles in that many batches, each when the previous one has
    fallen through the pour zone; ``keep_positions`` keeps the final positions and radii [m]."""
    from .. import dem

    check_repose_spec(spec)
    start = time.perf_counter()
    rng = np.random.default_rng(seed)
    p = lab.particle
    run = ReposeRun(
        dem=dem,
        lab=lab,
        spec=spec,
        bulk_volume=int(spec.count) * p.volume / 0.58,
        v_rest=rest_speed(p.d_eq),
        seed=seed,
        threads=threads,
        rng=rng,
        progress=progress,
        vtk_dir=vtk_dir,
        pour_batches=pour_batches,
        keep_positions=keep_positions,
        started_at=start,
    )
    return _GEOMETRIES[spec.method](run)


#: the keyword form's names of the :class:`~.material.ReposeTestSpec` fields
_SPEC_KEYWORDS = {
    "method": "method",
    "count": "count",
    "lift_speed": "lift_speed_m_s",
    "aspect": "aspect",
    "rest_time": "rest_time_s",
    "max_time": "max_time_s",
    "n_sectors": "n_sectors",
    "slice_length_diameters": "slice_length_diameters",
}
_RUN_KEYWORDS = ("seed", "threads", "progress", "vtk_dir", "keep_positions", "pour_batches")


def repose_angle_test(material: Any, interaction: Any, **keywords: Any) -> ReposeTestResult:
    """Angle of repose [deg] of ``material`` (``dem.Material``) with ``interaction`` (``dem.Interaction``):
    the keyword form of :func:`repose_test` (which takes the file's validated
    :class:`~.material.ReposeTestSpec`); returns a :class:`ReposeTestResult`.

    The particle: ``particle`` a ``dem.ClumpTemplate`` (or None with ``radius`` [m] for
    spheres), ``size_distribution``; the walls: ``wall_material``, ``wall_interaction``
    (default steel with ``interaction``). The test, by the spec's defaults: ``count`` particles
    (600); ``method`` (``"lifted_cylinder"``, ``"pedestal_pour"``, ``"funnel_pour"``,
    ``"slice_pedestal_drain"``, ``"slice_pedestal_pour"``); ``lift_speed`` [m/s] (0.05);
    ``aspect`` settled fill height / cylinder diameter (1.5); ``rest_time`` [s] (0.4) the pile is
    left to spread after the lift (or the last pour), then the run continues until it is at rest
    (mean speed < 0.01 sqrt(g d)) or stops at ``max_time`` [s] (6.0) of simulated time
    (``settled`` says which); ``n_sectors`` of the angle fit (8); ``slice_length_diameters`` the
    period of the slice methods along the ridge, in particle diameters (12, >= 6; the angle is
    then fitted in one y-segment per 2 diameters, ``n_sectors`` is not used). The run:
    ``seed``, ``threads``, ``progress``, ``vtk_dir``, ``keep_positions``, ``pour_batches`` as
    :func:`repose_test`.
    """
    lab_kw, spec_kw, run_kw = split_keywords(keywords, _SPEC_KEYWORDS, _RUN_KEYWORDS, "repose_angle_test")
    if "count" in spec_kw:
        spec_kw["count"] = int(spec_kw["count"])
    spec = ReposeTestSpec.model_construct(**spec_kw)
    check_repose_spec(spec)
    return repose_test(LabObjects.build(material, interaction, **lab_kw), spec, **run_kw)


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
    """:func:`repose_test` with everything taken from a bulk-material file.

    ``replicates`` (default ``cfg.repose_test.replicates``) independent realizations are
    run with the seeds :func:`replicate_seeds` ``(seed, replicates)`` and averaged: the
    result's ``angle_deg`` is their mean, ``angle_sem_deg`` its standard error [deg]. The
    seed-to-seed scatter of one pile is the noise of a calibration; averaging n piles
    divides it by sqrt(n). One replicate is the plain test with ``seed``.
    """
    n = int(cfg.repose_test.replicates if replicates is None else replicates)
    if n < 1:
        raise InputError(field="replicates", value=replicates, allowed=">= 1 realization")
    # validated like the file's own values (0 is a count, not "use the file's")
    spec = validate_mapping(type(cfg.repose_test), {
        **cfg.repose_test.model_dump(),
        "count": cfg.repose_test.count if count is None else count,
        "method": cfg.repose_test.method if method is None else method,
    }, source="options --count/--method")
    runs = [
        repose_test(
            LabObjects.from_config(cfg),
            spec,
            seed=s,
            threads=threads,
            progress=progress,
            vtk_dir=vtk_dir if i == 0 else None,
            keep_positions=keep_positions and i == 0,
        )
        for i, s in enumerate(replicate_seeds(seed, n))
    ]
    return average_replicates(runs)


