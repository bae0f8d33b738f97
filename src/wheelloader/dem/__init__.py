"""Discrete-element engine: multi-sphere particles, Hertz-Mindlin contacts, moving mesh walls.

Public API (SI units throughout; ``docs/validation-dem.md`` gives the validation cases)::

    from wheelloader import dem
    ore = dem.Material("ore", density=2700.0, poisson_ratio=0.25, shear_modulus=1e7)
    sim = dem.Simulation(domain=dem.Box(lo=(0, 0, 0), hi=(1, 1, 1)), gravity=(0, 0, -9.81))
    sim.set_interaction(ore, ore, dem.Interaction(restitution=0.5, static_friction=0.5))

Contacts follow the Hertz-Mindlin no-slip model with the damping and rolling models of EDEM
and LIGGGHTS (DEM Solutions, *EDEM Theory Reference Guide*; Ai et al., "Assessment of rolling
resistance models in discrete element simulations", Powder Technol. 206, 2011); clumps are
rigid multi-sphere bodies (Favier et al., Eng. Comput. 16, 1999).
"""

from __future__ import annotations

from ._threading import prefer_openmp

prefer_openmp()  # before any kernel launches: see _threading.py

from .clump import ClumpTemplate  # noqa: E402
from .contact import Interaction, Material  # noqa: E402
from .demo import demo_stage  # noqa: E402
from .distributions import Constant, LogNormal, Normal, SieveTable, Uniform  # noqa: E402
from .insertion import BoxRegion, CylinderRegion, MeshRegion  # noqa: E402
from .motion import PrescribedMotion  # noqa: E402
from .reporters import ProgressReporter  # noqa: E402
from .simulation import Box, Simulation  # noqa: E402
from .stl import read_stl, write_stl  # noqa: E402
from .vtk import PVDCollection, VTKWriter  # noqa: E402
from .walls import MeshWall, Plane, Wall, WallHistory  # noqa: E402

__all__ = [
    "Material",
    "Interaction",
    "Simulation",
    "Box",
    "Plane",
    "Wall",
    "WallHistory",
    "ClumpTemplate",
    "PrescribedMotion",
    "read_stl",
    "write_stl",
    "MeshWall",
    "BoxRegion",
    "CylinderRegion",
    "MeshRegion",
    "Constant",
    "Uniform",
    "Normal",
    "LogNormal",
    "SieveTable",
    "VTKWriter",
    "PVDCollection",
    "ProgressReporter",
    "demo_stage",
]
