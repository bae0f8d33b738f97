"""Discrete-element engine: multi-sphere particles, Hertz-Mindlin contacts, moving mesh walls.

Public API (SI units throughout; see issue 3 and ``docs/validation-dem.md``)::

    from wheelloader import dem
    ore = dem.Material("ore", density=2700.0, poisson_ratio=0.25, shear_modulus=1e7)
    sim = dem.Simulation(domain=dem.Box(lo=(0, 0, 0), hi=(1, 1, 1)), gravity=(0, 0, -9.81))
    sim.set_interaction(ore, ore, dem.Interaction(restitution=0.5, static_friction=0.5))

Modules written by other engineers are imported when present, so the package
imports while they are being built.
"""

from __future__ import annotations

import importlib

from ._threading import prefer_openmp
from .contact import Interaction, Material

prefer_openmp()  # before any kernel launches: see _threading.py

__all__ = ["Material", "Interaction"]


def _optional(module: str, names: list[str]) -> None:
    """Re-export ``names`` from ``wheelloader.dem.<module>`` if that module exists and imports."""
    try:
        mod = importlib.import_module(f"{__name__}.{module}")
    except ImportError:
        return
    for name in names:
        if hasattr(mod, name):
            globals()[name] = getattr(mod, name)
            __all__.append(name)


_optional("simulation", ["Simulation", "Box", "Plane"])
_optional("clump", ["ClumpTemplate"])
_optional("motion", ["PrescribedMotion"])
_optional("stl", ["read_stl", "write_stl"])
_optional("mesh", ["MeshWall"])
_optional("insertion", ["BoxRegion", "CylinderRegion", "MeshRegion"])
_optional("distributions", ["Constant", "Uniform", "Normal", "LogNormal", "SieveTable"])
_optional("vtk", ["VTKWriter", "PVDCollection"])
_optional("demo", ["demo_stage"])
