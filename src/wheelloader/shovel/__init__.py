"""Shoveling simulation: a loader's bucket driven into a pile of calibrated material (DEM).

The capability of PAPER sections 4-5 (the force on the bucket while shoveling, from the
DEM): :func:`build_pile` makes a settled pile of a :class:`~wheelloader.calibration.BulkMaterial`
(periodic slice or full width, coarse-grained by a factor s), :func:`standard_pass` or
:func:`read_trajectory` give the loader's path (vehicle travel and cylinder strokes),
:func:`simulate` drives the bucket mesh on it through the pile and returns a
:class:`ShovelResult` (shovel force, vertical force, hinge torque, payload, fill factor,
lift- and tilt-cylinder forces and pressures over time, and their peaks);
:func:`~wheelloader.shovel.output.write_outputs` writes the tables, plots and JSON;
:func:`class_table` runs the standard pass of every loader class with one material beside
the empirical Eq. 1 and :func:`bucket_force`, the analytic force model (F1-F5 of PAPER
section 4 on the fundamental earthmoving equation). :func:`run_strategies` and
:func:`coupled_pass` couple the pass to the loader's drivetrain (traction and wheel slip
push the bucket in, the pile pushes back; :mod:`wheelloader.shovel.cosim`).

    from wheelloader import shovel
    from wheelloader.bucket import load_class
    from wheelloader.calibration.material import load_bulk_material
    machine, ore = load_class("5t"), load_bulk_material("examples/materials/ore.yaml")
    pile = shovel.build_pile(shovel.default_pile_spec(machine, ore), ore, cache_dir="piles")
    result = shovel.simulate(machine, pile)            # the standard S1 pass, slice mode
    result.summary.peak_shovel_force_N

Units: SI throughout (N, m, s, kg, Pa).
"""

from __future__ import annotations

from .cosim import CosimResult, cosimulate, coupled_pass, run_strategies
from .force_model import BucketForceBreakdown, bucket_force, force_along_insertion
from .path import BucketPath, PassSpec, Trajectory, bucket_path, read_trajectory, standard_pass
from .pile import Pile, PileSpec, build_pile, default_pile_spec, load_pile_spec
from .simulate import SERIES_COLUMNS, ShovelResult, ShovelSummary, simulate
from .table import ClassTable, class_table

__all__ = [
    "SERIES_COLUMNS",
    "BucketForceBreakdown",
    "BucketPath",
    "ClassTable",
    "CosimResult",
    "PassSpec",
    "Pile",
    "PileSpec",
    "ShovelResult",
    "ShovelSummary",
    "Trajectory",
    "bucket_force",
    "bucket_path",
    "build_pile",
    "class_table",
    "cosimulate",
    "coupled_pass",
    "default_pile_spec",
    "force_along_insertion",
    "load_pile_spec",
    "read_trajectory",
    "run_strategies",
    "simulate",
    "standard_pass",
]
